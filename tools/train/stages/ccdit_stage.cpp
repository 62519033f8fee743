#include "train/stages/ccdit_stage.hpp"

#include <cmath>
#include <functional>
#include <stdexcept>

#include "come/skeleton/progress.hpp"
#include "diffusion/forward_process.hpp"
#include "diffusion/loss_weighting.hpp"
#include "diffusion/noise_schedule.hpp"
#include "model/ccdit.hpp"
#include "tensor/module_state.hpp"
#include "train/rng_state.hpp"
#include "train/stages/ccdit_objective.hpp"
#include "train/stages/motion_batches.hpp"
#include "train/stages/packaging.hpp"
#include "train/stages/stage_config.hpp"
#include "train/stages/text_source.hpp"

namespace come::stages {

namespace fs = std::filesystem;

namespace {

train::TrainConfig ccditTrainDefaults(const std::string& base) {
    train::TrainConfig t;  // the paper's: AdamW, lr 1e-4, warm-up 100, cosine, EMA 0.999
    t.lr = 1e-4;
    t.warmupSteps = 100;
    t.batchSize = 64;
    t.steps = 183000;  // ~500 epochs of HumanML3D at batch 64
    t.valEvery = 1000;
    t.checkpointEvery = 1000;
    if (base == "embedded") {
        t.steps = 20000;
        t.lr = 2e-4;
        t.valEvery = 500;
        t.checkpointEvery = 250;
    } else if (base == "tiny") {
        t.batchSize = 8;
        t.lr = 2e-3;
        t.warmupSteps = 10;
        t.steps = 150;
        t.emaDecay = 0.9;
        t.valEvery = 50;
        t.checkpointEvery = 50;
        t.logEvery = 10;
    }
    return t;
}

diffusion::NoiseScheduleConfig scheduleFor(const model::CcditConfig& c) {
    diffusion::NoiseScheduleConfig s;
    s.numTrainTimesteps = c.numTrainTimesteps;
    s.zeroTerminalSnr = c.zeroTerminalSnr;
    return s;
}

// Starts `net` from the ccDIT of the packaged model `dir`: every weight copied, the text
// inputs' widened (copyWideningState); the configurations must agree but for the text sizes.
void startFromModel(model::CcditImpl& net, const fs::path& dir) {
    const LoadedModel init = loadModelDirectory(dir);
    model::CcditConfig expected = net.config(), found = init.manifest.config.ccdit;
    found.sentenceDim = expected.sentenceDim;
    found.wordDim = expected.wordDim;
    found.maxWords = expected.maxWords;
    if (model::toJson(found) != model::toJson(expected))
        throw std::runtime_error(dir.string() +
                                 ": its ccDIT's configuration differs from this stage's (only "
                                 "the text sizes may differ)");
    const auto missing = copyWideningState(*init.ccdit, net);
    if (!missing.empty())
        throw std::runtime_error(dir.string() + ": its ccDIT has no weight for " + missing.front());
    std::printf(
        "ccdit: starting from the ccDIT of %s (text inputs %lld -> %lld words, %lld -> "
        "%lld sentence features)\n",
        dir.string().c_str(), static_cast<long long>(init.manifest.config.ccdit.wordDim),
        static_cast<long long>(expected.wordDim),
        static_cast<long long>(init.manifest.config.ccdit.sentenceDim),
        static_cast<long long>(expected.sentenceDim));
}

}  // namespace

torch::Tensor diffusionLossWeights(const model::CcditConfig& config, const torch::Tensor& snr) {
    if (!config.useStableMinSnr) return torch::ones_like(snr);
    diffusion::LossWeightConfig w;
    w.gamma = config.minSnrGamma;
    w.phi = config.minSnrPhi;
    // Eq. 9 is the weight of the v loss. |v err|^2 = (1 + SNR) |x0 err|^2 and
    // |eps err|^2 = SNR |x0 err|^2, so the same weighting in x0 terms is w_v (1 + SNR) for an x0
    // target and w_v (1 + SNR) / SNR = min(1, gamma / SNR) (SNR + 1) / (SNR + phi) for epsilon.
    const auto wv = diffusion::lossWeights(w, snr);
    if (config.target == "v") return wv;
    if (config.target == "x0") return wv * (1.0 + snr);
    w.kind = diffusion::LossWeighting::MinSnr;  // min(1, gamma / SNR), 1 at SNR = 0
    return diffusion::lossWeights(w, snr) * (snr + 1.0) / (snr + config.minSnrPhi);
}

nlohmann::json CcditStageConfig::toJson() const {
    return {{"stage", "ccdit"},
            {"base", base},
            {"model", model::toJson(model)},
            {"train", train.toJson()},
            {"balance", balance.toJson()},
            {"caption_augmentation", augmentation.toJson()}};
}

CcditStageConfig CcditStageConfig::byName(const std::string& name) {
    CcditStageConfig c;
    c.base = name;
    c.model = model::modelConfigByName(name).ccdit;
    c.train = ccditTrainDefaults(name);
    return c;
}

CcditStageConfig CcditStageConfig::fromJson(const nlohmann::json& json, const std::string& source) {
    requireKnownKeys(json, {"stage", "base", "model", "train", "balance", "caption_augmentation"},
                     source);
    CcditStageConfig c = byName(stageBase(json, "ccdit", source));
    c.model = model::ccditConfigFromJson(
        mergeOverrides(model::toJson(c.model), json.value("model", nlohmann::json()),
                       source + ": model"),
        source + ": model");
    model::validate(c.model);
    c.train = mergedTrainConfig(c.train, json, source);
    if (json.contains("balance"))
        c.balance = train::BalanceConfig::fromJson(json["balance"], source);
    if (json.contains("caption_augmentation"))
        c.augmentation = train::CaptionAugmentationConfig::fromJson(
            json["caption_augmentation"], source, fs::path(source).parent_path());
    return c;
}

LatentStats measureLatentStats(model::MoCmae mocmae, const MotionClips& data, int maxFrames) {
    torch::NoGradGuard noGrad;
    const int multiple = 1 << mocmae->config().downsampleLayers;
    const int64_t channels = mocmae->config().latentDim;
    auto sum = torch::zeros({channels}, torch::kDouble);
    auto sumSq = torch::zeros({channels}, torch::kDouble);
    double count = 0.0;
    ProgressBar bar("latent stats", data.size());
    for (int64_t begin = 0; begin < data.size(); begin += 32) {
        std::vector<int64_t> idx;
        for (int64_t i = begin; i < std::min(data.size(), begin + 32); ++i) idx.push_back(i);
        const MotionBatch b = evaluationBatch(data, idx, maxFrames, multiple);
        const auto enc = mocmae->encode(b.x, b.frameMask);
        const auto z = enc.mean.to(torch::kDouble).reshape({-1, channels});
        const auto m = enc.latentMask.reshape({-1});
        const auto valid = z.index({m});
        sum += valid.sum(0);
        sumSq += valid.pow(2).sum(0);
        count += static_cast<double>(valid.size(0));
        bar.update(begin + static_cast<int64_t>(idx.size()));
    }
    bar.finish();
    const auto mean = sum / count;
    const auto var = (sumSq / count - mean.pow(2)).clamp_min(0.0);
    LatentStats stats;
    for (int64_t c = 0; c < channels; ++c) {
        stats.mean.push_back(static_cast<float>(mean[c].item<double>()));
        // A dead channel (constant) keeps unit scale instead of exploding.
        const double s = std::sqrt(var[c].item<double>());
        stats.std.push_back(static_cast<float>(s > 1e-6 ? s : 1.0));
    }
    return stats;
}

StageResult trainCcdit(const CcditStageConfig& configIn, const CcditRuns& runs,
                       const StageOptions& options) {
    CcditStageConfig config = configIn;
    applyOverrides(config.train, options);
    const MotionClips data = loadMotionClips(options.data, "train");
    std::optional<MotionClips> val;
    if (hasSplit(options.data, "val")) val = loadMotionClips(options.data, "val");
    FrozenMocmae mocmae = loadMocmaeRun(runs.mocmae);
    const TextSource text = loadTextSource(runs.text);

    // Dimensions fixed by the frozen stages.
    config.model.latentDim = mocmae.config.latentDim;
    const int64_t factor = int64_t{1} << mocmae.config.downsampleLayers;
    config.model.maxLatentTokens = (mocmae.config.maxFrames + factor - 1) / factor;
    config.model.sentenceDim = text.encoder->sentenceDim();
    config.model.wordDim = text.encoder->wordDim();
    config.model.maxWords = text.encoder->maxWords();
    model::validate(config.model);
    const int maxFrames = static_cast<int>(mocmae.config.maxFrames);

    const LatentStats stats = measureLatentStats(mocmae.net, data, maxFrames);
    CcditObjective objective(mocmae.net, text.encoder, config.model, stats,
                             scheduleFor(config.model));

    train::seedEverything(config.train.seed);
    model::Ccdit net(config.model);
    if (runs.init) startFromModel(*net, *runs.init);
    train::Trainer trainer(config.train, *net, options.out);
    nlohmann::json stage = config.toJson();
    stage["mocmae_run"] = fs::absolute(runs.mocmae).string();
    stage["text_run"] = fs::absolute(runs.text).string();
    if (runs.init) stage["init_model"] = fs::absolute(*runs.init).string();
    stage["latent_stats"] = {{"mean", stats.mean}, {"std", stats.std}};
    trainer.setStageConfig(stage);
    trainer.setDatasetSize(data.size(), sampleWeightsFor(config.balance, data, options.data));

    const train::CaptionAugmenter augmenter(config.augmentation, config.train.seed);
    trainer.onStep([&](train::StepContext& ctx) {
        MotionBatch b = trainingBatch(data, ctx.indices, ctx.seed, ctx.step, ctx.shardBegin,
                                      maxFrames, static_cast<int>(factor));
        for (size_t i = 0; i < b.captions.size(); ++i)
            b.captions[i] = augmenter.pick(b.captions[i], ctx.step, ctx.shardBegin + int64_t(i));
        torch::Tensor mse;
        const auto loss = objective.loss(
            *net, b, [&](int64_t i) { return ctx.sampleGenerator(i); },
            config.model.conditionDropProbability, ctx.device, &mse);
        return train::Losses{{"loss", loss}, {"mse", mse}};
    });
    const MotionClips& valData = val ? *val : data;
    trainer.onValidate([&](const train::ValContext& ctx) {
        // Fixed draws (seeded by position only), so validation losses are comparable over time.
        return objective.heldOut(*net, valData, 256, 977, ctx.device);
    });

    StageResult result;
    result.clips = data.size();
    result.run = trainer.run({options.resume, options.maxStepsThisRun});
    if (!result.run.stoppedEarly && trainer.distributed().isMain()) {
        saveTensors(runWeightsPath(options.out), trainer.modelTensors(true),
                    {{"stage", "ccdit"}, {"steps", std::to_string(result.run.endStep)}});
        PackageInputs inputs;
        inputs.mocmaeRun = runs.mocmae;
        inputs.textRun = runs.text;
        inputs.ccditRun = options.out;
        inputs.data = options.data;
        packageModel(inputs, options.out / "model");
    }
    return result;
}

}  // namespace come::stages
