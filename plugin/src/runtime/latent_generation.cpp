#include "runtime/latent_generation.hpp"

#include <cmath>
#include <stdexcept>
#include <tuple>

#include "come/skeleton/humanml3d.hpp"
#include "diffusion/scheduler.hpp"
#include "model/root_path_fit.hpp"
#include "runtime/conditioned_network.hpp"
#include "runtime/latent_codec.hpp"

namespace come {

namespace {

// (B, T, ...) per-frame values cut or zero-padded to `frames` frames.
torch::Tensor toFrames(const torch::Tensor& perFrame, int64_t frames) {
    const int64_t extra = frames - perFrame.size(1);
    if (extra <= 0) return perFrame.narrow(1, 0, frames);
    auto shape = perFrame.sizes().vec();
    shape[1] = extra;
    return torch::cat({perFrame, torch::zeros(shape, perFrame.options())}, 1);
}

// Targets cut or zero-padded to frameMask's (B, frames); only each clip's own frames count.
JointTargets targetsToFrames(const JointTargets& targets, const torch::Tensor& frameMask) {
    if (targets.empty()) return {};
    const int64_t frames = frameMask.size(1);
    const auto device = frameMask.device();
    const auto valid = frameMask.to(torch::kFloat32).view({frameMask.size(0), frames, 1, 1});
    const auto cut = [&](const torch::Tensor& t) {
        return t.defined() ? toFrames(t.to(device, torch::kFloat32), frames) : t;
    };
    JointTargets out{cut(targets.positions), cut(targets.weights), cut(targets.bodyPositions),
                     cut(targets.bodyWeights)};
    if (out.weights.defined()) out.weights = out.weights * valid;
    if (out.bodyWeights.defined()) out.bodyWeights = out.bodyWeights * valid;
    return out;
}

// a's pair with b's non-zero weights laid over it.
std::pair<torch::Tensor, torch::Tensor> mergePair(const torch::Tensor& ap, const torch::Tensor& aw,
                                                  const torch::Tensor& bp,
                                                  const torch::Tensor& bw) {
    if (!aw.defined()) return {bp, bw};
    if (!bw.defined()) return {ap, aw};
    const auto take = bw > 0;
    return {torch::where(take, bp, ap), torch::where(take, bw, aw)};
}

}  // namespace

JointTargets pelvisTargets(const torch::Tensor& positions, const torch::Tensor& constrained,
                           float weight) {
    const int64_t batch = positions.size(0), frames = positions.size(1);
    JointTargets t;
    t.positions = torch::zeros({batch, frames, kNumJoints, 3}, positions.options());
    t.positions.select(2, 0).copy_(positions);
    t.weights = torch::zeros_like(t.positions);
    const auto w = constrained.to(positions.scalar_type()) * weight;
    t.weights.select(2, 0).select(2, 0).copy_(w);
    t.weights.select(2, 0).select(2, 2).copy_(w);
    return t;
}

JointTargets jointTargets(const std::vector<JointTarget>& targets, int64_t rows, int64_t frames) {
    if (targets.empty()) return {};
    const std::vector<int64_t> shape{1, frames, kNumJoints, 3};
    auto world = torch::zeros(shape), worldWeight = torch::zeros(shape);
    auto body = torch::zeros(shape), bodyWeight = torch::zeros(shape);
    auto w = world.accessor<float, 4>(), ww = worldWeight.accessor<float, 4>();
    auto b = body.accessor<float, 4>(), bw = bodyWeight.accessor<float, 4>();
    for (const JointTarget& t : targets) {
        if (t.frame < 0 || t.frame >= frames || t.joint < 0 || t.joint >= kNumJoints)
            throw std::invalid_argument("joint target outside the clip");
        const bool inBody = t.space == TargetSpace::kBody;
        auto& p = inBody ? b : w;
        auto& q = inBody ? bw : ww;
        for (int k = 0; k < 3; ++k) {
            p[0][t.frame][t.joint][k] = t.position[k];
            q[0][t.frame][t.joint][k] = (t.horizontal && k == 1) ? 0.0f : t.weight;
        }
    }
    const auto expand = [&](const torch::Tensor& x) {
        return x.expand({rows, -1, -1, -1}).contiguous();
    };
    return {expand(world), expand(worldWeight), expand(body), expand(bodyWeight)};
}

JointTargets mergeTargets(const JointTargets& a, const JointTargets& b) {
    JointTargets out;
    std::tie(out.positions, out.weights) =
        mergePair(a.positions, a.weights, b.positions, b.weights);
    std::tie(out.bodyPositions, out.bodyWeights) =
        mergePair(a.bodyPositions, a.bodyWeights, b.bodyPositions, b.bodyWeights);
    return out;
}

TrajectoryTensors trajectoryTensors(const PelvisTrajectory& trajectory, int64_t frames) {
    TrajectoryTensors t{torch::zeros({1, frames, 3}), torch::zeros({1, frames}, torch::kBool),
                        torch::zeros({1, frames}, torch::kBool)};
    auto p = t.positions.accessor<float, 3>();
    auto c = t.constrained.accessor<bool, 2>();
    auto e = t.exact.accessor<bool, 2>();
    const int64_t given = std::min<int64_t>(frames, int64_t(trajectory.positions.size()));
    for (int64_t f = 0; f < given; ++f) {
        const uint8_t m = trajectory.mask[size_t(f)];
        if (!m) continue;
        const glm::vec3& at = trajectory.positions[size_t(f)];
        p[0][f][0] = at.x;
        p[0][f][1] = at.y;
        p[0][f][2] = at.z;
        c[0][f] = true;
        e[0][f] = m != kTrajectoryGuide;
    }
    return t;
}

int framesForSeconds(float seconds, int64_t framesPerLatent) {
    if (!std::isfinite(seconds)) throw std::invalid_argument("seconds must be finite");
    const double step = static_cast<double>(framesPerLatent);
    int frames = static_cast<int>(std::lround(seconds * kFps / step) * step);
    const int lo = static_cast<int>(std::ceil(kMinFrames / step) * step);
    const int hi = static_cast<int>(std::floor(kMaxFrames / step) * step);
    return std::clamp(frames, lo, hi);
}

diffusion::SamplerConfig samplerConfigFor(const ModelManifest& manifest, SamplerChoice choice,
                                          int steps) {
    diffusion::SamplerConfig c;
    c.steps = steps;
    c.schedule = manifest.schedule;
    c.prediction = diffusion::parsePredictionType(manifest.config.ccdit.target);
    c.clipSample = false;  // latents are standardised, not bounded to [-1, 1]
    switch (choice) {
        case SamplerChoice::kDpmppSde:
            c.kind = diffusion::SamplerKind::DpmppSde;
            break;
        case SamplerChoice::kDpmppOde:
            c.kind = diffusion::SamplerKind::DpmppOde;
            break;
        case SamplerChoice::kDdim:
            c.kind = diffusion::SamplerKind::Ddim;
            c.spacing = diffusion::TimestepSpacing::Trailing;  // starts at the zero-SNR step
            break;
        case SamplerChoice::kDdpm:
            c.kind = diffusion::SamplerKind::Ddpm;
            c.spacing = diffusion::TimestepSpacing::Trailing;
            break;
        case SamplerChoice::kLcm:
            if (!manifest.student)
                throw std::invalid_argument(
                    "sampler lcm: this model has no distilled student (come train lcm adds one)");
            c.kind = diffusion::SamplerKind::Lcm;
            c.consistencyInterval = manifest.student->consistencyInterval;
            break;
    }
    c.validate();
    return c;
}

LatentBatchResult generateBatch(const LoadedModel& model, const LatentBatchRequest& request,
                                const diffusion::StepCallback& onStep) {
    const auto& config = model.manifest.config;
    const int64_t factor = int64_t(1) << config.mocmae.downsampleLayers;
    const int64_t batch = static_cast<int64_t>(request.prompts.size());
    if (batch < 1 || request.frames.size() != request.prompts.size())
        throw std::invalid_argument("generateBatch: one length per prompt is needed");
    int maxFrames = 0;
    std::vector<int> tokens;
    for (int f : request.frames) {
        if (f < 1 || f % factor != 0 || f > config.mocmae.maxFrames)
            throw std::invalid_argument("generateBatch: frame count " + std::to_string(f) +
                                        " is not a positive multiple of " + std::to_string(factor));
        maxFrames = std::max(maxFrames, f);
        tokens.push_back(static_cast<int>(f / factor));
    }
    const int64_t maxTokens = maxFrames / factor;
    // Everything the steps touch lives on the model's device; the diffusion networks' inputs
    // are in their precision, the sampler's state in float32.
    const torch::Device device = model.placement.device;
    const torch::Tensor frameMaskCpu = lengthMask(request.frames, maxFrames);
    const torch::Tensor frameMask = frameMaskCpu.to(device);
    const torch::Tensor latentMask = lengthMask(tokens, maxTokens).to(device);

    torch::Tensor signal, positions, constrained, fitted;
    if (request.controlPositions.defined()) {
        if (!model.controlnet) throw std::invalid_argument("this model has no ControlNet");
        positions = toFrames(request.controlPositions.to(device), maxFrames);
        constrained = toFrames(request.controlMask.to(device), maxFrames) & frameMask;
        if (request.fitMask.defined())
            fitted = toFrames(request.fitMask.to(device), maxFrames) & constrained;
        signal = model::makeControlSignal(positions, constrained);
    }
    const auto samplerConfig = samplerConfigFor(model.manifest, request.sampler, request.steps);
    NetworkConditions conditions;
    conditions.prompts = request.prompts;
    conditions.tokens = tokens;
    conditions.maxTokens = maxTokens;
    conditions.guidanceScales.assign(request.prompts.size(), request.cfgScale);
    conditions.student = request.sampler == SamplerChoice::kLcm;
    conditions.controlSignal = signal;
    conditions.controlScale = request.controlScale;
    conditions.timesteps = diffusion::makeScheduler(samplerConfig)->timesteps();
    ConditionedNetwork network = conditionNetwork(model, conditions);
    diffusion::Denoiser denoiser = network.forward;
    const JointTargets targets = targetsToFrames(request.targets, frameMask);
    if (!targets.empty())
        denoiser = guideTowardTargets(std::move(denoiser), model, targets, latentMask, frameMask,
                                      diffusion::parsePredictionType(config.ccdit.target),
                                      request.guidance);

    // Each job owns its random streams: initial noise and the sampler's per-step noise, drawn
    // on the CPU so a seed gives the same clip on every device (up to rounding).
    auto generator = at::make_generator<at::CPUGeneratorImpl>(request.seed);
    const int64_t channels = config.ccdit.latentDim;
    torch::Tensor noise = torch::randn({batch, maxTokens, channels}, generator).to(device);
    const diffusion::NoiseSource stepNoise =
        diffusion::generatorNoise(request.seed ^ 0x9E3779B97F4A7C15ull);
    torch::Tensor z = diffusion::sample(samplerConfig, denoiser, noise, stepNoise, onStep);
    if (!targets.empty())
        z = moveTowardTargets(model, z, targets, latentMask, frameMask, request.guidance,
                              request.guidance.finalIterations);

    torch::Tensor features = decodeLatents(model, z, latentMask, frameMask);
    if (fitted.defined()) features = model::fitRootPath(features, frameMask, positions, fitted);

    LatentBatchResult result;
    result.features = features.to(torch::kCPU).contiguous();
    result.frameMask = frameMaskCpu;
    result.unknownWords = std::move(network.unknownWords);
    return result;
}

}  // namespace come
