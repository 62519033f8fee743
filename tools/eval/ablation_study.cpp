#include "eval/ablation_study.hpp"

#include <cmath>
#include <cstdio>

#include "come/skeleton/progress.hpp"
#include "eval/report_json.hpp"
#include "train/stages/ccdit_stage.hpp"
#include "train/stages/mocmae_stage.hpp"
#include "train/stages/stage_config.hpp"

namespace come::eval {
namespace {

stages::StageOptions stageOptions(const AblationOptions& options, const AblationRow& row) {
    stages::StageOptions s;
    s.data = options.data;
    s.out = options.out / row.id;
    s.resume = true;  // an interrupted row continues; a finished one only reloads
    s.steps = options.steps;
    s.threads = options.threads;
    return s;
}

std::string rowSource(const AblationOptions& options, const AblationRow& row) {
    return options.configSource + " + ablation row " + row.id;
}

// A model holding only a MoCMAE run (what measureTokenizer reads): its net, configuration and
// the dataset statistics the run normalised with.
LoadedModel mocmaeOnlyModel(const std::filesystem::path& runDir) {
    stages::FrozenMocmae frozen = stages::loadMocmaeRun(runDir);
    LoadedModel m;
    m.dir = runDir;
    m.manifest.config.mocmae = frozen.config;
    m.mocmae = frozen.net;
    m.featureStats = loadNormalizationStats(runDir / "Mean.npy", runDir / "Std.npy");
    return m;
}

}  // namespace

nlohmann::json rowConfig(const nlohmann::json& base, const AblationRow& row) {
    if (!base.is_object())
        throw std::invalid_argument("ablation base configuration must be an object");
    nlohmann::json j = base;
    j["model"] = stages::mergeOverrides(base.value("model", nlohmann::json::object()),
                                        row.modelPatch, "ablation row " + row.id);
    return j;
}

std::vector<MocmaeAblationResult> runMocmaeAblation(const std::vector<AblationRow>& rows,
                                                    const AblationOptions& options,
                                                    TrainedEvaluator* evaluator,
                                                    const std::vector<const DatasetItem*>& items) {
    std::vector<MocmaeAblationResult> results;
    for (const AblationRow& row : rows) {
        const auto config = stages::MocmaeStageConfig::fromJson(rowConfig(options.baseConfig, row),
                                                                rowSource(options, row));
        const auto so = stageOptions(options, row);
        MocmaeAblationResult r;
        r.row = row;
        std::printf("ablate: MoCMAE row %s -> %s\n", row.id.c_str(), so.out.string().c_str());
        std::fflush(stdout);  // before the trainer's progress on stderr
        r.trainSeconds = stages::trainMocmae(config, so).run.seconds;
        const LoadedModel model = mocmaeOnlyModel(so.out);
        const TokenizerQuality q = measureTokenizer(model, evaluator, items);
        r.reconstructionFid = q.reconstructionFid;
        r.mpjpeMm = q.mpjpeMm;
        r.globalMpjpeMm = q.globalMpjpeMm;
        r.clustering = clusterByContent(q);
        results.push_back(std::move(r));
    }
    return results;
}

std::vector<CcditAblationResult> runCcditAblation(const std::vector<AblationRow>& rows,
                                                  const AblationOptions& options,
                                                  const std::filesystem::path& mocmaeRun,
                                                  const std::filesystem::path& textRun,
                                                  T2mProtocol& protocol,
                                                  const ModelSourceOptions& generation) {
    std::vector<CcditAblationResult> results;
    for (const AblationRow& row : rows) {
        const auto config = stages::CcditStageConfig::fromJson(rowConfig(options.baseConfig, row),
                                                               rowSource(options, row));
        const auto so = stageOptions(options, row);
        CcditAblationResult r;
        r.row = row;
        std::printf("ablate: ccDIT row %s -> %s\n", row.id.c_str(), so.out.string().c_str());
        std::fflush(stdout);  // before the trainer's progress on stderr
        r.trainSeconds =
            stages::trainCcdit(config, {mocmaeRun, textRun, std::nullopt}, so).run.seconds;
        const LoadedModel model = loadModelDirectory(so.out / "model");
        ModelSourceOptions gen = generation;
        if (row.guidanceScale >= 0.0f) gen.cfgScale = row.guidanceScale;
        ProgressBar bar("generate " + row.id, protocol.generatedMotions());
        int64_t generated = 0;
        r.t2m = protocol.model(row.name, modelMotionSource(model, gen, [&](int64_t n) {
                                   generated += n;
                                   bar.update(generated);
                               }));
        bar.finish();
        results.push_back(std::move(r));
    }
    return results;
}

MarkdownTable mocmaeAblationTable(const std::vector<MocmaeAblationResult>& results) {
    MarkdownTable t;
    t.header = {"Methods",      "Recon. FID ↓",        "MPJPE (mm) ↓",     "global MPJPE (mm)",
                "Silhouette ↑", "Calinski-Harabasz ↑", "Davies-Bouldin ↓", "5-NN accuracy ↑"};
    for (const auto& r : results) {
        const auto& c = r.clustering;
        t.rows.push_back({r.row.name, formatNumber(r.reconstructionFid), formatNumber(r.mpjpeMm, 1),
                          formatNumber(r.globalMpjpeMm, 1), c ? formatNumber(c->silhouette) : "-",
                          c ? formatNumber(c->calinskiHarabasz, 2) : "-",
                          c ? formatNumber(c->daviesBouldin) : "-",
                          c ? formatNumber(c->knn5) : "-"});
    }
    return t;
}

MarkdownTable ccditAblationTable(const std::vector<CcditAblationResult>& results) {
    MarkdownTable t;
    t.header = {"Methods", "FID ↓", "R-Precision top-1 ↑", "top-3 ↑", "MM-Dist ↓", "Diversity →"};
    for (const auto& r : results)
        t.rows.push_back({r.row.name, formatMeanCi(r.t2m.fid), formatMeanCi(r.t2m.top1),
                          formatMeanCi(r.t2m.top3), formatMeanCi(r.t2m.mmDist),
                          formatMeanCi(r.t2m.diversity)});
    return t;
}

nlohmann::json mocmaeAblationJson(const std::vector<MocmaeAblationResult>& results) {
    nlohmann::json rows = nlohmann::json::array();
    auto number = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
    for (const auto& r : results) {
        nlohmann::json j = {{"id", r.row.id},
                            {"name", r.row.name},
                            {"reconstruction_fid", number(r.reconstructionFid)},
                            {"mpjpe_mm", number(r.mpjpeMm)},
                            {"global_mpjpe_mm", number(r.globalMpjpeMm)},
                            {"train_seconds", r.trainSeconds}};
        if (const auto& c = r.clustering) {
            j["silhouette"] = c->silhouette;
            j["calinski_harabasz"] = c->calinskiHarabasz;
            j["davies_bouldin"] = c->daviesBouldin;
            j["knn5_accuracy"] = c->knn5;
        }
        rows.push_back(std::move(j));
    }
    return {{"study", "mocmae"}, {"rows", rows}};
}

nlohmann::json ccditAblationJson(const std::vector<CcditAblationResult>& results) {
    nlohmann::json rows = nlohmann::json::array();
    for (const auto& r : results) {
        nlohmann::json j = t2mRowJson(r.t2m);
        j["id"] = r.row.id;
        j["name"] = r.row.name;
        j["train_seconds"] = r.trainSeconds;
        rows.push_back(std::move(j));
    }
    return {{"study", "ccdit"}, {"rows", rows}};
}

}  // namespace come::eval
