#include "train/stages/controlnet_stage.hpp"

#include <cmath>
#include <stdexcept>

#include "come/skeleton/atomic_file.hpp"
#include "diffusion/forward_process.hpp"
#include "diffusion/noise_schedule.hpp"
#include "model/controlnet.hpp"
#include "model/root_trajectory.hpp"
#include "runtime/model_directory.hpp"
#include "tensor/module_state.hpp"
#include "train/rng_state.hpp"
#include "train/stages/ccdit_stage.hpp"
#include "train/stages/diffusion_sample.hpp"
#include "train/stages/model_patch.hpp"
#include "train/stages/motion_batches.hpp"
#include "train/stages/stage_config.hpp"

namespace come::stages {

namespace fs = std::filesystem;

namespace {

train::TrainConfig controlNetTrainDefaults(const std::string& base) {
    train::TrainConfig t;  // MotionLCM's ControlNet: AdamW, lr 1e-4
    t.lr = 1e-4;
    t.warmupSteps = 100;
    t.batchSize = 64;
    t.steps = 50000;
    t.valEvery = 1000;
    t.checkpointEvery = 1000;
    if (base == "embedded") {
        t.batchSize = 32;
        t.steps = 3000;
        t.valEvery = 250;
        t.checkpointEvery = 250;
    } else if (base == "tiny") {
        t.batchSize = 4;
        t.lr = 1e-3;
        t.warmupSteps = 5;
        t.steps = 40;
        t.emaDecay = 0.9;
        t.valEvery = 20;
        t.checkpointEvery = 20;
        t.logEvery = 5;
    }
    return t;
}

enum class MaskKind { Dense, Sparse, End };

// Which frames of a clip of `length` frames are constrained, drawn from the clip's generator.
torch::Tensor drawConstraintMask(MaskKind kind, int length, int64_t maxFrames,
                                 torch::Generator& g) {
    auto mask = torch::zeros({maxFrames}, torch::kBool);
    switch (kind) {
        case MaskKind::Dense:
            mask.narrow(0, 0, length).fill_(true);
            break;
        case MaskKind::End:
            mask[length - 1] = true;
            break;
        case MaskKind::Sparse: {
            // 1 .. length/10 keyframes at distinct random frames (OmniControl-style sparsity).
            const int64_t most = std::max<int64_t>(1, length / 10);
            const int64_t count = torch::randint(1, most + 1, {1}, g).item<int64_t>();
            const auto frames = torch::randperm(length, g).narrow(0, 0, count);
            mask.index_fill_(0, frames, true);
            break;
        }
    }
    return mask;
}

MaskKind drawMaskKind(const ControlNetStageConfig& c, torch::Generator& g) {
    const double u = torch::rand({1}, g).item<double>();
    if (u < c.denseFraction) return MaskKind::Dense;
    if (u < c.denseFraction + c.sparseFraction) return MaskKind::Sparse;
    return MaskKind::End;
}

}  // namespace

nlohmann::json ControlNetStageConfig::toJson() const {
    return {{"stage", "controlnet"},
            {"base", base},
            {"model", model::toJson(model)},
            {"train", train.toJson()},
            {"balance", balance.toJson()},
            {"control_loss_weight", controlLossWeight},
            {"control_target", controlTarget},
            {"dense_fraction", denseFraction},
            {"sparse_fraction", sparseFraction},
            {"init", init},
            {"path_warp", pathWarp.toJson()}};
}

ControlNetStageConfig ControlNetStageConfig::byName(const std::string& name) {
    ControlNetStageConfig c;
    c.base = name;
    c.model = model::modelConfigByName(name).controlnet;
    c.train = controlNetTrainDefaults(name);
    return c;
}

ControlNetStageConfig ControlNetStageConfig::fromJson(const nlohmann::json& json,
                                                      const std::string& source) {
    requireKnownKeys(json,
                     {"stage", "base", "model", "train", "control_loss_weight", "control_target",
                      "dense_fraction", "sparse_fraction", "balance", "init", "path_warp"},
                     source);
    ControlNetStageConfig c = byName(stageBase(json, "controlnet", source));
    c.model = model::controlNetConfigFromJson(
        mergeOverrides(model::toJson(c.model), json.value("model", nlohmann::json()),
                       source + ": model"),
        source + ": model");
    model::validate(c.model);
    c.train = mergedTrainConfig(c.train, json, source);
    if (json.contains("balance"))
        c.balance = train::BalanceConfig::fromJson(json["balance"], source);
    const auto number = [&](const char* key, double fallback, double lo, double hi) {
        if (!json.contains(key)) return fallback;
        if (!json[key].is_number())
            throw std::runtime_error(source + ": " + key + ": not a number");
        const double v = json[key].get<double>();
        if (!(v >= lo && v <= hi))
            throw std::runtime_error(source + ": " + key + ": must be in [" + std::to_string(lo) +
                                     ", " + std::to_string(hi) + "]");
        return v;
    };
    c.controlLossWeight = number("control_loss_weight", c.controlLossWeight, 0.0, 1e6);
    if (json.contains("control_target")) {
        const auto& v = json["control_target"];
        if (!v.is_string() || (v != "path" && v != "decoded"))
            throw std::runtime_error(source + ": control_target: must be \"path\" or \"decoded\"");
        c.controlTarget = v.get<std::string>();
    }
    if (json.contains("init")) {
        const auto& v = json["init"];
        if (!v.is_string() || (v != "trunk" && v != "model"))
            throw std::runtime_error(source + ": init: must be \"trunk\" or \"model\"");
        c.init = v.get<std::string>();
    }
    if (json.contains("path_warp"))
        c.pathWarp = train::PathWarpConfig::fromJson(json["path_warp"], source);
    c.denseFraction = number("dense_fraction", c.denseFraction, 0.0, 1.0);
    c.sparseFraction = number("sparse_fraction", c.sparseFraction, 0.0, 1.0);
    if (c.denseFraction + c.sparseFraction > 1.0 + 1e-9)
        throw std::runtime_error(source + ": dense_fraction + sparse_fraction exceeds 1");
    return c;
}

StageResult trainControlNet(const ControlNetStageConfig& configIn, const fs::path& modelDir,
                            const StageOptions& options) {
    ControlNetStageConfig config = configIn;
    applyOverrides(config.train, options);
    // The frozen ccDIT and decoder run beside the trained ControlNet, on its device.
    LoadedModel frozen = loadModelDirectory(modelDir, {}, {train::trainingDevice(config.train)});
    // Normalised as the model was trained, whatever data it is.
    const MotionClips data = loadMotionClips(options.data, "train", &frozen.featureStats);
    std::optional<MotionClips> val;
    if (hasSplit(options.data, "val"))
        val = loadMotionClips(options.data, "val", &frozen.featureStats);

    const model::MoCmaeConfig& mocmaeConfig = frozen.manifest.config.mocmae;
    const model::CcditConfig& ccditConfig = frozen.manifest.config.ccdit;
    const bool continueModels = config.init == "model";
    if (continueModels && !frozen.controlnet)
        throw std::runtime_error(modelDir.string() +
                                 ": has no ControlNet to continue (init \"model\"); use "
                                 "init \"trunk\"");
    // Continuing keeps the model's own ControlNet configuration.
    if (continueModels) config.model = frozen.manifest.config.controlnet;
    config.model.downsampleLayers = mocmaeConfig.downsampleLayers;
    model::validate(config.model);
    const int64_t factor = int64_t{1} << mocmaeConfig.downsampleLayers;
    const int maxFrames = static_cast<int>(mocmaeConfig.maxFrames);
    const int64_t channels = ccditConfig.latentDim;
    for (auto& p : frozen.mocmae->parameters()) p.set_requires_grad(false);
    for (auto& p : frozen.ccdit->parameters()) p.set_requires_grad(false);

    const auto latentMean = torch::tensor(frozen.manifest.latentStats.mean).view({1, 1, channels});
    const auto latentStd = torch::tensor(frozen.manifest.latentStats.std).view({1, 1, channels});
    const auto featureMean = torch::tensor(data.stats.mean).view({1, 1, kFeatureDim});
    const auto featureStd = torch::tensor(data.stats.std).view({1, 1, kFeatureDim});
    const diffusion::NoiseSchedule schedule(frozen.manifest.schedule);
    const auto snrTable = schedule.snrTable().to(torch::kFloat);
    const auto prediction = diffusion::parsePredictionType(ccditConfig.target);

    train::seedEverything(config.train.seed);
    model::ControlNet net =
        continueModels ? frozen.controlnet : model::makeControlNet(frozen.ccdit, config.model);
    for (auto& p : net->parameters()) p.set_requires_grad(true);
    train::Trainer trainer(config.train, *net, options.out);
    nlohmann::json stage = config.toJson();
    stage["model_dir"] = fs::absolute(modelDir).string();
    trainer.setStageConfig(stage);
    trainer.setDatasetSize(data.size(), sampleWeightsFor(config.balance, data, options.data));

    struct Losses {
        torch::Tensor total, diffusion, control, pelvisError;
    };
    // `generatorOf(i)` is clip i's random stream; `kindOf` picks its mask kind.
    auto controlLoss = [&](const MotionBatch& b,
                           const std::function<torch::Generator(int64_t)>& generatorOf,
                           double dropProbability,
                           const std::function<MaskKind(torch::Generator&)>& kindOf,
                           torch::Device device, bool warpPaths) {
        const int64_t batch = b.x.size(0), frames = b.x.size(1);
        torch::Tensor z, latentMask, pelvis, pelvisTarget;
        torch::Tensor x = b.x;
        {
            torch::NoGradGuard noGrad;
            if (warpPaths && config.pathWarp.enabled()) {
                std::vector<torch::Tensor> rates;
                for (int64_t i = 0; i < batch; ++i) {
                    // A stream of its own, so the clip's diffusion draws stay as they were.
                    torch::Generator g =
                        train::makeCpuGenerator(generatorOf(i).current_seed() ^ 0x70617468ull);
                    rates.push_back(train::drawYawRates(config.pathWarp, b.lengths[size_t(i)],
                                                        frames, kFps, g));
                }
                const auto warped =
                    (train::warpRootYaw(x * featureStd + featureMean, torch::stack(rates)) -
                     featureMean) /
                    featureStd;
                x = torch::where(b.frameMask.unsqueeze(-1), warped, x);  // padding as it was
            }
            const auto enc = frozen.mocmae->encode(x, b.frameMask);
            latentMask = enc.latentMask;
            z = (enc.mean - latentMean) / latentStd * latentMask.unsqueeze(-1).to(torch::kFloat);
            pelvis = model::rootPositionsFromFeatures(x * featureStd + featureMean);
            pelvisTarget = pelvis;
            if (config.controlTarget == "decoded")
                pelvisTarget = model::rootPositionsFromFeatures(
                    frozen.mocmae->decode(enc.mean, latentMask, b.frameMask) * featureStd +
                    featureMean);
        }
        const DiffusionSample d = drawDiffusion(generatorOf, z, b.captions, ccditConfig, schedule,
                                                prediction, dropProbability);
        std::vector<torch::Tensor> masks;
        for (int64_t i = 0; i < batch; ++i) {
            torch::Generator g = d.generators[size_t(i)];
            const MaskKind kind = kindOf(g);
            masks.push_back(
                drawConstraintMask(kind, b.lengths[size_t(i)], maxFrames, g).narrow(0, 0, frames));
        }
        const auto constrained = torch::stack(masks);
        const text::TextEncoding cond = frozen.textEncoder->encode(d.prompts);
        const auto signal = model::makeControlSignal(pelvis, constrained);
        const auto lm = latentMask.to(device);
        const model::ControlResiduals residuals =
            net->forward(d.noisy.to(device), d.timesteps.to(device), cond.sentence.to(device),
                         cond.words.to(device), cond.wordMask.to(device), lm, signal.to(device));
        const auto pred = frozen.ccdit->forward(d.noisy.to(device), d.timesteps.to(device),
                                                cond.sentence.to(device), cond.words.to(device),
                                                cond.wordMask.to(device), lm, &residuals);
        const auto m = lm.unsqueeze(-1).to(torch::kFloat);
        const auto perClip = ((pred - d.target.to(device)).pow(2) * m).sum({1, 2}) /
                             (m.sum({1, 2}) * double(channels));
        const auto w =
            diffusionLossWeights(ccditConfig, snrTable.index_select(0, d.timesteps)).to(device);
        // The clean latent the prediction implies, decoded to motion: the pelvis error there is
        // what the user sees.
        const auto coefficients = diffusion::alphaSigma(schedule, d.timesteps, d.noisy);
        const auto x0 = diffusion::convertPrediction(prediction, diffusion::PredictionType::Sample,
                                                     pred, d.noisy.to(device), coefficients);
        const auto latent = (x0 * latentStd.to(device) + latentMean.to(device)) * m;
        const auto decoded = frozen.mocmae->decode(latent, lm, b.frameMask.to(device));
        const auto predPelvis = model::rootPositionsFromFeatures(decoded * featureStd.to(device) +
                                                                 featureMean.to(device));
        const auto cm = constrained.to(device).to(torch::kFloat);
        const auto sq = (predPelvis - pelvisTarget.to(device)).pow(2).sum(-1);
        const auto controlTerm = (sq * cm).sum() / cm.sum().clamp_min(1.0);
        Losses out;
        out.diffusion = (w * perClip).mean();
        out.control = controlTerm;
        out.total = out.diffusion + config.controlLossWeight * controlTerm;
        // Logged against the real path whatever the target: what a user would see.
        const auto real = (predPelvis.detach() - pelvis.to(device)).pow(2).sum(-1);
        out.pelvisError = ((real + 1e-12).sqrt() * cm).sum() / cm.sum().clamp_min(1.0);
        return out;
    };

    trainer.onStep([&](train::StepContext& ctx) {
        const MotionBatch b = trainingBatch(data, ctx.indices, ctx.seed, ctx.step, ctx.shardBegin,
                                            maxFrames, static_cast<int>(factor));
        const Losses l = controlLoss(
            b, [&](int64_t i) { return ctx.sampleGenerator(i); },
            ccditConfig.conditionDropProbability,
            [&](torch::Generator& g) { return drawMaskKind(config, g); }, ctx.device, true);
        return train::Losses{{"loss", l.total},
                             {"diffusion", l.diffusion.detach()},
                             {"control", l.control.detach()},
                             {"pelvis_err_m", l.pelvisError}};
    });
    const MotionClips& valData = val ? *val : data;
    trainer.onValidate([&](const train::ValContext& ctx) {
        // Fixed draws and dense control: comparable over time.
        double loss = 0.0, err = 0.0;
        int64_t batches = 0;
        for (int64_t begin = 0; begin < std::min<int64_t>(valData.size(), 128); begin += 32) {
            std::vector<int64_t> idx;
            for (int64_t i = begin; i < std::min(valData.size(), begin + 32); ++i) idx.push_back(i);
            const MotionBatch b =
                evaluationBatch(valData, idx, maxFrames, static_cast<int>(factor));
            const Losses l = controlLoss(
                b, [&](int64_t i) { return train::makeCpuGenerator(991 + begin + i); }, 0.0,
                [](torch::Generator&) { return MaskKind::Dense; }, ctx.device, false);
            loss += l.total.item<double>();
            err += l.pelvisError.item<double>();
            ++batches;
        }
        return train::Values{{"loss", loss / batches}, {"pelvis_err_m", err / batches}};
    });

    StageResult result;
    result.clips = data.size();
    result.run = trainer.run({options.resume, options.maxStepsThisRun});
    if (!result.run.stoppedEarly && trainer.distributed().isMain()) {
        saveTensors(runWeightsPath(options.out), trainer.modelTensors(true),
                    {{"stage", "controlnet"}, {"steps", std::to_string(result.run.endStep)}});
        addControlNetToModel(modelDir, options.out, options.out / "model");
    }
    return result;
}

void addControlNetToModel(const fs::path& modelDir, const fs::path& controlnetRun,
                          const fs::path& outDir) {
    const nlohmann::json stage = readRunStage(controlnetRun, "controlnet");
    ModelManifest manifest = readModelManifest(modelDir);
    manifest.config.controlnet = model::controlNetConfigFromJson(
        stage.at("model"), (controlnetRun / "config.json").string() + ": stage.model");
    manifest.hasControlNet = true;
    model::validate(manifest.config);
    // Checks the weights fit the configuration before anything is written.
    model::ControlNet check(manifest.config.ccdit, manifest.config.controlnet);
    const auto weights = loadRunWeights(controlnetRun);
    loadModuleState(*check, weights, runWeightsPath(controlnetRun).string());
    // Stored like the ccDIT it extends (float16 when the model was packaged that way).
    const bool half = storedAsHalf(modelDir / "ccdit.safetensors");
    writePatchedModel(
        modelDir, outDir, {"controlnet.safetensors", "model.json"}, [&](const fs::path& tmp) {
            saveTensors(tmp / "controlnet.safetensors", moduleState(*check),
                        {{"format", "come-model"}}, half);
            writeFileAtomically(tmp / "model.json", manifestToJson(manifest).dump(2) + "\n");
        });
}

}  // namespace come::stages
