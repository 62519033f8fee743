// `come eval-mocmae`: the motion autoencoder's quality on the test split: reconstruction FID
// and MPJPE (Table 2), latent clustering over the clips' content labels (Table 7: silhouette,
// Calinski-Harabasz, Davies-Bouldin, 5-NN accuracy) and a PCA scatter of the pooled latents.
#include <cstdio>

#include "come/args.hpp"
#include "come/command.hpp"
#include "come/skeleton/atomic_file.hpp"
#include "come/threads_option.hpp"
#include "eval/report_table.hpp"
#include "eval/scatter_plot.hpp"
#include "eval/tokenizer_quality.hpp"

namespace {

int runEvalMocmae(const std::vector<std::string>& argv) {
    const come::cli::Args args(
        argv, {"model", "data", "evaluator", "split", "out", "png", "name", "threads"}, {});
    if (!args.positional().empty())
        throw come::cli::UsageError("unexpected argument '" + args.positional()[0] + "'");
    come::cli::applyThreadsOption(args);
    const std::string split = args.str("split", "test");
    const std::string outPath = args.str("out");
    const come::MotionDataset data = come::loadMotionDataset(args.str("data"), split);
    const come::LoadedModel model = come::loadModelDirectory(args.str("model"));
    std::optional<come::eval::TrainedEvaluator> evaluator;
    if (auto dir = args.optional("evaluator")) evaluator = come::eval::TrainedEvaluator::load(*dir);
    std::vector<const come::DatasetItem*> items;
    for (const auto& item : data.items) items.push_back(&item);
    const auto q = come::eval::measureTokenizer(model, evaluator ? &*evaluator : nullptr, items);
    const std::string name = args.str("name", "MoCMAE");

    come::eval::MarkdownTable t2;
    t2.header = {"Methods", "FID ↓", "MPJPE (mm) ↓", "global MPJPE (mm)", "pelvis path (mm)"};
    t2.rows.push_back({name, come::eval::formatNumber(q.reconstructionFid),
                       come::eval::formatNumber(q.mpjpeMm, 1),
                       come::eval::formatNumber(q.globalMpjpeMm, 1),
                       come::eval::formatNumber(q.pelvisErrorMm, 1)});
    std::string md = "# Motion autoencoder quality\n\nModel `" + args.str("model") + "`, " + split +
                     " split, " + std::to_string(q.clips.size()) + " clips.\n\n";
    md +=
        "## Reconstruction (Table 2)\n\nMPJPE with each frame's joints relative to its pelvis "
        "(the paper's protocol); global MPJPE over world positions adds the drift of the "
        "integrated root trajectory; pelvis path is the mean world distance of the pelvis alone "
        "(the floor of trajectory control without the root path fit).\n\n" +
        come::eval::toMarkdown(t2);

    // Content labels (from labels.tsv); clips without one are left out of the clustering.
    if (const auto c = come::eval::clusterByContent(q)) {
        come::eval::MarkdownTable t7;
        t7.header = {"Methods", "Silhouette ↑", "Calinski-Harabasz ↑", "Davies-Bouldin ↓",
                     "5-NN accuracy ↑"};
        t7.rows.push_back({name, come::eval::formatNumber(c->silhouette),
                           come::eval::formatNumber(c->calinskiHarabasz, 2),
                           come::eval::formatNumber(c->daviesBouldin),
                           come::eval::formatNumber(c->knn5)});
        md += "\n## Latent clustering over " + std::to_string(c->names.size()) +
              " content labels (Table 7)\n\n" + come::eval::toMarkdown(t7);
        const std::string png = args.str("png", outPath + ".png");
        come::savePng(come::eval::scatterPlot(come::eval::pca2d(c->latents), c->labels, c->names,
                                              name + " latents (PCA), by content"),
                      png);
        md += "\nScatter: `" + png + "`\n";
    } else {
        md += "\nNo latent clustering: the split needs at least two content labels (labels.tsv).\n";
    }
    come::writeFileAtomically(outPath, md);
    std::printf("%s", md.c_str());
    return 0;
}

}  // namespace

COME_COMMAND("eval-mocmae",
             "--model DIR --data DATASET --out REPORT.md [--evaluator DIR] [--split test] "
             "[--png SCATTER.png] [--name MoCMAE] [--threads N]",
             "motion autoencoder quality: reconstruction FID, MPJPE (Table 2), latent "
             "clustering (Table 7) and a PCA scatter",
             runEvalMocmae);
