#include "eval/control_protocol.hpp"

#include <algorithm>
#include <random>
#include <stdexcept>

#include "come/skeleton/features.hpp"
#include "eval/diversity.hpp"
#include "eval/fid.hpp"
#include "eval/foot_skating.hpp"
#include "eval/matching.hpp"
#include "model/root_path_fit.hpp"
#include "runtime/latent_generation.hpp"

namespace come::eval {
namespace {

struct ControlCase {
    const DatasetItem* item;
    FeatureClip real;                  // the centred window, cut to the latent rate
    std::vector<glm::vec3> pelvis;     // its pelvis path (recovered from the window)
    std::vector<uint8_t> constrained;  // per frame
};

FeatureClip cutWindow(const FeatureClip& clip, int start, int length) {
    FeatureClip out(length);
    std::copy(clip.values.begin() + static_cast<std::ptrdiff_t>(start) * kFeatureDim,
              clip.values.begin() + static_cast<std::ptrdiff_t>(start + length) * kFeatureDim,
              out.values.begin());
    return out;
}

std::vector<uint8_t> drawMask(ControlMode mode, int frames, std::mt19937_64& rng) {
    std::vector<uint8_t> mask(size_t(frames), 0);
    if (mode == ControlMode::Dense) {
        std::fill(mask.begin(), mask.end(), 1);
    } else if (mode == ControlMode::End) {
        mask.back() = 1;
    } else {
        const int count = std::max(1, frames / 20);
        std::vector<int> order(static_cast<size_t>(frames));
        for (int i = 0; i < frames; ++i) order[size_t(i)] = i;
        for (int i = 0; i < count; ++i) {
            const int j = i + static_cast<int>(uniformBelow(rng, uint64_t(frames - i)));
            std::swap(order[size_t(i)], order[size_t(j)]);
            mask[size_t(order[size_t(i)])] = 1;
        }
    }
    return mask;
}

std::vector<const FeatureClip*> pointers(const std::vector<FeatureClip>& clips) {
    std::vector<const FeatureClip*> out;
    for (const auto& c : clips) out.push_back(&c);
    return out;
}

// Generates every case, with or without its control path.
std::vector<FeatureClip> generateCases(const LoadedModel& model,
                                       const std::vector<ControlCase>& cases, bool withControl,
                                       const ControlOptions& options,
                                       const std::function<void(int64_t)>& onGenerated) {
    std::vector<FeatureClip> out;
    const size_t batch = static_cast<size_t>(options.generation.batch);
    for (size_t begin = 0; begin < cases.size(); begin += batch) {
        const size_t end = std::min(cases.size(), begin + batch);
        LatentBatchRequest request;
        int maxFrames = 0;
        for (size_t i = begin; i < end; ++i) {
            request.prompts.push_back(cases[i].item->texts.front().caption);
            request.frames.push_back(cases[i].real.frames);
            maxFrames = std::max(maxFrames, cases[i].real.frames);
        }
        if (withControl) {
            const int64_t n = static_cast<int64_t>(end - begin);
            request.controlPositions = torch::zeros({n, maxFrames, 3});
            request.controlMask = torch::zeros({n, maxFrames}, torch::kBool);
            auto positions = request.controlPositions.accessor<float, 3>();
            auto mask = request.controlMask.accessor<bool, 2>();
            for (size_t i = begin; i < end; ++i)
                for (int f = 0; f < cases[i].real.frames; ++f) {
                    if (!cases[i].constrained[size_t(f)]) continue;
                    const int64_t b = static_cast<int64_t>(i - begin);
                    positions[b][f][0] = cases[i].pelvis[size_t(f)].x;
                    positions[b][f][1] = cases[i].pelvis[size_t(f)].y;
                    positions[b][f][2] = cases[i].pelvis[size_t(f)].z;
                    mask[b][f] = true;
                }
        }
        request.cfgScale = options.generation.cfgScale;
        request.steps = options.generation.steps;
        request.sampler = options.generation.sampler;
        request.seed = options.seed + begin;  // the same noise with and without control
        // No fitMask: the ControlNet's own path (fitCases adds the fit afterwards).
        torch::NoGradGuard noGrad;
        const auto result = generateBatch(model, request);
        const auto features = result.features.to(torch::kCPU, torch::kFloat32).contiguous();
        for (size_t i = begin; i < end; ++i) {
            const int f = cases[i].real.frames;
            FeatureClip clip(f);
            const auto rows = features[static_cast<int64_t>(i - begin)].narrow(0, 0, f).contiguous();
            std::copy(rows.data_ptr<float>(), rows.data_ptr<float>() + clip.values.size(),
                      clip.values.begin());
            out.push_back(std::move(clip));
        }
        if (onGenerated) onGenerated(static_cast<int64_t>(end - begin));
    }
    return out;
}

// The controlled clips with their roots fitted onto the constrained frames (what generation
// with fitTrajectory returns: the fit is a pure function of the decoded clip).
std::vector<FeatureClip> fitCases(const std::vector<ControlCase>& cases,
                                  const std::vector<FeatureClip>& motions) {
    std::vector<FeatureClip> out;
    for (size_t i = 0; i < cases.size(); ++i) {
        const int frames = motions[i].frames;
        const auto features =
            torch::from_blob(const_cast<float*>(motions[i].values.data()),
                             {1, frames, kFeatureDim}, torch::kFloat);
        auto target = torch::zeros({1, frames, 3});
        auto constrained = torch::zeros({1, frames}, torch::kBool);
        auto targetAt = target.accessor<float, 3>();
        auto constrainedAt = constrained.accessor<bool, 2>();
        for (int f = 0; f < frames; ++f) {
            if (!cases[i].constrained[size_t(f)]) continue;
            const glm::vec3& p = cases[i].pelvis[size_t(f)];
            for (int k = 0; k < 3; ++k) targetAt[0][f][k] = p[k];
            constrainedAt[0][f] = true;
        }
        const auto fitted = model::fitRootPath(features, torch::ones({1, frames}, torch::kBool),
                                               target, constrained)
                                .contiguous();
        FeatureClip clip(frames);
        std::copy(fitted.data_ptr<float>(), fitted.data_ptr<float>() + clip.values.size(),
                  clip.values.begin());
        out.push_back(std::move(clip));
    }
    return out;
}

ControlRow measure(const std::string& name, const std::vector<ControlCase>& cases,
                   const std::vector<FeatureClip>& motions, TrainedEvaluator& evaluator,
                   const torch::Tensor& textEmbeddings, const GaussianStats& reference,
                   const ControlOptions& options) {
    ControlRow row;
    row.name = name;
    int64_t frames = 0, farFrames = 0, farClips = 0;
    double distance = 0.0;
    SkateCount skate;
    for (size_t i = 0; i < cases.size(); ++i) {
        const JointClip joints = jointsFromFeatures(motions[i]);
        const SkateCount clipSkate = footSkating(joints);
        skate.skating += clipSkate.skating;
        skate.pairs += clipSkate.pairs;
        bool far = false;
        for (int f = 0; f < joints.frames; ++f) {
            if (!cases[i].constrained[size_t(f)]) continue;
            const double d = glm::length(joints.at(f, 0) - cases[i].pelvis[size_t(f)]);
            distance += d;
            ++frames;
            if (d > kControlThresholdMetres) {
                ++farFrames;
                far = true;
            }
        }
        farClips += far ? 1 : 0;
    }
    row.trajectoryError = double(farClips) / double(cases.size());
    row.locationError = double(farFrames) / double(std::max<int64_t>(frames, 1));
    row.averageError = distance / double(std::max<int64_t>(frames, 1));
    row.footSkating = skate.ratio();
    const torch::Tensor motion = evaluator.embedMotions(pointers(motions));
    row.fid = frechetDistance(gaussianStats(motion), reference);
    row.top3 = rPrecision(motion, textEmbeddings).topK[2];
    row.diversity = diversity(motion, std::min<int64_t>(options.diversityPairs,
                                                        motion.size(0) / 2),
                              options.seed + 7);
    return row;
}

}  // namespace

ControlMode parseControlMode(const std::string& name) {
    if (name == "dense") return ControlMode::Dense;
    if (name == "sparse") return ControlMode::Sparse;
    if (name == "end") return ControlMode::End;
    throw std::invalid_argument("control mode '" + name + "' (known: dense, sparse, end)");
}

std::string controlModeName(ControlMode mode) {
    switch (mode) {
        case ControlMode::Dense: return "dense";
        case ControlMode::Sparse: return "sparse";
        case ControlMode::End: return "end";
    }
    return "?";
}

std::vector<ControlRow> evaluateControl(const LoadedModel& model, TrainedEvaluator& evaluator,
                                        const std::vector<const DatasetItem*>& items,
                                        const ControlOptions& options,
                                        const std::function<void(int64_t)>& onGenerated) {
    if (!model.controlnet)
        throw std::invalid_argument(model.dir.string() + ": this model has no ControlNet");
    const int factor = 1 << model.manifest.config.mocmae.downsampleLayers;
    std::mt19937_64 rng(options.seed);
    std::vector<ControlCase> cases;
    for (const DatasetItem* item : items) {
        if (item->texts.empty()) continue;
        const FrameWindow w = evaluationWindow(item->features.frames);
        const int length = w.length / factor * factor;
        if (length < factor) continue;
        ControlCase c;
        c.item = item;
        c.real = cutWindow(item->features, w.start, length);
        const JointClip joints = jointsFromFeatures(c.real);
        for (int f = 0; f < length; ++f) c.pelvis.push_back(joints.at(f, 0));
        c.constrained = drawMask(options.mode, length, rng);
        cases.push_back(std::move(c));
    }
    if (cases.size() < static_cast<size_t>(kRPrecisionBatch))
        throw std::invalid_argument("the control evaluation needs at least 32 captioned clips");
    // R-precision ranks each caption within batches of 32: in dataset order a batch holds the
    // takes of one content, so the clips are shuffled first (as T2M's loader shuffles).
    for (size_t i = cases.size(); i > 1; --i)
        std::swap(cases[i - 1], cases[size_t(uniformBelow(rng, uint64_t(i)))]);

    std::vector<const DatasetText*> texts;
    std::vector<FeatureClip> real;
    for (const auto& c : cases) {
        texts.push_back(&c.item->texts.front());
        real.push_back(c.real);
    }
    const torch::Tensor textEmbeddings = evaluator.embedTexts(texts);
    const GaussianStats reference = gaussianStats(evaluator.embedMotions(pointers(real)));

    std::vector<ControlRow> rows;
    rows.push_back(
        measure("Real motion", cases, real, evaluator, textEmbeddings, reference, options));
    const auto plain = generateCases(model, cases, false, options, onGenerated);
    rows.push_back(measure(model.manifest.name + " (no control)", cases, plain, evaluator,
                           textEmbeddings, reference, options));
    // The fit alone, on clips generated without the ControlNet: what the ControlNet adds.
    rows.push_back(measure(model.manifest.name + " (no control) + root path fit", cases,
                           fitCases(cases, plain), evaluator, textEmbeddings, reference, options));
    const auto controlled = generateCases(model, cases, true, options, onGenerated);
    const std::string mode = " (" + controlModeName(options.mode) + ")";
    rows.push_back(measure(model.manifest.name + " + ControlNet" + mode, cases, controlled,
                           evaluator, textEmbeddings, reference, options));
    rows.push_back(measure(model.manifest.name + " + ControlNet + root path fit" + mode, cases,
                           fitCases(cases, controlled), evaluator, textEmbeddings, reference,
                           options));
    return rows;
}

MarkdownTable controlTable(const std::vector<ControlRow>& rows) {
    MarkdownTable t;
    t.header = {"Method",        "FID ↓",          "R-Precision top-3 ↑", "Diversity →",
                "Traj. err. ↓", "Loc. err. ↓", "Avg. err. (m) ↓", "Foot skate ↓"};
    for (const auto& r : rows)
        t.rows.push_back({r.name, formatNumber(r.fid), formatNumber(r.top3),
                          formatNumber(r.diversity), formatNumber(r.trajectoryError),
                          formatNumber(r.locationError), formatNumber(r.averageError),
                          formatNumber(r.footSkating)});
    return t;
}

}  // namespace come::eval
