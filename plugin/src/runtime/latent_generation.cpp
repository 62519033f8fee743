#include "runtime/latent_generation.hpp"

#include <cmath>
#include <stdexcept>

#include "diffusion/guidance.hpp"
#include "model/root_path_fit.hpp"

namespace come {

namespace {

// Pads (B, L, D) words and (B, L) masks to `length` tokens.
std::pair<torch::Tensor, torch::Tensor> padWords(const torch::Tensor& words,
                                                 const torch::Tensor& mask, int64_t length) {
    const int64_t extra = length - words.size(1);
    if (extra <= 0) return {words, mask};
    return {torch::cat(
                {words, torch::zeros({words.size(0), extra, words.size(2)}, words.options())}, 1),
            torch::cat({mask, torch::zeros({mask.size(0), extra}, mask.options())}, 1)};
}

// (B, T, ...) per-frame values cut or zero-padded to `frames` frames.
torch::Tensor toFrames(const torch::Tensor& perFrame, int64_t frames) {
    const int64_t extra = frames - perFrame.size(1);
    if (extra <= 0) return perFrame.narrow(1, 0, frames);
    auto shape = perFrame.sizes().vec();
    shape[1] = extra;
    return torch::cat({perFrame, torch::zeros(shape, perFrame.options())}, 1);
}

torch::Tensor lengthMask(const std::vector<int>& lengths, int64_t maxLength) {
    auto mask = torch::zeros({static_cast<int64_t>(lengths.size()), maxLength}, torch::kBool);
    for (size_t i = 0; i < lengths.size(); ++i)
        mask[static_cast<int64_t>(i)].narrow(0, 0, lengths[i]).fill_(true);
    return mask;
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
    const torch::ScalarType dtype = model.placement.dtype;
    const torch::Tensor frameMaskCpu = lengthMask(request.frames, maxFrames);
    const torch::Tensor frameMask = frameMaskCpu.to(device);
    const torch::Tensor latentMask = lengthMask(tokens, maxTokens).to(device);

    // Text: the prompts and the empty prompt (the unconditional branch of guidance).
    text::TextEncoding cond = model.textEncoder->encode(request.prompts);
    text::TextEncoding uncond = model.textEncoder->encode({std::string()});
    const int64_t words = std::max(cond.words.size(1), uncond.words.size(1));
    auto [condWords, condMask] = padWords(cond.words, cond.wordMask, words);
    auto [uncondWords, uncondMask] = padWords(uncond.words, uncond.wordMask, words);
    const torch::Tensor sentence2 =
        torch::cat({cond.sentence, uncond.sentence.expand({batch, -1})}, 0).to(device, dtype);
    const torch::Tensor words2 =
        torch::cat({condWords, uncondWords.expand({batch, -1, -1})}, 0).to(device, dtype);
    const torch::Tensor wordMask2 =
        torch::cat({condMask, uncondMask.expand({batch, -1})}, 0).to(device);
    const torch::Tensor latentMask2 = torch::cat({latentMask, latentMask}, 0);

    torch::Tensor control2, positions, constrained, fitted;
    if (request.controlPositions.defined()) {
        if (!model.controlnet) throw std::invalid_argument("this model has no ControlNet");
        positions = toFrames(request.controlPositions.to(device), maxFrames);
        constrained = toFrames(request.controlMask.to(device), maxFrames) & frameMask;
        if (request.fitMask.defined())
            fitted = toFrames(request.fitMask.to(device), maxFrames) & constrained;
        const torch::Tensor signal = model::makeControlSignal(positions, constrained).to(dtype);
        control2 = torch::cat({signal, signal}, 0);
    }

    // Module holders are shared pointers: copies give non-const access for forward(), which in
    // eval mode under inference mode mutates nothing, so concurrent jobs may share the weights.
    model::Ccdit ccdit = model.ccdit;
    model::ControlNet controlnet = model.controlnet;
    model::MoCmae mocmae = model.mocmae;
    auto batched = [&](const torch::Tensor& x2Float, const torch::Tensor& t2) {
        const torch::Tensor x2 = x2Float.to(dtype);  // no copy in float32
        if (control2.defined()) {
            const model::ControlResiduals residuals = controlnet->forward(
                x2, t2, sentence2, words2, wordMask2, latentMask2, control2, request.controlScale);
            return ccdit->forward(x2, t2, sentence2, words2, wordMask2, latentMask2, &residuals)
                .to(torch::kFloat32);
        }
        return ccdit->forward(x2, t2, sentence2, words2, wordMask2, latentMask2)
            .to(torch::kFloat32);
    };
    const diffusion::Denoiser denoiser = diffusion::guided(batched, request.cfgScale);

    // Each job owns its random streams: initial noise and the sampler's per-step noise, drawn
    // on the CPU so a seed gives the same clip on every device (up to rounding).
    auto generator = at::make_generator<at::CPUGeneratorImpl>(request.seed);
    const int64_t channels = config.ccdit.latentDim;
    torch::Tensor noise = torch::randn({batch, maxTokens, channels}, generator).to(device);
    const auto samplerConfig = samplerConfigFor(model.manifest, request.sampler, request.steps);
    const diffusion::NoiseSource stepNoise =
        diffusion::generatorNoise(request.seed ^ 0x9E3779B97F4A7C15ull);
    torch::Tensor z = diffusion::sample(samplerConfig, denoiser, noise, stepNoise, onStep);

    // Undo the latent standardisation, zero padded tokens, decode, denormalise.
    const auto& stats = model.manifest.latentStats;
    const torch::Tensor mean = torch::tensor(stats.mean).view({1, 1, channels}).to(device);
    const torch::Tensor std = torch::tensor(stats.std).view({1, 1, channels}).to(device);
    z = (z * std + mean) * latentMask.unsqueeze(-1).to(z.dtype());
    torch::Tensor features = mocmae->decode(z, latentMask, frameMask);
    const torch::Tensor fmean =
        torch::tensor(model.featureStats.mean).view({1, 1, kFeatureDim}).to(device);
    const torch::Tensor fstd =
        torch::tensor(model.featureStats.std).view({1, 1, kFeatureDim}).to(device);
    features = (features * fstd + fmean) * frameMask.unsqueeze(-1).to(features.dtype());
    if (fitted.defined()) features = model::fitRootPath(features, frameMask, positions, fitted);

    LatentBatchResult result;
    result.features = features.to(torch::kCPU).contiguous();
    result.frameMask = frameMaskCpu;
    result.unknownWords = std::move(cond.unknownWords);
    return result;
}

}  // namespace come
