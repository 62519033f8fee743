#include "train/stages/mocmae_stage.hpp"

#include <cstdio>
#include <stdexcept>

#include "model/mocmae_loss.hpp"
#include "runtime/model_directory.hpp"
#include "tensor/module_state.hpp"
#include "train/stages/motion_batches.hpp"
#include "train/stages/stage_config.hpp"

namespace come::stages {

namespace {

// Training defaults per base. The paper trains with AdamW + cosine at batch 64; its learning
// rate is not printed: 2e-4 (MoMask's tokenizer) with a 1,000-step warm-up.
train::TrainConfig mocmaeTrainDefaults(const std::string& base) {
    train::TrainConfig t;
    t.lr = 2e-4;
    t.batchSize = 64;
    t.warmupSteps = 1000;
    t.steps = 183000;  // 500 epochs of HumanML3D's 23,384 training clips at batch 64
    t.valEvery = 1000;
    t.checkpointEvery = 1000;
    if (base == "embedded") {
        t.batchSize = 32;
        t.warmupSteps = 200;
        t.steps = 6000;
        t.valEvery = 500;
        t.checkpointEvery = 250;
    } else if (base == "tiny") {
        t.batchSize = 4;
        t.warmupSteps = 5;
        t.steps = 50;
        t.lr = 2e-3;
        t.valEvery = 25;
        t.checkpointEvery = 25;
        t.logEvery = 5;
    }
    return t;
}

}  // namespace

nlohmann::json MocmaeStageConfig::toJson() const {
    return {{"stage", "mocmae"},
            {"base", base},
            {"model", model::toJson(model)},
            {"train", train.toJson()}};
}

MocmaeStageConfig MocmaeStageConfig::byName(const std::string& name) {
    MocmaeStageConfig c;
    c.base = name;
    c.model = model::modelConfigByName(name).mocmae;
    c.train = mocmaeTrainDefaults(name);
    return c;
}

MocmaeStageConfig MocmaeStageConfig::fromJson(const nlohmann::json& json,
                                              const std::string& source) {
    requireKnownKeys(json, {"stage", "base", "model", "train"}, source);
    MocmaeStageConfig c = byName(stageBase(json, "mocmae", source));
    c.model = model::moCmaeConfigFromJson(
        mergeOverrides(model::toJson(c.model), json.value("model", nlohmann::json()),
                       source + ": model"),
        source + ": model");
    model::validate(c.model);
    c.train = mergedTrainConfig(c.train, json, source);
    return c;
}

void applyOverrides(train::TrainConfig& train, const StageOptions& options) {
    if (options.steps >= 0) train.steps = options.steps;
    if (options.threads >= 0) train.threads = options.threads;
    if (!options.device.empty()) train.device = options.device;
    train.validate();
}

StageResult trainMocmae(const MocmaeStageConfig& configIn, const StageOptions& options) {
    MocmaeStageConfig config = configIn;
    applyOverrides(config.train, options);
    const MotionClips data = loadMotionClips(options.data, "train");
    std::optional<MotionClips> val;
    if (hasSplit(options.data, "val")) val = loadMotionClips(options.data, "val");
    const int multiple = 1 << config.model.downsampleLayers;
    const int maxFrames = static_cast<int>(config.model.maxFrames);

    train::seedEverything(config.train.seed);
    model::MoCmae net(config.model);
    train::Trainer trainer(config.train, *net, options.out);
    trainer.setStageConfig(config.toJson());
    trainer.setDatasetSize(data.size());
    trainer.onStep([&](train::StepContext& ctx) {
        const MotionBatch batch = trainingBatch(data, ctx.indices, ctx.seed, ctx.step,
                                                ctx.shardBegin, maxFrames, multiple);
        const auto x = batch.x.to(ctx.device);
        const auto mask = batch.frameMask.to(ctx.device);
        const auto out = net->forwardTrain(x, mask, ctx.sampleGenerator(0));
        const auto l = model::mocmaeLoss(config.model, x, mask, out);
        train::Losses losses{{"loss", l.total},
                             {"rec", l.reconstruction.detach()},
                             {"vel", l.velocity.detach()},
                             {"masked_rec", l.maskedReconstruction.detach()},
                             {"nce", l.contrastive.detach()}};
        if (config.model.variational) losses.emplace_back("kl", l.kl.detach());
        return losses;
    });
    if (val) {
        trainer.onValidate([&](const train::ValContext& ctx) {
            // Deterministic reconstruction of centred windows: the autoencoder's real error.
            double sum = 0.0, mse = 0.0;
            int64_t batches = 0;
            const int64_t chunk = 32;
            for (int64_t begin = 0; begin < val->size(); begin += chunk) {
                std::vector<int64_t> idx;
                for (int64_t i = begin; i < std::min(val->size(), begin + chunk); ++i)
                    idx.push_back(i);
                const MotionBatch b = evaluationBatch(*val, idx, maxFrames, multiple);
                const auto x = b.x.to(ctx.device);
                const auto mask = b.frameMask.to(ctx.device);
                const auto enc = net->encode(x, mask);
                const auto rec = net->decode(enc.mean, enc.latentMask, mask);
                sum +=
                    model::maskedSmoothL1(x, rec, mask, config.model.smoothL1Beta).item<double>();
                const auto m = mask.unsqueeze(-1).to(x.dtype());
                mse += ((rec - x).pow(2) * m).sum().item<double>() /
                       (m.sum().item<double>() * kFeatureDim);
                ++batches;
            }
            return train::Values{{"loss", sum / batches}, {"mse", mse / batches}};
        });
    }
    StageResult result;
    result.clips = data.size();
    result.run = trainer.run({options.resume, options.maxStepsThisRun});
    if (!result.run.stoppedEarly && trainer.distributed().isMain()) {
        saveTensors(runWeightsPath(options.out), trainer.modelTensors(true),
                    {{"stage", "mocmae"}, {"steps", std::to_string(result.run.endStep)}});
        saveNormalizationStats(data.stats, options.out);
    }
    return result;
}

FrozenMocmae loadMocmaeRun(const std::filesystem::path& runDir) {
    if (isModelDirectory(runDir)) {
        // A packaged model's autoencoder (its decoder possibly fine-tuned): a new ccDIT learns
        // the same latent space.
        LoadedModel model = loadModelDirectory(runDir);
        FrozenMocmae out{model.manifest.config.mocmae, model.mocmae};
        for (auto& p : out.net->parameters()) p.set_requires_grad(false);
        return out;
    }
    const nlohmann::json stage = readRunStage(runDir, "mocmae");
    FrozenMocmae out;
    out.config = model::moCmaeConfigFromJson(stage.at("model"),
                                             (runDir / "config.json").string() + ": stage.model");
    model::validate(out.config);
    out.net = model::MoCmae(out.config);
    loadModuleState(*out.net, loadRunWeights(runDir), runWeightsPath(runDir).string());
    out.net->eval();
    for (auto& p : out.net->parameters()) p.set_requires_grad(false);
    return out;
}

}  // namespace come::stages
