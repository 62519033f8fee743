#pragma once
// The generic training loop every stage (MoCMAE, text encoder, ccDIT, ControlNet, evaluator)
// plugs into. A stage supplies the model, a step callback that returns named losses for its
// shard of the batch, and optionally a validation callback; the Trainer does the rest:
// AdamW + warm-up/cosine schedule, gradient clipping, EMA, data-parallel gradient averaging,
// the JSONL log and loss plot, the progress bar, crash-safe checkpoints and exact resume.
//
//   train::Trainer trainer(config, *model, runDir);
//   trainer.setDatasetSize(dataset.size());
//   trainer.onStep([&](train::StepContext& ctx) {
//       auto batch = dataset.batch(ctx.indices);          // this process's shard
//       auto out = model->loss(batch, ctx);               // per-sample noise:
//       ctx.sampleGenerator(i) return train::Losses{{"loss", out.total}, {"rec", out.rec}};
//   });
//   trainer.onValidate([&](const train::ValContext&) { return train::Values{{"loss", ...}}; });
//   trainer.run({.resume = args.has("resume")});
#include <torch/torch.h>

#include <atomic>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "runtime/compute_device.hpp"
#include "train/batch_sampler.hpp"
#include "train/checkpoint.hpp"
#include "train/distributed.hpp"
#include "train/ema.hpp"
#include "train/train_config.hpp"
#include "train/training_log.hpp"

namespace come::train {

// The device a training run's config names ("cuda": this distributed rank's local GPU); throws
// come::DeviceUnavailable where this build or machine has none. Frozen networks a stage feeds
// the trained one (the ControlNet's ccDIT and decoder) go there too.
torch::Device trainingDevice(const TrainConfig& config);

// What a step callback sees. All fields are identical on every process except `rank`,
// `indices` and `shardBegin`.
struct StepContext {
    int64_t step = 0;  // 0-based index of this update
    int rank = 0;
    int worldSize = 1;
    int64_t globalBatch = 0;  // clips in the whole step, over all processes
    int64_t shardBegin = 0;   // this process's clips are global batch positions [shardBegin, +n)
    // This process's dataset indices (when setDatasetSize was called), in batch order.
    std::vector<int64_t> indices;
    double lr = 0.0;
    torch::Device device = torch::kCPU;
    uint64_t seed = 0;  // the run's seed

    int64_t shardSize() const { return globalBatch / worldSize; }
    // A CPU generator for the clip at position `shardBegin + i` of the global batch, seeded
    // from (seed, step, position): per-clip noise, masks and timesteps drawn from it do not
    // depend on how the batch is split across processes. Draw on the CPU, then move.
    torch::Generator sampleGenerator(int64_t i) const;
};

using Losses = std::vector<std::pair<std::string, torch::Tensor>>;  // first: the objective
using Values = std::vector<std::pair<std::string, double>>;
using StepFn = std::function<Losses(StepContext&)>;

struct ValContext {
    int64_t step = 0;  // updates done
    int rank = 0;
    int worldSize = 1;
    torch::Device device = torch::kCPU;
};
// Runs with the model in eval mode, no gradients and (validate_with_ema) the EMA weights.
// Each process may evaluate its own share; the returned values are averaged over processes.
using ValidateFn = std::function<Values(const ValContext&)>;

struct RunOptions {
    bool resume = false;  // continue from RUN/checkpoints/latest (a fresh start when there is none)
    // Stop (with a checkpoint) after this many updates in this invocation; -1 = run to the end.
    int64_t maxStepsThisRun = -1;
};

struct RunResult {
    int64_t startStep = 0;  // updates done before this invocation (resumed)
    int64_t endStep = 0;    // updates done at the end
    bool stoppedEarly = false;
    double seconds = 0.0;
    double clipsPerSecond = 0.0;
    std::optional<LogRecord> lastRecord;
};

class Trainer {
  public:
    Trainer(TrainConfig config, torch::nn::Module& model, std::filesystem::path runDir);
    ~Trainer();

    void onStep(StepFn fn) { step_ = std::move(fn); }
    void onValidate(ValidateFn fn) { validate_ = std::move(fn); }
    // Enables the built-in sampler: each step's global batch is drawn from an epoch-shuffled
    // permutation of [0, n), and StepContext::indices holds this process's share. With
    // `weights` (one per item), epochs are drawn by weight instead (class-balanced sampling).
    void setDatasetSize(int64_t n, std::vector<double> weights = {}) {
        datasetSize_ = n;
        sampleWeights_ = std::move(weights);
    }
    // Stage configuration stored in RUN/config.json beside the training options.
    void setStageConfig(nlohmann::json stage) { stageConfig_ = std::move(stage); }
    // Extra stage state carried in checkpoints (e.g. a curriculum position).
    void setExtraState(std::function<nlohmann::json()> save,
                       std::function<void(const nlohmann::json&)> load) {
        saveExtra_ = std::move(save);
        loadExtra_ = std::move(load);
    }

    RunResult run(const RunOptions& options = {});

    const TrainConfig& config() const { return config_; }
    const std::filesystem::path& runDir() const { return runDir_; }
    torch::Device device() const { return device_; }
    // Valid after run() started (or finished).
    Ema* ema() { return ema_.get(); }
    Distributed& distributed() { return *dist_; }
    torch::optim::AdamW& optimizer() { return *optimizer_; }
    // The model's parameters and buffers as saved in checkpoints; with `useEma`, trainable
    // parameters are replaced by their EMA (the weights to ship).
    NamedTensors modelTensors(bool useEma) const;

    // Ask a running loop to write a checkpoint and return (async-signal-safe).
    static void requestStop();
    static bool stopRequested();
    // SIGINT and SIGTERM call requestStop (a second SIGINT kills as usual).
    static void installSignalHandlers();

  private:
    void setUp(const RunOptions& options);
    void writeRunConfig(bool resume);
    void saveCheckpoint(int64_t stepsDone);
    void restore(const LoadedCheckpoint& checkpoint);
    Values runValidation(int64_t stepsDone);
    void writePlot();

    TrainConfig config_;
    torch::nn::Module& model_;
    std::filesystem::path runDir_;
    torch::Device device_ = torch::kCPU;
    StepFn step_;
    ValidateFn validate_;
    int64_t datasetSize_ = 0;
    std::vector<double> sampleWeights_;
    nlohmann::json stageConfig_ = nlohmann::json::object();
    std::function<nlohmann::json()> saveExtra_;
    std::function<void(const nlohmann::json&)> loadExtra_;

    std::unique_ptr<Distributed> dist_;
    NamedTensors params_;
    std::unique_ptr<torch::optim::AdamW> optimizer_;
    std::unique_ptr<Ema> ema_;
    BatchSampler sampler_;
    std::unique_ptr<TrainingLog> log_;
    int64_t startStep_ = 0;
    double elapsedBefore_ = 0.0;  // wall time of earlier invocations (from the checkpoint)
    double elapsedNow_ = 0.0;     // total wall time at the checkpoint being written
    // The log window (sums since the last logged step), checkpointed so that a resumed run
    // logs the same averages as an uninterrupted one.
    std::vector<std::pair<std::string, double>> windowSums_;
    int64_t windowCount_ = 0;
    double windowGradNorm_ = 0.0;

    static std::atomic<bool> stop_;
};

// Seeds LibTorch's generators (call before building a model so that initial weights repeat).
void seedEverything(uint64_t seed);

}  // namespace come::train
