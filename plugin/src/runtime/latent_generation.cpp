#include "runtime/latent_generation.hpp"

#include <cmath>
#include <stdexcept>

#include "diffusion/guidance.hpp"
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

}  // namespace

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
    ConditionedNetwork network =
        conditionNetwork(model, request.prompts, tokens, maxTokens, signal, request.controlScale);
    const diffusion::Denoiser denoiser = diffusion::guided(network.forward, request.cfgScale);

    // Each job owns its random streams: initial noise and the sampler's per-step noise, drawn
    // on the CPU so a seed gives the same clip on every device (up to rounding).
    auto generator = at::make_generator<at::CPUGeneratorImpl>(request.seed);
    const int64_t channels = config.ccdit.latentDim;
    torch::Tensor noise = torch::randn({batch, maxTokens, channels}, generator).to(device);
    const auto samplerConfig = samplerConfigFor(model.manifest, request.sampler, request.steps);
    const diffusion::NoiseSource stepNoise =
        diffusion::generatorNoise(request.seed ^ 0x9E3779B97F4A7C15ull);
    torch::Tensor z = diffusion::sample(samplerConfig, denoiser, noise, stepNoise, onStep);

    torch::Tensor features = decodeLatents(model, z, latentMask, frameMask);
    if (fitted.defined()) features = model::fitRootPath(features, frameMask, positions, fitted);

    LatentBatchResult result;
    result.features = features.to(torch::kCPU).contiguous();
    result.frameMask = frameMaskCpu;
    result.unknownWords = std::move(network.unknownWords);
    return result;
}

}  // namespace come
