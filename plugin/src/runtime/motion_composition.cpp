#include "runtime/motion_composition.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "diffusion/scheduler.hpp"
#include "model/root_path_fit.hpp"
#include "runtime/conditioned_network.hpp"
#include "runtime/constraint_guidance.hpp"
#include "runtime/latent_codec.hpp"
#include "runtime/latent_generation.hpp"
#include "tensor/feature_tensors.hpp"

namespace come {

namespace {

// Kept frames sampled around the frames to make (3.2 s: a full step of motion either side).
constexpr int kContextFrames = 64;
// Tokens a segment's windows reach into each neighbour, and the ramp of their weights there.
constexpr int kTransitionTokens = 4;
// The shortest window worth giving the ccDIT (it was trained on 2 s and more).
constexpr int kMinWindowTokens = 10;
// Overlap of the windows a long segment is split into, and of the decoder's windows.
constexpr int kSplitOverlapTokens = 12;
constexpr int kDecodeOverlapTokens = 8;
// Kept tokens next to frames still to be made are not held: the encoder saw the run end there.
constexpr int kHeldMarginTokens = 1;
// Made frames shifted onto a kept neighbour at a seam, fading out over this many.
constexpr int kSeamFrames = 20;

struct Window {
    int start = 0;  // canvas tokens [start, start + length)
    int length = 0;
    size_t segment = 0;
};

// [start, start + length) split into windows of at most `maxLength` overlapping by `overlap`.
std::vector<std::pair<int, int>> splitSpan(int start, int length, int maxLength, int overlap) {
    if (length <= maxLength) return {{start, length}};
    const int count =
        static_cast<int>(std::ceil(static_cast<double>(length - overlap) / (maxLength - overlap)));
    std::vector<std::pair<int, int>> spans;
    for (int i = 0; i < count; ++i)
        spans.push_back({start + static_cast<int>(std::lround(static_cast<double>(i) *
                                                              (length - maxLength) / (count - 1))),
                         maxLength});
    return spans;
}

// Weight of each of a window's tokens: 1 inside, ramping down towards an edge that is not the
// canvas's (where another window takes over).
torch::Tensor windowWeights(int start, int length, int canvasTokens, int ramp) {
    std::vector<float> w(static_cast<size_t>(length), 1.0f);
    for (int j = 0; j < length; ++j) {
        float& v = w[static_cast<size_t>(j)];
        if (start > 0) v = std::min(v, static_cast<float>(j + 1) / (ramp + 1));
        if (start + length < canvasTokens)
            v = std::min(v, static_cast<float>(length - j) / (ramp + 1));
    }
    return torch::tensor(w);
}

// The windows of every segment over `canvasTokens` tokens starting at frame `canvasStart`.
std::vector<Window> segmentWindows(const CompositionRequest& r, int canvasStart, int canvasTokens,
                                   int factor, int maxTokens) {
    std::vector<Window> windows;
    const auto token = [&](int frame) {
        return std::clamp(
            static_cast<int>(std::lround(static_cast<double>(frame - canvasStart) / factor)), 0,
            canvasTokens);
    };
    for (size_t i = 0; i < r.segments.size(); ++i) {
        int ts = i == 0 ? 0 : token(r.segments[i].startFrame);
        int te = i + 1 == r.segments.size() ? canvasTokens : token(r.segments[i].endFrame);
        if (te <= ts) continue;  // outside the sampled part
        ts = std::max(0, ts - kTransitionTokens);
        te = std::min(canvasTokens, te + kTransitionTokens);
        while (te - ts < std::min(kMinWindowTokens, canvasTokens)) {
            ts = std::max(0, ts - 1);
            te = std::min(canvasTokens, te + 1);
        }
        for (const auto& [s, n] : splitSpan(ts, te - ts, maxTokens, kSplitOverlapTokens))
            windows.push_back({s, n, i});
    }
    return windows;
}

// Rows [start, start + length) of `canvas` (1, N, C) for each window, zero-padded to `rows`.
torch::Tensor gatherWindows(const torch::Tensor& canvas, const std::vector<Window>& windows,
                            int rows) {
    std::vector<torch::Tensor> parts;
    for (const Window& w : windows) {
        torch::Tensor part = canvas[0].narrow(0, w.start, w.length);
        if (w.length < rows)
            part = torch::cat(
                {part, torch::zeros({rows - w.length, canvas.size(2)}, canvas.options())});
        parts.push_back(part);
    }
    return torch::stack(parts);
}

struct KeptRun {
    int start = 0;  // canvas frames [start, end)
    int end = 0;
};

std::vector<KeptRun> keptRuns(const CompositionRequest& r, int canvasStart, int canvasFrames) {
    std::vector<KeptRun> runs;
    if (r.keep.empty()) return runs;
    const int end = std::min(r.frames, canvasStart + canvasFrames);
    for (int f = canvasStart; f < end;) {
        if (!r.keep[static_cast<size_t>(f)]) {
            ++f;
            continue;
        }
        const int first = f;
        while (f < end && r.keep[static_cast<size_t>(f)]) ++f;
        runs.push_back({first - canvasStart, f - canvasStart});
    }
    return runs;
}

// The kept runs encoded onto the canvas: (1, N, C) standardised latents and the (1, N, 1) bool
// mask of the tokens the sampler holds.
std::pair<torch::Tensor, torch::Tensor> heldTokens(const LoadedModel& model,
                                                   const CompositionRequest& r, int canvasStart,
                                                   int canvasTokens, int factor) {
    const int64_t channels = model.manifest.config.ccdit.latentDim;
    const torch::Device device = model.placement.device;
    torch::Tensor clean = torch::zeros({1, canvasTokens, channels}, device);
    torch::Tensor held = torch::zeros({1, canvasTokens, 1}, torch::TensorOptions(torch::kBool));
    const int maxChunk = model.manifest.config.mocmae.maxFrames / factor * factor;
    for (const KeptRun& run : keptRuns(r, canvasStart, canvasTokens * factor)) {
        // Whole tokens inside the run, in chunks the encoder takes.
        const int first = (run.start + factor - 1) / factor * factor;
        const int last = run.end / factor * factor;
        if (last - first < 2 * factor) continue;
        for (const auto& [chunkToken, chunkTokens] :
             splitSpan(first / factor, (last - first) / factor, maxChunk / factor, 0)) {
            const int chunkStart = chunkToken * factor, chunkFrames = chunkTokens * factor;
            auto features = torch::empty({1, chunkFrames, kFeatureDim});
            std::copy(r.kept.frame(canvasStart + chunkStart),
                      r.kept.frame(canvasStart + chunkStart + chunkFrames),
                      features.data_ptr<float>());
            const torch::Tensor latent =
                encodeFeatures(model, features, torch::ones({1, chunkFrames}, torch::kBool));
            const int t0 = chunkStart / factor, tokens = chunkFrames / factor;
            clean[0].narrow(0, t0, tokens).copy_(latent[0]);
            const int h0 = t0 + (t0 > 0 ? kHeldMarginTokens : 0);
            const int h1 = t0 + tokens - (t0 + tokens < canvasTokens ? kHeldMarginTokens : 0);
            if (h1 > h0) held[0].narrow(0, h0, h1 - h0).fill_(true);
        }
    }
    return {clean, held};
}

// (1, N, C) standardised latents -> (4N, 263) real features, decoded in overlapping windows.
torch::Tensor decodeCanvas(const LoadedModel& model, const torch::Tensor& z, int factor) {
    const int tokens = static_cast<int>(z.size(1));
    const int maxTokens = model.manifest.config.mocmae.maxFrames / factor;
    std::vector<Window> windows;
    for (const auto& [s, n] : splitSpan(0, tokens, maxTokens, kDecodeOverlapTokens))
        windows.push_back({s, n, 0});
    const int rows = windows.front().length;
    std::vector<int> lengths, frameLengths;
    for (const Window& w : windows) {
        lengths.push_back(w.length);
        frameLengths.push_back(w.length * factor);
    }
    const torch::Tensor decoded =
        decodeLatents(model, gatherWindows(z, windows, rows), lengthMask(lengths, rows),
                      lengthMask(frameLengths, rows * factor))
            .to(torch::kCPU);
    auto sum = torch::zeros({int64_t(tokens) * factor, kFeatureDim});
    auto weight = torch::zeros({int64_t(tokens) * factor, 1});
    for (size_t i = 0; i < windows.size(); ++i) {
        const Window& w = windows[i];
        const torch::Tensor weights =
            windowWeights(w.start * factor, w.length * factor, tokens * factor,
                          kDecodeOverlapTokens * factor / 2)
                .unsqueeze(1);
        sum.narrow(0, w.start * factor, w.length * factor)
            .add_(decoded[static_cast<int64_t>(i)].narrow(0, 0, w.length * factor) * weights);
        weight.narrow(0, w.start * factor, w.length * factor).add_(weights);
    }
    return (sum / weight).contiguous();
}

// Made frames next to kept ones shifted by the decoder's error on the kept neighbour, fading
// out, so the seam is continuous; kept frames are the request's exactly.
FeatureClip pasteKept(const CompositionRequest& r, const torch::Tensor& composed, int canvasStart) {
    FeatureClip out = r.kept.frames == r.frames ? r.kept : FeatureClip(r.frames);
    const float* made = composed.data_ptr<float>();
    const auto madeFrame = [&](int f) {
        return made + static_cast<size_t>(f - canvasStart) * kFeatureDim;
    };
    const auto kept = [&](int f) { return !r.keep.empty() && r.keep[static_cast<size_t>(f)]; };
    for (int f = 0; f < r.frames; ++f)
        if (!kept(f)) std::copy(madeFrame(f), madeFrame(f) + kFeatureDim, out.frame(f));
    // The made frames after a kept one (in `direction`) shifted so the seam matches the kept
    // frame's position and velocity, fading out as a cubic Hermite curve that ends flat.
    const auto shift = [&](int keptFrame, int from, int direction, int limit) {
        const int before = keptFrame - direction;  // the kept neighbour, for its velocity
        const bool hasVelocity = before >= 0 && before < r.frames && kept(before) &&
                                 before >= canvasStart &&
                                 before < canvasStart + static_cast<int>(composed.size(0));
        float position[kFeatureDim], velocity[kFeatureDim];
        for (int c = 0; c < kFeatureDim; ++c) {
            position[c] = r.kept.frame(keptFrame)[c] - madeFrame(keptFrame)[c];
            velocity[c] =
                hasVelocity ? position[c] - (r.kept.frame(before)[c] - madeFrame(before)[c]) : 0.0f;
        }
        for (int d = 0; d < kSeamFrames; ++d) {
            const int f = from + direction * d;
            if (direction > 0 ? f >= limit : f < limit) break;
            const float t = static_cast<float>(d + 1) / (kSeamFrames + 1);
            const float h0 = (1.0f + 2.0f * t) * (1.0f - t) * (1.0f - t);      // 1 -> 0, flat ends
            const float h1 = t * (1.0f - t) * (1.0f - t) * (kSeamFrames + 1);  // slope 1 -> 0
            for (int c = 0; c < kFeatureDim; ++c)
                out.frame(f)[c] += position[c] * h0 + velocity[c] * h1;
        }
    };
    for (int f = 0; f < r.frames;) {
        if (kept(f)) {
            ++f;
            continue;
        }
        const int first = f;
        while (f < r.frames && !kept(f)) ++f;
        if (first > 0) shift(first - 1, first, +1, f);
        if (f < r.frames) shift(f, f - 1, -1, first);
    }
    return out;
}

// The root path fit of the whole clip onto the trajectory's exact frames (x and z).
FeatureClip fitToTrajectory(const FeatureClip& clip, const PelvisTrajectory& trajectory) {
    const int64_t frames = clip.frames;
    const TrajectoryTensors t = trajectoryTensors(trajectory, frames);
    const torch::Tensor fitted = model::fitRootPath(
        featureTensorOf(clip), torch::ones({1, frames}, torch::kBool), t.positions, t.exact);
    return featureClipOf(fitted, 0, clip.frames);
}

// A timeline's trajectory (every constrained frame, x and z) and joint targets over the
// canvas's `frames` (the canvas starts at frame 0 when nothing is kept).
JointTargets compositionTargets(const CompositionRequest& r, int frames) {
    JointTargets path;
    if (r.trajectory) {
        const TrajectoryTensors t = trajectoryTensors(*r.trajectory, frames);
        path = pelvisTargets(t.positions, t.constrained);
    }
    return mergeTargets(path, jointTargets(r.targets, 1, frames));
}

}  // namespace

ComposedMotion composeMotion(const LoadedModel& model, const CompositionRequest& r,
                             const diffusion::StepCallback& onStep) {
    const auto& config = model.manifest.config;
    const int factor = 1 << config.mocmae.downsampleLayers;
    const int maxTokens = static_cast<int>(config.ccdit.maxLatentTokens);
    const torch::Device device = model.placement.device;

    // The part to sample: every frame to make and a few seconds of kept context around them.
    int firstNew = 0, endNew = r.frames;
    if (!r.keep.empty()) {
        while (firstNew < r.frames && r.keep[static_cast<size_t>(firstNew)]) ++firstNew;
        while (endNew > firstNew && r.keep[static_cast<size_t>(endNew) - 1]) --endNew;
    }
    const int canvasStart = std::max(0, firstNew - kContextFrames);
    const int canvasEnd = std::min(r.frames, endNew + kContextFrames);
    const int tokens = (canvasEnd - canvasStart + factor - 1) / factor;

    const std::vector<Window> windows = segmentWindows(r, canvasStart, tokens, factor, maxTokens);
    std::vector<std::string> prompts;
    std::vector<int> lengths;
    std::vector<float> scales;
    int rows = 0;
    for (const Window& w : windows) {
        prompts.push_back(r.segments[w.segment].prompt);
        lengths.push_back(w.length);
        scales.push_back(r.segments[w.segment].cfgScale.value_or(r.cfgScale));
        rows = std::max(rows, w.length);
    }
    const auto samplerConfig = samplerConfigFor(model.manifest, r.sampler, r.steps);
    NetworkConditions conditions;
    conditions.prompts = prompts;
    conditions.tokens = lengths;
    conditions.maxTokens = rows;
    conditions.guidanceScales = scales;
    conditions.student = r.sampler == SamplerChoice::kLcm;
    conditions.timesteps = diffusion::makeScheduler(samplerConfig)->timesteps();
    ConditionedNetwork network = conditionNetwork(model, conditions);
    std::vector<torch::Tensor> weights;
    auto weightSum = torch::zeros({tokens}, device);
    for (const Window& w : windows) {
        weights.push_back(windowWeights(w.start, w.length, tokens, kTransitionTokens).to(device));
        weightSum.narrow(0, w.start, w.length).add_(weights.back());
    }
    const int64_t count = static_cast<int64_t>(windows.size());
    // Every window denoised in one guided batch, the canvas taking their weighted mean.
    diffusion::Denoiser denoiser = [&](const torch::Tensor& x, const torch::Tensor& t) {
        const torch::Tensor guided =
            network.forward(gatherWindows(x, windows, rows), t.expand({count}));
        auto canvas = torch::zeros_like(x);
        for (int64_t i = 0; i < count; ++i) {
            const Window& w = windows[static_cast<size_t>(i)];
            canvas[0]
                .narrow(0, w.start, w.length)
                .add_(guided[i].narrow(0, 0, w.length) *
                      weights[static_cast<size_t>(i)].unsqueeze(1));
        }
        return canvas / weightSum.view({1, tokens, 1});
    };

    // Guidance decodes the whole canvas, as the result is decoded (timelines only: with
    // kept frames there are no targets).
    const JointTargets targets =
        r.keep.empty() ? compositionTargets(r, tokens * factor) : JointTargets{};
    GuidanceSettings guidance;
    guidance.strength = r.guidance;
    const LatentDecoder decodeAll = [&model, factor](const torch::Tensor& z) {
        return decodeCanvas(model, z, factor).unsqueeze(0);
    };
    if (!targets.empty())
        denoiser =
            guideTowardTargets(std::move(denoiser), model, decodeAll, targets,
                               diffusion::parsePredictionType(config.ccdit.target), guidance);

    auto [clean, held] = heldTokens(model, r, canvasStart, tokens, factor);
    auto generator = at::make_generator<at::CPUGeneratorImpl>(r.seed);
    const torch::Tensor noise =
        torch::randn({1, tokens, config.ccdit.latentDim}, generator).to(device);
    const diffusion::KnownSample known{clean, held, {}};
    torch::Tensor z = diffusion::sample(
        samplerConfig, denoiser, noise, diffusion::generatorNoise(r.seed ^ 0x9E3779B97F4A7C15ull),
        onStep, nullptr, held.any().item<bool>() ? &known : nullptr);
    if (!targets.empty())
        z = moveTowardTargets(decodeAll, z, targets, guidance, guidance.finalIterations);

    ComposedMotion result;
    result.features = pasteKept(r, decodeCanvas(model, z, factor), canvasStart);
    if (r.trajectory) result.features = fitToTrajectory(result.features, *r.trajectory);
    for (size_t i = 1; i < r.segments.size(); ++i)
        result.transitions.push_back(r.segments[i].startFrame);
    result.unknownWords.resize(r.segments.size());
    for (size_t i = windows.size(); i-- > 0;)
        result.unknownWords[windows[i].segment] = network.unknownWords[i];
    return result;
}

}  // namespace come
