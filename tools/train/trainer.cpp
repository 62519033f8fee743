#include "train/trainer.hpp"

#include <cmath>
#include <csignal>
#include <cstdio>
#include <thread>

#include "come/skeleton/atomic_file.hpp"
#include "come/skeleton/progress.hpp"
#include "train/checkpoint.hpp"
#include "train/loss_plot.hpp"
#include "train/lr_schedule.hpp"
#include "train/optimizer.hpp"
#include "train/optimizer_state.hpp"
#include "train/rng_state.hpp"

namespace come::train {

namespace fs = std::filesystem;

std::atomic<bool> Trainer::stop_{false};

void Trainer::requestStop() {
    stop_.store(true);
}
bool Trainer::stopRequested() {
    return stop_.load();
}

namespace {

extern "C" void comeTrainStopHandler(int sig) {
    Trainer::requestStop();
    if (sig == SIGINT) std::signal(SIGINT, SIG_DFL);
}

constexpr size_t kMaxConfigBytes = size_t(16) << 20;

std::vector<torch::Tensor> values(const NamedTensors& named) {
    std::vector<torch::Tensor> out;
    for (const auto& [n, t] : named) out.push_back(t);
    return out;
}

std::string formatLoss(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4g", v);
    return buf;
}

}  // namespace

void Trainer::installSignalHandlers() {
    std::signal(SIGINT, comeTrainStopHandler);
    std::signal(SIGTERM, comeTrainStopHandler);
}

void seedEverything(uint64_t seed) {
    torch::manual_seed(seed);
}

torch::Generator StepContext::sampleGenerator(int64_t i) const {
    return makeCpuGenerator(
        mixSeed(seed, static_cast<uint64_t>(step), static_cast<uint64_t>(shardBegin + i)));
}

Trainer::Trainer(TrainConfig config, torch::nn::Module& model, fs::path runDir)
    : config_(std::move(config)), model_(model), runDir_(std::move(runDir)) {
    config_.validate();
}

Trainer::~Trainer() = default;

NamedTensors Trainer::modelTensors(bool useEma) const {
    NamedTensors out;
    std::map<std::string, torch::Tensor> averaged;
    if (useEma && ema_)
        for (const auto& [n, t] : ema_->shadow()) averaged[n] = t;
    for (const auto& item : model_.named_parameters(true)) {
        auto it = averaged.find(item.key());
        out.emplace_back(item.key(), (it != averaged.end() ? it->second : item.value()).detach());
    }
    for (const auto& item : model_.named_buffers(true))
        out.emplace_back(item.key(), item.value().detach());
    return out;
}

void Trainer::writeRunConfig(bool resume) {
    const auto path = runDir_ / "config.json";
    std::error_code ec;
    if (resume && fs::exists(path, ec)) {
        nlohmann::json previous;
        try {
            previous = nlohmann::json::parse(readFileLimited(path, kMaxConfigBytes));
        } catch (const nlohmann::json::exception& e) {
            throw std::runtime_error(path.string() + ": not valid JSON: " + e.what());
        }
        if (!previous.is_object() || !previous.contains("train"))
            throw std::runtime_error(path.string() + ": has no train object");
        const auto before = TrainConfig::fromJson(previous["train"], path.string() + ": train");
        const auto changed = resumeIncompatibilities(before, config_);
        if (!changed.empty()) {
            std::string list;
            for (const auto& c : changed) list += (list.empty() ? "" : ", ") + c;
            throw std::runtime_error(path.string() + ": --resume with changed " + list +
                                     " would not continue the run; restore them or use a new "
                                     "run folder");
        }
        if (before.steps != config_.steps)
            std::fprintf(stderr,
                         "train: steps changed from %lld to %lld; the cosine schedule "
                         "follows the new total\n",
                         static_cast<long long>(before.steps),
                         static_cast<long long>(config_.steps));
    }
    const nlohmann::json doc = {{"train", config_.toJson()}, {"stage", stageConfig_}};
    writeFileAtomically(path, doc.dump(2) + "\n");
}

torch::Device trainingDevice(const TrainConfig& config) {
    if (config.device == "cuda") {
        // Each distributed rank takes its local GPU.
        const auto env = DistributedEnv::fromEnvironment();
        return come::resolveDevice("cuda:" + std::to_string(env.localRank), "train.device");
    }
    return come::resolveDevice(config.device, "train.device");
}

void Trainer::setUp(const RunOptions& options) {
    at::set_num_threads(config_.threads > 0
                            ? config_.threads
                            : static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
    const auto env = DistributedEnv::fromEnvironment();
    if (config_.batchSize % env.worldSize != 0)
        throw std::runtime_error("training: batch_size " + std::to_string(config_.batchSize) +
                                 " is not divisible by WORLD_SIZE " +
                                 std::to_string(env.worldSize));
    device_ = trainingDevice(config_);
    model_.to(device_);
    dist_ = env.enabled() ? std::make_unique<Distributed>(env, config_.distributedBackend, device_)
                          : std::make_unique<Distributed>();

    params_ = trainableParameters(model_);
    if (params_.empty())
        throw std::runtime_error("training: the model has no trainable parameters");
    optimizer_ = makeAdamW(params_, config_.adamW());
    if (datasetSize_ > 0) sampler_ = BatchSampler(datasetSize_, config_.seed, sampleWeights_);

    CheckpointStore store(runDir_ / "checkpoints", config_.keepCheckpoints);
    if (dist_->isMain()) {
        fs::create_directories(runDir_);
        if (!options.resume && store.latest())
            throw std::runtime_error(runDir_.string() +
                                     " already holds checkpoints: pass --resume to continue "
                                     "it, or choose another output folder");
        writeRunConfig(options.resume);
    }
    dist_->barrier();  // the folder and config exist before anyone reads them

    std::optional<LoadedCheckpoint> checkpoint;
    if (options.resume) checkpoint = store.loadLatest();
    if (!checkpoint) {
        // Identical starting weights everywhere, whatever each process's initialisation drew.
        std::vector<torch::Tensor> all = values(modelTensors(false));
        dist_->broadcastFromMain(all);
    }
    // EMA starts from the (broadcast) initial weights; restore() overwrites it on resume.
    if (config_.emaDecay > 0) ema_ = std::make_unique<Ema>(params_, config_.emaDecay);
    if (checkpoint) restore(*checkpoint);
    if (dist_->isMain())
        log_ = std::make_unique<TrainingLog>(runDir_ / "log.jsonl", checkpoint ? startStep_ : -1);
}

void Trainer::restore(const LoadedCheckpoint& cp) {
    const std::string source = cp.dir.string();
    auto file = [&](const std::string& name) -> const std::map<std::string, torch::Tensor>& {
        auto it = cp.tensorFiles.find(name);
        if (it == cp.tensorFiles.end())
            throw std::runtime_error(source + ": checkpoint has no " + name + ".safetensors");
        return it->second;
    };
    {
        torch::NoGradGuard noGrad;
        const auto& weights = file("model");
        const auto mine = modelTensors(false);
        if (weights.size() != mine.size())
            throw std::runtime_error(source + ": model.safetensors holds " +
                                     std::to_string(weights.size()) + " tensors, the model has " +
                                     std::to_string(mine.size()));
        for (const auto& [name, t] : mine) {
            auto it = weights.find(name);
            if (it == weights.end())
                throw std::runtime_error(source + ": model.safetensors lacks " + name);
            if (it->second.sizes() != t.sizes())
                throw std::runtime_error(source + ": model tensor " + name + " has shape " +
                                         c10::str(it->second.sizes()) + ", the model has " +
                                         c10::str(t.sizes()));
            t.copy_(it->second);
        }
    }
    if (ema_) ema_->load(file("ema"), source + "/ema.safetensors");
    const auto& state = cp.state;
    auto field = [&](const char* key) -> const nlohmann::json& {
        auto it = state.find(key);
        if (it == state.end())
            throw std::runtime_error(source + "/state.json: state." + key + " is missing");
        return *it;
    };
    std::map<std::string, int64_t> steps;
    const auto& optSteps = field("optimizer_steps");
    if (!optSteps.is_object()) throw std::runtime_error(source + ": optimizer_steps not an object");
    for (auto it = optSteps.begin(); it != optSteps.end(); ++it) {
        if (!it.value().is_number_integer())
            throw std::runtime_error(source + ": optimizer_steps." + it.key() + " not an integer");
        steps[it.key()] = it.value().get<int64_t>();
    }
    importAdamWState(*optimizer_, params_, file("optimizer"), steps, source);
    if (!field("torch_rng").is_string())
        throw std::runtime_error(source + ": torch_rng not a string");
    setTorchCpuRngState(field("torch_rng").get<std::string>(), source);
    if (datasetSize_ > 0) sampler_.setState(field("sampler"), source);
    const auto& window = field("log_window");
    if (!window.is_object() || !window.contains("count") || !window["count"].is_number_integer() ||
        !window.contains("sums") || !window["sums"].is_array() || !window.contains("grad_norm") ||
        !window["grad_norm"].is_number())
        throw std::runtime_error(source + ": log_window is malformed");
    windowCount_ = window["count"].get<int64_t>();
    windowGradNorm_ = window["grad_norm"].get<double>();
    windowSums_.clear();
    for (const auto& entry : window["sums"]) {
        if (!entry.is_array() || entry.size() != 2 || !entry[0].is_string() ||
            !entry[1].is_number())
            throw std::runtime_error(source + ": log_window.sums is malformed");
        windowSums_.emplace_back(entry[0].get<std::string>(), entry[1].get<double>());
    }
    if (!field("elapsed_s").is_number())
        throw std::runtime_error(source + ": elapsed_s not a number");
    elapsedBefore_ = field("elapsed_s").get<double>();
    if (loadExtra_) loadExtra_(state.contains("extra") ? state["extra"] : nlohmann::json());
    startStep_ = cp.step;
    if (startStep_ > config_.steps)
        throw std::runtime_error(source + ": checkpoint is at step " + std::to_string(startStep_) +
                                 ", past the configured " + std::to_string(config_.steps));
}

void Trainer::saveCheckpoint(int64_t stepsDone) {
    if (dist_->isMain()) {
        Checkpoint cp;
        cp.step = stepsDone;
        cp.tensorFiles["model"] = modelTensors(false);
        if (ema_) cp.tensorFiles["ema"] = ema_->shadow();
        auto opt = exportAdamWState(*optimizer_, params_);
        cp.tensorFiles["optimizer"] = std::move(opt.tensors);
        nlohmann::json steps = nlohmann::json::object();
        for (const auto& [n, s] : opt.steps) steps[n] = s;
        nlohmann::json sums = nlohmann::json::array();
        for (const auto& [n, s] : windowSums_) sums.push_back({n, s});
        cp.state = {{"optimizer_steps", steps},
                    {"torch_rng", torchCpuRngState()},
                    {"log_window",
                     {{"count", windowCount_}, {"sums", sums}, {"grad_norm", windowGradNorm_}}},
                    {"world_size", dist_->worldSize()}};
        if (datasetSize_ > 0) cp.state["sampler"] = sampler_.state();
        if (saveExtra_) cp.state["extra"] = saveExtra_();
        cp.state["elapsed_s"] = elapsedNow_;
        CheckpointStore(runDir_ / "checkpoints", config_.keepCheckpoints).save(cp);
    }
    dist_->barrier();
}

Values Trainer::runValidation(int64_t stepsDone) {
    Values values;
    {
        torch::NoGradGuard noGrad;
        model_.eval();
        std::optional<Ema::Applied> applied;
        if (ema_ && config_.validateWithEma) applied.emplace(*ema_);
        values = validate_(ValContext{stepsDone, dist_->rank(), dist_->worldSize(), device_});
    }
    model_.train();
    std::vector<double> raw;
    for (const auto& [n, v] : values) raw.push_back(v);
    raw = dist_->average(raw);
    for (size_t i = 0; i < values.size(); ++i) values[i].second = raw[i];
    return values;
}

void Trainer::writePlot() {
    if (!log_) return;
    try {
        PlotOptions options;
        options.logScale = config_.plotLogScale;
        saveLossPlot(log_->records(), runDir_ / "loss.png", options);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "train: no loss plot yet: %s\n", e.what());
    }
}

RunResult Trainer::run(const RunOptions& options) {
    if (!step_) throw std::runtime_error("training: no step callback set");
    stop_.store(false);
    setUp(options);
    RunResult result;
    result.startStep = startStep_;
    const auto start = std::chrono::steady_clock::now();
    auto seconds = [&] {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    };
    auto windowStart = start;
    int64_t windowClips = 0;
    const int64_t end = options.maxStepsThisRun >= 0
                            ? std::min(config_.steps, startStep_ + options.maxStepsThisRun)
                            : config_.steps;
    std::unique_ptr<ProgressBar> bar;
    if (config_.progress && dist_->isMain() && end > startStep_)
        bar = std::make_unique<ProgressBar>("train", end - startStep_);
    const auto schedule = config_.schedule();
    const auto paramList = values(params_);
    model_.train();
    double running = std::nan("");
    int64_t s = startStep_;
    bool stopped = false;
    for (; s < end; ++s) {
        // Per-step seeding: dropout and other unseeded draws repeat on resume and do not depend
        // on what ran before (validation, a different number of steps per invocation).
        torch::manual_seed(mixSeed(config_.seed, static_cast<uint64_t>(s),
                                   0x100000000ull + static_cast<uint64_t>(dist_->rank())));
        StepContext ctx;
        ctx.step = s;
        ctx.rank = dist_->rank();
        ctx.worldSize = dist_->worldSize();
        ctx.globalBatch = config_.batchSize;
        ctx.shardBegin = ctx.shardSize() * ctx.rank;
        ctx.lr = learningRate(schedule, s);
        ctx.device = device_;
        ctx.seed = config_.seed;
        if (datasetSize_ > 0) {
            const auto global = sampler_.next(config_.batchSize);
            ctx.indices.assign(global.begin() + ctx.shardBegin,
                               global.begin() + ctx.shardBegin + ctx.shardSize());
        }
        setLearningRate(*optimizer_, ctx.lr);
        optimizer_->zero_grad();
        Losses losses = step_(ctx);
        if (losses.empty() || !losses[0].second.defined() || losses[0].second.numel() != 1)
            throw std::runtime_error(
                "training: the step callback must return the objective "
                "(a scalar tensor) first");
        losses[0].second.backward();
        dist_->averageGradients(paramList);
        const double gradNorm = clipGradNorm(paramList, config_.clipGradNorm);

        // Loss values averaged over processes, plus the stop flag, in one small collective.
        std::vector<double> scalars;
        for (const auto& [n, t] : losses)
            scalars.push_back(t.detach().to(torch::kDouble).item<double>());
        scalars.push_back(stop_.load() ? 1.0 : 0.0);
        scalars = dist_->average(scalars);
        if (!std::isfinite(scalars[0]) || !std::isfinite(gradNorm))
            throw std::runtime_error("training diverged at step " + std::to_string(s) + ": loss " +
                                     std::to_string(scalars[0]) + ", gradient norm " +
                                     std::to_string(gradNorm) +
                                     " (the last checkpoint is intact; lower lr or clip)");
        optimizer_->step();
        if (ema_) ema_->update();

        if (windowSums_.size() != losses.size()) {
            windowSums_.clear();
            for (const auto& [n, t] : losses) windowSums_.emplace_back(n, 0.0);
        }
        for (size_t i = 0; i < losses.size(); ++i) windowSums_[i].second += scalars[i];
        windowGradNorm_ += gradNorm;
        ++windowCount_;
        windowClips += config_.batchSize;
        running = std::isnan(running) ? scalars[0] : 0.95 * running + 0.05 * scalars[0];

        const int64_t done = s + 1;
        const bool last = done == config_.steps;
        const bool wantVal =
            validate_ && (last || (config_.valEvery > 0 && done % config_.valEvery == 0));
        const bool wantLog = wantVal || last || done % config_.logEvery == 0;
        stopped = scalars.back() > 0.0;
        const bool wantCheckpoint =
            last || stopped || done == end || done % config_.checkpointEvery == 0;
        if (wantLog) {
            LogRecord record;
            record.step = done;
            record.lr = ctx.lr;
            for (const auto& [n, sum] : windowSums_) record.train[n] = sum / windowCount_;
            record.gradNorm = windowGradNorm_ / windowCount_;
            const double windowSeconds =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - windowStart)
                    .count();
            record.clipsPerSecond = windowSeconds > 0 ? windowClips / windowSeconds : 0.0;
            if (wantVal)
                for (const auto& [n, v] : runValidation(done)) record.val[n] = v;
            record.elapsedSeconds = elapsedBefore_ + seconds();
            if (log_) log_->append(record);
            result.lastRecord = record;
            windowSums_.clear();
            windowCount_ = 0;
            windowGradNorm_ = 0.0;
            windowClips = 0;
            windowStart = std::chrono::steady_clock::now();
        }
        if (wantCheckpoint) {
            elapsedNow_ = elapsedBefore_ + seconds();
            saveCheckpoint(done);
        }
        if (wantVal) writePlot();  // not at every checkpoint: plotting is not free
        if (bar)
            bar->update(done - startStep_, "step " + std::to_string(done) + "/" +
                                               std::to_string(config_.steps) + " loss " +
                                               formatLoss(running) + " lr " + formatLoss(ctx.lr));
        if (stopped) {
            ++s;
            break;
        }
    }
    if (bar) bar->finish("loss " + formatLoss(running));
    writePlot();
    result.endStep = s;
    result.stoppedEarly = s < config_.steps;
    result.seconds = seconds();
    result.clipsPerSecond =
        result.seconds > 0
            ? static_cast<double>((s - startStep_) * config_.batchSize) / result.seconds
            : 0.0;
    return result;
}

}  // namespace come::train
