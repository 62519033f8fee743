#pragma once
// `come ablate mocmae|ccdit`: trains one stage run per ablation row (eval/ablation_rows.hpp) with
// the same base configuration, budget and seed, then measures each row the same way: Table 4
// rows by reconstruction and latent quality (Tables 2 and 7) on the test split, Table 5 rows by
// the T2M protocol. Row runs live in OUT/<row id>; a finished row is not trained again, and an
// interrupted one resumes from its last checkpoint.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "eval/ablation_rows.hpp"
#include "eval/model_source.hpp"
#include "eval/t2m_protocol.hpp"
#include "eval/tokenizer_quality.hpp"

namespace come::eval {

struct AblationOptions {
    std::filesystem::path data, out;
    nlohmann::json baseConfig = nlohmann::json::object();  // a stage configuration file's JSON
    std::string configSource = "built-in embedded";        // names the base in errors
    int64_t steps = -1;                                    // overrides train.steps when >= 0
    int threads = -1;
};

struct MocmaeAblationResult {
    AblationRow row;
    double reconstructionFid = 0.0, mpjpeMm = 0.0, globalMpjpeMm = 0.0;
    std::optional<ContentClustering> clustering;
    double trainSeconds = 0.0;  // this invocation's training time (0 when already trained)
};

struct CcditAblationResult {
    AblationRow row;
    T2mRow t2m;
    double trainSeconds = 0.0;
};

// The stage configuration of a row: the base with the row's patch merged into "model".
nlohmann::json rowConfig(const nlohmann::json& base, const AblationRow& row);

// `evaluator` may be null (reconstruction FID is then NaN). `items`: the test clips.
std::vector<MocmaeAblationResult> runMocmaeAblation(const std::vector<AblationRow>& rows,
                                                    const AblationOptions& options,
                                                    TrainedEvaluator* evaluator,
                                                    const std::vector<const DatasetItem*>& items);

// ccDIT rows on the frozen MoCMAE and text encoder runs; each row's model is judged by
// `protocol` with `generation` (a row's own guidance scale replaces the CFG where it has one).
std::vector<CcditAblationResult> runCcditAblation(const std::vector<AblationRow>& rows,
                                                  const AblationOptions& options,
                                                  const std::filesystem::path& mocmaeRun,
                                                  const std::filesystem::path& textRun,
                                                  T2mProtocol& protocol,
                                                  const ModelSourceOptions& generation);

// Table 4: reconstruction FID, MPJPE, silhouette, Calinski-Harabasz, Davies-Bouldin, 5-NN.
MarkdownTable mocmaeAblationTable(const std::vector<MocmaeAblationResult>& results);
// Table 5: FID, R-precision top 1/3, MM-Dist, diversity per row.
MarkdownTable ccditAblationTable(const std::vector<CcditAblationResult>& results);

nlohmann::json mocmaeAblationJson(const std::vector<MocmaeAblationResult>& results);
nlohmann::json ccditAblationJson(const std::vector<CcditAblationResult>& results);

}  // namespace come::eval
