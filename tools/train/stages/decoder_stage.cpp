#include "train/stages/decoder_stage.hpp"

#include <stdexcept>

#include "model/mocmae_loss.hpp"
#include "model/root_trajectory.hpp"
#include "runtime/model_directory.hpp"
#include "tensor/module_state.hpp"
#include "train/stages/model_patch.hpp"
#include "train/stages/motion_batches.hpp"
#include "train/stages/stage_config.hpp"

namespace come::stages {

namespace fs = std::filesystem;

namespace {

// A fine-tune of a trained decoder: a short warm-up and a learning rate below the MoCMAE
// stage's own (the weights start near a minimum).
train::TrainConfig decoderTrainDefaults(const std::string& base) {
    train::TrainConfig t;
    t.lr = 1e-4;
    t.batchSize = 64;
    t.warmupSteps = 200;
    t.steps = 20000;
    t.valEvery = 1000;
    t.checkpointEvery = 1000;
    if (base == "embedded") {
        t.batchSize = 32;
        t.warmupSteps = 50;
        t.steps = 3000;
        t.valEvery = 250;
        t.checkpointEvery = 100;
    } else if (base == "tiny") {
        t.batchSize = 4;
        t.warmupSteps = 2;
        t.steps = 20;
        t.lr = 1e-3;
        t.valEvery = 10;
        t.checkpointEvery = 10;
        t.logEvery = 5;
    }
    return t;
}

}  // namespace

nlohmann::json DecoderStageConfig::toJson() const {
    return {{"stage", "decoder"},
            {"base", base},
            {"train", train.toJson()},
            {"root_position_weight", rootPositionWeight}};
}

DecoderStageConfig DecoderStageConfig::byName(const std::string& name) {
    (void)model::modelConfigByName(name);  // rejects unknown bases with the list of names
    DecoderStageConfig c;
    c.base = name;
    c.train = decoderTrainDefaults(name);
    return c;
}

DecoderStageConfig DecoderStageConfig::fromJson(const nlohmann::json& json,
                                                const std::string& source) {
    requireKnownKeys(json, {"stage", "base", "train", "root_position_weight"}, source);
    DecoderStageConfig c = byName(stageBase(json, "decoder", source));
    c.train = mergedTrainConfig(c.train, json, source);
    if (json.contains("root_position_weight")) {
        const auto& w = json["root_position_weight"];
        if (!w.is_number() || !(w.get<double>() >= 0.0 && w.get<double>() <= 1e3))
            throw std::runtime_error(source +
                                     ": root_position_weight: must be a number in [0, 1000]");
        c.rootPositionWeight = w.get<double>();
    }
    return c;
}

StageResult trainDecoder(const DecoderStageConfig& configIn, const fs::path& modelDir,
                         const StageOptions& options) {
    DecoderStageConfig config = configIn;
    applyOverrides(config.train, options);
    LoadedModel loaded = loadModelDirectory(modelDir);
    // Normalised as the model was trained, whatever data it is.
    const MotionClips data = loadMotionClips(options.data, "train", &loaded.featureStats);
    std::optional<MotionClips> val;
    if (hasSplit(options.data, "val"))
        val = loadMotionClips(options.data, "val", &loaded.featureStats);
    const model::MoCmaeConfig& mc = loaded.manifest.config.mocmae;
    const int multiple = 1 << mc.downsampleLayers;
    const int maxFrames = static_cast<int>(mc.maxFrames);

    train::seedEverything(config.train.seed);
    model::MoCmae net = loaded.mocmae;
    // Only the decoder learns (the optimiser takes the parameters that require gradients).
    for (auto& p : net->parameters()) p.set_requires_grad(false);
    for (auto& p : net->named_parameters())
        if (p.key().rfind("decoder.", 0) == 0) p.value().set_requires_grad(true);
    train::Trainer trainer(config.train, *net, options.out);
    nlohmann::json stage = config.toJson();
    stage["model_dir"] = fs::absolute(modelDir).string();
    stage["model"] = model::toJson(mc);
    trainer.setStageConfig(stage);
    trainer.setDatasetSize(data.size());

    const auto featureMean = torch::tensor(data.stats.mean).view({1, 1, kFeatureDim});
    const auto featureStd = torch::tensor(data.stats.std).view({1, 1, kFeatureDim});
    struct Reconstruction {
        torch::Tensor total, features, velocity, pelvisError;
    };
    auto reconstruct = [&](const MotionBatch& b, torch::Device device) {
        const auto x = b.x.to(device);
        const auto mask = b.frameMask.to(device);
        model::MoCmaeEncoding enc;
        {
            torch::NoGradGuard noGrad;
            net->encoder()->eval();  // the frozen encoder's deterministic posterior mean
            enc = net->encode(x, mask);
        }
        const auto rec = net->decode(enc.mean, enc.latentMask, mask);
        Reconstruction r;
        r.features = model::maskedSmoothL1(x, rec, mask, mc.smoothL1Beta);
        r.velocity = model::maskedVelocitySmoothL1(x, rec, mask, mc.smoothL1Beta);
        r.total = r.features + mc.velocityWeight * r.velocity;
        // The pelvis path the features integrate to (metres): per-frame velocities that are each
        // nearly right can still drift far over a clip, which is what trajectory control sees.
        const auto fm = featureMean.to(device), fs = featureStd.to(device);
        const auto path = model::rootPositionsFromFeatures(rec * fs + fm);
        const auto truth = model::rootPositionsFromFeatures(x * fs + fm);
        const auto frames = mask.to(rec.scalar_type());
        r.pelvisError = ((path - truth).pow(2).sum(-1).add(1e-12).sqrt() * frames).sum() /
                        frames.sum().clamp_min(1.0);
        if (config.rootPositionWeight > 0.0)
            r.total = r.total + config.rootPositionWeight * r.pelvisError;
        return r;
    };
    trainer.onStep([&](train::StepContext& ctx) {
        const MotionBatch b = trainingBatch(data, ctx.indices, ctx.seed, ctx.step, ctx.shardBegin,
                                            maxFrames, multiple);
        const Reconstruction r = reconstruct(b, ctx.device);
        return train::Losses{{"loss", r.total},
                             {"rec", r.features.detach()},
                             {"vel", r.velocity.detach()},
                             {"pelvis_err_m", r.pelvisError.detach()}};
    });
    if (val) {
        trainer.onValidate([&](const train::ValContext& ctx) {
            torch::NoGradGuard noGrad;
            double loss = 0.0, pelvis = 0.0;
            int64_t batches = 0;
            for (int64_t begin = 0; begin < val->size(); begin += 32) {
                std::vector<int64_t> idx;
                for (int64_t i = begin; i < std::min(val->size(), begin + 32); ++i)
                    idx.push_back(i);
                const Reconstruction r =
                    reconstruct(evaluationBatch(*val, idx, maxFrames, multiple), ctx.device);
                loss += r.total.item<double>();
                pelvis += r.pelvisError.item<double>();
                ++batches;
            }
            return train::Values{{"loss", loss / batches}, {"pelvis_err_m", pelvis / batches}};
        });
    }
    StageResult result;
    result.clips = data.size();
    result.run = trainer.run({options.resume, options.maxStepsThisRun});
    if (!result.run.stoppedEarly && trainer.distributed().isMain()) {
        saveTensors(runWeightsPath(options.out), trainer.modelTensors(true),
                    {{"stage", "decoder"}, {"steps", std::to_string(result.run.endStep)}});
        replaceMocmaeInModel(modelDir, options.out, options.out / "model");
    }
    return result;
}

void replaceMocmaeInModel(const fs::path& modelDir, const fs::path& decoderRun,
                          const fs::path& outDir) {
    (void)readRunStage(decoderRun, "decoder");
    // Checks the weights fit the model's MoCMAE before anything is written.
    model::MoCmae check(readModelManifest(modelDir).config.mocmae);
    loadModuleState(*check, loadRunWeights(decoderRun), runWeightsPath(decoderRun).string());
    const bool half = storedAsHalf(modelDir / "mocmae.safetensors");
    writePatchedModel(modelDir, outDir, {"mocmae.safetensors"}, [&](const fs::path& tmp) {
        saveTensors(tmp / "mocmae.safetensors", moduleState(*check), {{"format", "come-model"}},
                    half);
    });
}

}  // namespace come::stages
