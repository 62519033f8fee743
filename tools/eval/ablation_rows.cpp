#include "eval/ablation_rows.hpp"

#include <algorithm>
#include <sstream>
#include <stdexcept>

namespace come::eval {

const std::vector<AblationRow>& mocmaeAblationRows() {
    static const std::vector<AblationRow> rows = {
        {"full", "MoCMAE", nlohmann::json::object()},
        {"no_transformer", "w/o TranBlock", {{"encoderTransformerLayers", 0}}},
        {"no_mmm", "w/o MMM", {{"useMasking", false}}},
        {"no_cl", "w/o CL", {{"useContrastive", false}}},
        {"vae", "MoCMVAE", {{"variational", true}}},
        {"mask_0.25", "mask ratio 0.25", {{"maskRatio", 0.25}}},
        {"mask_0.75", "mask ratio 0.75", {{"maskRatio", 0.75}}},
        {"cl_1", "CL weight 1", {{"contrastiveWeight", 1.0}}},
        {"cl_0.01", "CL weight 0.01", {{"contrastiveWeight", 0.01}}},
        {"decoder_transformer", "MoCMAE* (decoder Transformer)", {{"decoderTransformerLayers", 4}}},
    };
    return rows;
}

const std::vector<AblationRow>& ccditAblationRows() {
    static const std::vector<AblationRow> rows = {
        {"full", "COME", nlohmann::json::object()},
        {"no_sentence", "w/o sentence", {{"useSentence", false}}},
        {"no_word", "w/o word", {{"useWordCrossAttention", false}}},
        {"no_skip", "w/o skip", {{"useSkip", false}}},
        // Same network as "full", trained without condition dropout and sampled without guidance.
        {"no_cfg", "w/o CFG", {{"conditionDropProbability", 0.0}}, 1.0f},
        {"no_zero_snr", "w/o Zero-SNR", {{"zeroTerminalSnr", false}}},
        {"no_stable_min_snr", "w/o Stable-Min-SNR", {{"useStableMinSnr", false}}},
        {"dit", "DiT block", {{"blockType", "dit"}}},
        {"eps", "target epsilon", {{"target", "eps"}}},
        {"x0", "target x0", {{"target", "x0"}}},
    };
    return rows;
}

std::vector<AblationRow> selectRows(const std::vector<AblationRow>& rows, const std::string& csv) {
    if (csv.empty() || csv == "all") return rows;
    std::vector<std::string> wanted;
    std::stringstream in(csv);
    for (std::string id; std::getline(in, id, ',');)
        if (!id.empty()) wanted.push_back(id);
    for (const auto& id : wanted)
        if (std::none_of(rows.begin(), rows.end(),
                         [&](const AblationRow& r) { return r.id == id; })) {
            std::string known;
            for (const auto& r : rows) known += (known.empty() ? "" : ", ") + r.id;
            throw std::invalid_argument("unknown ablation row '" + id + "' (rows: " + known + ")");
        }
    std::vector<AblationRow> out;
    for (const auto& r : rows)
        if (std::find(wanted.begin(), wanted.end(), r.id) != wanted.end()) out.push_back(r);
    if (out.empty()) throw std::invalid_argument("no ablation rows selected");
    return out;
}

}  // namespace come::eval
