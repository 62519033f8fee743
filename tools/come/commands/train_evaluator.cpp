// `come train-evaluator`: trains the T2M-style evaluator (caption and motion encoders) on a
// dataset's training split, then reports its own quality on the test split (`come train
// evaluator` dispatches here).
#include <cstdio>

#include "come/args.hpp"
#include "come/command.hpp"
#include "come/skeleton/dataset.hpp"
#include "eval/evaluator_training.hpp"

namespace {

std::vector<const come::DatasetItem*> itemPointers(const come::MotionDataset& d) {
    std::vector<const come::DatasetItem*> out;
    for (const auto& item : d.items) out.push_back(&item);
    return out;
}

int runTrainEvaluator(const std::vector<std::string>& argv) {
    const come::cli::Args args(argv,
                               {"data", "out", "run", "steps", "batch", "lr", "seed", "threads",
                                "val-every", "checkpoint-every", "device", "embed-dim", "balance",
                                "balance-power"},
                               {"resume", "no-progress"});
    if (!args.positional().empty())
        throw come::cli::UsageError("unexpected argument '" + args.positional()[0] + "'");
    const std::filesystem::path data = args.str("data");
    const std::filesystem::path out = args.str("out");
    const std::filesystem::path runDir = args.str("run", out.string() + ".run");

    come::eval::EvaluatorTrainingOptions options;
    auto& t = options.train;
    t.steps = args.integer("steps", 3000);
    t.batchSize = args.integer("batch", 64);
    t.lr = args.number("lr", 1e-3);
    t.warmupSteps = std::min<int64_t>(200, t.steps / 10);
    t.seed = static_cast<uint64_t>(args.integer("seed", 1));
    t.threads = static_cast<int>(args.integer("threads", 0));
    t.valEvery = args.integer("val-every", 500);
    t.checkpointEvery = args.integer("checkpoint-every", 500);
    t.device = args.str("device", "cpu");
    t.emaDecay = 0.99;
    t.progress = !args.has("no-progress");
    if (t.steps < 1 || t.steps > 10'000'000) throw come::cli::UsageError("--steps must be 1..1e7");
    if (t.batchSize < 2 || t.batchSize > 4096)
        throw come::cli::UsageError("--batch must be in 2..4096");
    options.model.embedDim = args.integer("embed-dim", options.model.embedDim);
    options.resume = args.has("resume");
    options.balance = come::train::BalanceConfig::fromJson(
        {{"by", args.str("balance", "none")}, {"power", args.number("balance-power", 1.0)}},
        "--balance");
    t.validate();

    const come::MotionDataset train = come::loadMotionDataset(data, "train");
    std::optional<come::MotionDataset> val;
    if (std::filesystem::exists(data / "val.txt")) val = come::loadMotionDataset(data, "val");
    std::printf("evaluator: %zu training clips, %zu validation clips\n", train.items.size(),
                val ? val->items.size() : size_t{0});
    const nlohmann::json provenance = {{"data", come::datasetName(data)},
                                       {"split", "train"}};
    const auto result = come::eval::trainEvaluator(
        itemPointers(train), val ? itemPointers(*val) : std::vector<const come::DatasetItem*>{},
        options, runDir, out, provenance);

    // Its own quality on the held-out test split, stored with it.
    if (std::filesystem::exists(data / "test.txt")) {
        const come::MotionDataset test = come::loadMotionDataset(data, "test");
        come::eval::TrainedEvaluator evaluator = come::eval::TrainedEvaluator::load(out);
        const auto q = come::eval::evaluatorQuality(evaluator, itemPointers(test));
        nlohmann::json training = evaluator.training();
        training["test"] = q.toJson();
        evaluator.save(out, training);
        std::printf(
            "evaluator on ground-truth test motions (%lld clips): R-precision top1 %.3f "
            "top2 %.3f top3 %.3f, MM-Dist %.3f\n",
            static_cast<long long>(q.clips), q.top1, q.top2, q.top3, q.mmDist);
    }
    std::printf("wrote %s (%lld steps, %.1f s)\n", out.string().c_str(),
                static_cast<long long>(result.steps), result.seconds);
    return 0;
}

}  // namespace

COME_COMMAND("train-evaluator",
             "--data DATASET --out DIR [--steps 3000] [--batch 64] [--lr 1e-3] [--run RUNDIR] "
             "[--resume] [--seed 1] [--threads N] [--device cpu] [--balance none|content|content_style] "
             "[--balance-power 1]",
             "train the T2M-style evaluator (caption + motion encoders) on the training split",
             runTrainEvaluator);
