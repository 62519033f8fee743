#include "eval/finetune_report.hpp"

#include "eval/report_table.hpp"
#include "eval/t2m_protocol.hpp"
#include "train/stages/ccdit_finetune.hpp"
#include "train/stages/motion_batches.hpp"

namespace come::eval {

namespace fs = std::filesystem;

namespace {

nlohmann::json rowJson(const T2mRow& r) {
    auto value = [](const MeanCi& v) { return nlohmann::json{{"mean", v.mean}, {"ci95", v.ci95}}; };
    return {{"name", r.name},
            {"r_precision_top1", value(r.top1)},
            {"r_precision_top2", value(r.top2)},
            {"r_precision_top3", value(r.top3)},
            {"fid", value(r.fid)},
            {"mm_dist", value(r.mmDist)},
            {"diversity", value(r.diversity)}};
}

}  // namespace

std::string heldOutSplit(const fs::path& data) {
    return stages::hasSplit(data, "test") ? "test" : stages::hasSplit(data, "val") ? "val" : "";
}

double knownWordShare(const CaptionVocabulary& vocabulary,
                      const std::vector<const DatasetText*>& texts) {
    int64_t words = 0, known = 0;
    for (const auto* t : texts) {
        const auto e = vocabulary.encode(*t);
        for (size_t i = 1; i + 1 < e.words.size(); ++i) {  // between <sos> and <eos>
            ++words;
            known += e.words[i] != CaptionVocabulary::kUnk;
        }
    }
    return words ? double(known) / double(words) : 0.0;
}

FinetuneReport finetuneReport(const LoadedModel& base, const LoadedModel& tuned,
                              const fs::path& data, TrainedEvaluator* evaluator,
                              const FinetuneReportOptions& options,
                              const std::function<void(int64_t)>& onGenerated) {
    FinetuneReport report;
    report.split = heldOutSplit(data);
    std::string md = "### Held-out report\n\n";
    if (report.split.empty()) {
        md += "The dataset has no test or val split: nothing held out to measure.\n";
        report.markdown = md;
        report.json = {{"split", nullptr}};
        return report;
    }
    const stages::MotionClips clips =
        stages::loadMotionClips(data, report.split, &base.featureStats);
    const auto lossBase = stages::heldOutDiffusionLoss(base, clips);
    const auto lossTuned = stages::heldOutDiffusionLoss(tuned, clips);
    auto value = [](const train::Values& v, const char* key) {
        for (const auto& [k, x] : v)
            if (k == key) return x;
        return 0.0;
    };
    md += "The " + report.split + " split (" + std::to_string(clips.size()) +
          " clips). Diffusion loss of the ccDIT with the same "
          "fixed noise and timesteps for both models (Stable-Min-SNR weighted, and plain MSE):\n\n";
    MarkdownTable loss{{"model", "weighted loss", "MSE"}, {}};
    loss.rows.push_back({"base", formatNumber(value(lossBase, "loss"), 4),
                         formatNumber(value(lossBase, "mse"), 4)});
    loss.rows.push_back({"fine-tuned", formatNumber(value(lossTuned, "loss"), 4),
                         formatNumber(value(lossTuned, "mse"), 4)});
    md += toMarkdown(loss);
    report.json = {
        {"split", report.split},
        {"clips", clips.size()},
        {"diffusion_loss",
         {{"base", {{"loss", value(lossBase, "loss")}, {"mse", value(lossBase, "mse")}}},
          {"fine_tuned", {{"loss", value(lossTuned, "loss")}, {"mse", value(lossTuned, "mse")}}}}}};

    if (!evaluator) {
        md += "\nNo evaluator given (`--evaluator DIR`): no R-precision or FID.\n";
        report.markdown = md;
        return report;
    }
    const MotionDataset dataset = loadMotionDataset(data, report.split);
    std::vector<const DatasetItem*> items;
    std::vector<const DatasetText*> texts;
    for (const auto& item : dataset.items) {
        items.push_back(&item);
        for (const auto& t : item.texts) texts.push_back(&t);
    }
    const double known = knownWordShare(evaluator->vocabulary(), texts);
    report.json["evaluator_known_words"] = known;
    if (known < options.minimumKnownWords) {
        md += "\nThe evaluator knows " + formatNumber(100.0 * known, 1) +
              "% of the held-out captions' words (below " +
              formatNumber(100.0 * options.minimumKnownWords, 0) +
              "%): its R-precision would not measure them. Train an evaluator on the combined "
              "data (`come train evaluator --data DATASET`) and run `come eval` with it.\n";
        report.markdown = md;
        return report;
    }
    if (items.size() < 32) {
        md += "\nR-precision needs 32 held-out clips; the split has " +
              std::to_string(items.size()) + ".\n";
        report.markdown = md;
        return report;
    }
    T2mOptions t2m;
    t2m.repeats = options.repeats;
    t2m.mmCaptions = 0;
    t2m.seed = options.seed;
    T2mProtocol protocol(*evaluator, items, t2m);
    const T2mRow real = protocol.groundTruth("Real motion");
    const T2mRow before =
        protocol.model("base", modelMotionSource(base, options.generation, onGenerated));
    const T2mRow after =
        protocol.model("fine-tuned", modelMotionSource(tuned, options.generation, onGenerated));
    md += "\nT2M protocol with the evaluator (it knows " + formatNumber(100.0 * known, 1) +
          "% of the held-out captions' words): " + std::to_string(options.repeats) +
          " repeats, mean ± 95% confidence interval, CFG " +
          formatNumber(options.generation.cfgScale, 1) + ", " +
          std::to_string(options.generation.steps) + " steps.\n\n" +
          toMarkdown(t2mTable({real, before, after}));
    report.json["t2m"] = {rowJson(real), rowJson(before), rowJson(after)};
    // Per content: where a fine-tune on a few contents shows, and the cost on the others.
    MarkdownTable contents{{"content", "pairs", "real motion", "base", "fine-tuned"}, {}};
    nlohmann::json byContent = nlohmann::json::object();
    for (const auto& [content, r] : real.top3ByContent) {
        const auto rate = [&](const T2mRow& row) {
            const auto it = row.top3ByContent.find(content);
            return it == row.top3ByContent.end() ? 0.0 : it->second.rate();
        };
        contents.rows.push_back({content, std::to_string(r.pairs), formatNumber(r.rate()),
                                 formatNumber(rate(before)), formatNumber(rate(after))});
        byContent[content] = {{"pairs", r.pairs},
                              {"real", r.rate()},
                              {"base", rate(before)},
                              {"fine_tuned", rate(after)}};
    }
    if (!contents.rows.empty()) {
        md +=
            "\nR-precision top 3 by content (each content's pairs in the same batches of 32, "
            "pooled over the repeats; few pairs make a content's rate coarse):\n\n" +
            toMarkdown(contents);
        report.json["r_precision_top3_by_content"] = byContent;
    }
    report.markdown = md;
    return report;
}

}  // namespace come::eval
