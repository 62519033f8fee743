// `come retrieval`: text-to-motion and motion-to-text retrieval (the paper's appendix A.2) with
// the model's own text encoder (sentence vectors) and MoCMAE encoder (pooled latents). The two
// spaces differ, so a ridge map from latents to sentence vectors is fitted on the training
// split; the test split is then ranked by distance of unit vectors (R@1/2/3/5/10, median rank).
#include <cstdio>

#include "come/args.hpp"
#include "come/command.hpp"
#include "come/skeleton/atomic_file.hpp"
#include "come/threads_option.hpp"
#include "eval/linear_alignment.hpp"
#include "eval/matching.hpp"
#include "eval/report_table.hpp"
#include "eval/retrieval_metrics.hpp"
#include "eval/tokenizer_quality.hpp"

namespace {

struct Pairs {
    torch::Tensor latents, sentences;
};

Pairs embedSplit(const come::LoadedModel& model, const come::MotionDataset& data, size_t limit) {
    std::vector<const come::FeatureClip*> clips;
    std::vector<std::string> captions;
    for (const auto& item : data.items) {
        if (item.texts.empty() || item.features.frames < 4) continue;
        clips.push_back(&item.features);
        captions.push_back(item.texts.front().caption);
        if (clips.size() >= limit) break;
    }
    if (clips.size() < 10)
        throw std::runtime_error(data.dir.string() + ": the " + data.split +
                                 " split has fewer than 10 captioned clips");
    Pairs p;
    p.latents = come::eval::pooledLatents(model, clips);
    std::vector<torch::Tensor> parts;
    torch::NoGradGuard noGrad;
    for (size_t b = 0; b < captions.size(); b += 64) {
        std::vector<std::string> slice(
            captions.begin() + static_cast<std::ptrdiff_t>(b),
            captions.begin() + static_cast<std::ptrdiff_t>(std::min(captions.size(), b + 64)));
        parts.push_back(model.textEncoder->encode(slice).sentence.to(torch::kFloat64));
    }
    p.sentences = torch::cat(parts, 0);
    return p;
}

std::vector<std::string> row(const std::string& name, const come::eval::RetrievalScores& s) {
    std::vector<std::string> r = {name};
    for (double v : s.recall) r.push_back(come::eval::formatNumber(100.0 * v, 2));
    r.push_back(come::eval::formatNumber(s.medianRank, 1));
    return r;
}

int runRetrieval(const std::vector<std::string>& argv) {
    const come::cli::Args args(argv, {"model", "data", "out", "max-train", "lambda", "threads"},
                               {});
    if (!args.positional().empty())
        throw come::cli::UsageError("unexpected argument '" + args.positional()[0] + "'");
    const int64_t maxTrain = args.integer("max-train", 20000);
    if (maxTrain < 10 || maxTrain > 10'000'000)
        throw come::cli::UsageError("--max-train must be in 10..1e7");
    const double lambda = args.number("lambda", 1e-2);
    if (!(lambda >= 0.0 && lambda <= 1e6))
        throw come::cli::UsageError("--lambda must be in 0..1e6");
    come::cli::applyThreadsOption(args);
    const come::LoadedModel model = come::loadModelDirectory(args.str("model"));
    const auto train = embedSplit(model, come::loadMotionDataset(args.str("data"), "train"),
                                  static_cast<size_t>(maxTrain));
    const auto test = embedSplit(model, come::loadMotionDataset(args.str("data"), "test"),
                                 static_cast<size_t>(-1));
    const auto map = come::eval::fitRidge(train.latents, train.sentences, lambda);
    const torch::Tensor motion = come::eval::unitRows(map.apply(test.latents));
    const torch::Tensor text = come::eval::unitRows(test.sentences);
    const torch::Tensor d = come::eval::euclideanDistances(text, motion);  // rows: captions
    come::eval::MarkdownTable t;
    t.header = {"Direction", "R@1 ↑", "R@2 ↑", "R@3 ↑", "R@5 ↑", "R@10 ↑", "MedR ↓"};
    t.rows.push_back(row("Text-to-motion", come::eval::retrievalScores(d)));
    t.rows.push_back(row("Motion-to-text", come::eval::retrievalScores(d.t())));
    std::string md = "# Retrieval (appendix A.2)\n\nModel `" + args.str("model") +
                     "`: default text encoder vs MoCMAE pooled latents through a ridge map "
                     "fitted on " +
                     std::to_string(train.latents.size(0)) + " training clips; all " +
                     std::to_string(test.latents.size(0)) +
                     " test clips (first caption each), recall in %.\n\n" +
                     come::eval::toMarkdown(t);
    if (auto out = args.optional("out")) come::writeFileAtomically(*out, md);
    std::printf("%s", md.c_str());
    return 0;
}

}  // namespace

COME_COMMAND("retrieval",
             "--model DIR --data DATASET [--out REPORT.md] [--max-train 20000] "
             "[--lambda 0.01] [--threads N]",
             "text-to-motion / motion-to-text retrieval R@k and median rank (appendix A.2)",
             runRetrieval);
