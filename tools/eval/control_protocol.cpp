#include "eval/control_protocol.hpp"

#include <algorithm>
#include <chrono>
#include <optional>
#include <random>
#include <stdexcept>

#include "come/skeleton/clip_window.hpp"
#include "come/skeleton/features.hpp"
#include "come/skeleton/foot_pinning.hpp"
#include "eval/diversity.hpp"
#include "eval/fid.hpp"
#include "eval/foot_skating.hpp"
#include "eval/matching.hpp"
#include "model/root_path_fit.hpp"
#include "runtime/latent_generation.hpp"
#include "runtime/start_heading.hpp"
#include "tensor/feature_tensors.hpp"

namespace come::eval {
namespace {

struct ControlCase {
    const DatasetItem* item;
    FeatureClip real;                  // the centred window, cut to the latent rate
    std::vector<glm::vec3> pelvis;     // its pelvis path (recovered from the window)
    std::vector<uint8_t> constrained;  // per frame
};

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

// How a set of cases is generated: with the control path for the ControlNet, and with
// sampling-time guidance towards it.
struct Steering {
    bool controlNet = false;
    bool guidance = false;
};

struct GeneratedCases {
    std::vector<FeatureClip> clips;  // in each clip's own frame
    std::vector<float> headings;     // each clip's start heading (runtime/start_heading)
    double secondsPerClip = 0.0;
};

// The start headings of cases [begin, end) of `request`'s batch: 0 for a path that stays near
// the origin, else the path's start lined up with the prompt's own way of moving.
std::vector<float> caseHeadings(const LoadedModel& model, const std::vector<ControlCase>& cases,
                                size_t begin, const LatentBatchRequest& request) {
    std::vector<std::optional<PathStart>> starts;
    std::vector<int> at;
    for (size_t i = 0; i < request.prompts.size(); ++i) {
        const ControlCase& c = cases[begin + i];
        PelvisTrajectory path;
        path.positions = c.pelvis;
        path.mask.assign(c.constrained.begin(), c.constrained.end());
        starts.push_back(pathStart(path, c.real.frames));
        at.push_back(starts.back() ? starts.back()->frame : 0);
    }
    std::vector<float> headings(starts.size(), 0.0f);
    if (std::none_of(starts.begin(), starts.end(), [](const auto& s) { return s.has_value(); }))
        return headings;
    const std::vector<glm::vec2> natural = naturalPelvis(model, request, at);
    for (size_t i = 0; i < starts.size(); ++i)
        if (starts[i]) headings[i] = alignedHeading(*starts[i], natural[i]);
    return headings;
}

// Generates every case, steered as asked.
GeneratedCases generateCases(const LoadedModel& model, const std::vector<ControlCase>& cases,
                             Steering steering, const ControlOptions& options,
                             const std::function<void(int64_t)>& onGenerated) {
    const auto start = std::chrono::steady_clock::now();
    std::vector<FeatureClip> out;
    std::vector<float> headings;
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
        request.cfgScale = options.generation.cfgScale;
        request.steps = options.generation.steps;
        request.sampler = options.generation.sampler;
        request.seed = options.seed + begin;  // the same noise with and without control
        std::vector<float> batchHeadings(end - begin, 0.0f);
        const bool steered = steering.controlNet || steering.guidance;
        if (steered && options.startHeading)
            batchHeadings = caseHeadings(model, cases, begin, request);
        headings.insert(headings.end(), batchHeadings.begin(), batchHeadings.end());
        if (steered) {
            const int64_t n = static_cast<int64_t>(end - begin);
            auto path = torch::zeros({n, maxFrames, 3});
            auto constrained = torch::zeros({n, maxFrames}, torch::kBool);
            auto positions = path.accessor<float, 3>();
            auto mask = constrained.accessor<bool, 2>();
            for (size_t i = begin; i < end; ++i)
                for (int f = 0; f < cases[i].real.frames; ++f) {
                    if (!cases[i].constrained[size_t(f)]) continue;
                    const int64_t b = static_cast<int64_t>(i - begin);
                    const glm::vec3 p =
                        turnedBy(cases[i].pelvis[size_t(f)], -batchHeadings[size_t(b)]);
                    positions[b][f][0] = p.x;
                    positions[b][f][1] = p.y;
                    positions[b][f][2] = p.z;
                    mask[b][f] = true;
                }
            if (steering.controlNet) {
                request.controlPositions = path;
                request.controlMask = constrained;
            }
            if (steering.guidance) {
                request.targets = pelvisTargets(path, constrained);
                request.guidance = options.guidance;
            }
        }
        // No fitMask: the ControlNet's own path (fitCases adds the fit afterwards).
        torch::NoGradGuard noGrad;
        const auto result = generateBatch(model, request);
        for (size_t i = begin; i < end; ++i)
            out.push_back(featureClipOf(result.features, static_cast<int64_t>(i - begin),
                                        cases[i].real.frames));
        if (onGenerated) onGenerated(static_cast<int64_t>(end - begin));
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return {std::move(out), std::move(headings),
            seconds / double(std::max<size_t>(cases.size(), 1))};
}

// The controlled clips with their roots fitted onto the constrained frames (what generation
// with fitTrajectory returns: the fit is a pure function of the decoded clip).
std::vector<FeatureClip> fitCases(const std::vector<ControlCase>& cases,
                                  const std::vector<FeatureClip>& motions,
                                  const std::vector<float>& headings) {
    std::vector<FeatureClip> out;
    for (size_t i = 0; i < cases.size(); ++i) {
        const int frames = motions[i].frames;
        const torch::Tensor features = featureTensorOf(motions[i]);
        auto target = torch::zeros({1, frames, 3});
        auto constrained = torch::zeros({1, frames}, torch::kBool);
        auto targetAt = target.accessor<float, 3>();
        auto constrainedAt = constrained.accessor<bool, 2>();
        for (int f = 0; f < frames; ++f) {
            if (!cases[i].constrained[size_t(f)]) continue;
            const glm::vec3 p = turnedBy(cases[i].pelvis[size_t(f)], -headings[i]);  // own frame
            for (int k = 0; k < 3; ++k) targetAt[0][f][k] = p[k];
            constrainedAt[0][f] = true;
        }
        out.push_back(
            featureClipOf(model::fitRootPath(features, torch::ones({1, frames}, torch::kBool),
                                             target, constrained),
                          0, frames));
    }
    return out;
}

// `headings`: each motion's start heading (empty: none turned).
ControlRow measure(const std::string& name, const std::vector<ControlCase>& cases,
                   const std::vector<FeatureClip>& motions, TrainedEvaluator& evaluator,
                   const torch::Tensor& textEmbeddings, const GaussianStats& reference,
                   const ControlOptions& options, const std::vector<float>& headings = {},
                   double secondsPerClip = 0.0) {
    ControlRow row;
    row.name = name;
    row.secondsPerClip = secondsPerClip;
    int64_t frames = 0, farFrames = 0, farClips = 0;
    double distance = 0.0, groundDistance = 0.0;
    SkateCount skate;
    for (size_t i = 0; i < cases.size(); ++i) {
        const JointClip joints =
            turnedBy(jointsFromFeatures(motions[i]), headings.empty() ? 0.0f : headings[i]);
        const SkateCount clipSkate = footSkating(joints);
        skate.skating += clipSkate.skating;
        skate.pairs += clipSkate.pairs;
        bool far = false;
        for (int f = 0; f < joints.frames; ++f) {
            if (!cases[i].constrained[size_t(f)]) continue;
            const glm::vec3 miss = joints.at(f, 0) - cases[i].pelvis[size_t(f)];
            const double d = glm::length(miss);
            distance += d;
            groundDistance += std::hypot(double(miss.x), double(miss.z));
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
    row.groundError = groundDistance / double(std::max<int64_t>(frames, 1));
    row.footSkating = skate.ratio();
    const torch::Tensor motion = evaluator.embedMotions(pointers(motions));
    row.fid = frechetDistance(gaussianStats(motion), reference);
    row.top3 = rPrecision(motion, textEmbeddings).topK[2];
    row.diversity = diversity(motion, std::min<int64_t>(options.diversityPairs, motion.size(0) / 2),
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
        case ControlMode::Dense:
            return "dense";
        case ControlMode::Sparse:
            return "sparse";
        case ControlMode::End:
            return "end";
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
        c.real = clipWindow(item->features, w.start, length);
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
    const std::string& name = model.manifest.name;
    const std::string mode = " (" + controlModeName(options.mode) + ")";
    // Each steering measured as generated, then after the root path fit that generation applies.
    const auto addRows = [&](const std::string& label, Steering steering) {
        const GeneratedCases made = generateCases(model, cases, steering, options, onGenerated);
        rows.push_back(measure(name + label, cases, made.clips, evaluator, textEmbeddings,
                               reference, options, made.headings, made.secondsPerClip));
        const std::vector<FeatureClip> fitted = fitCases(cases, made.clips, made.headings);
        rows.push_back(measure(name + label + " + root path fit", cases, fitted, evaluator,
                               textEmbeddings, reference, options, made.headings,
                               made.secondsPerClip));
        std::vector<FeatureClip> pinned;
        for (const FeatureClip& clip : fitted)
            pinned.push_back(pinPlantedFeet(clip, options.pinning));
        rows.push_back(measure(name + label + " + root path fit + foot pinning", cases, pinned,
                               evaluator, textEmbeddings, reference, options, made.headings,
                               made.secondsPerClip));
    };
    addRows(" (no control)", {false, false});  // the fit alone: what the steering adds
    addRows(" + ControlNet" + mode, {true, false});
    addRows(" + ControlNet + guidance" + mode, {true, true});
    return rows;
}

MarkdownTable controlTable(const std::vector<ControlRow>& rows) {
    MarkdownTable t;
    t.header = {"Method",       "FID ↓",       "R-Precision top-3 ↑", "Diversity →",
                "Traj. err. ↓", "Loc. err. ↓", "Avg. err. (m) ↓",     "Avg. XZ err. (m) ↓",
                "Foot skate ↓", "s / clip"};
    for (const auto& r : rows)
        t.rows.push_back({r.name, formatNumber(r.fid), formatNumber(r.top3),
                          formatNumber(r.diversity), formatNumber(r.trajectoryError),
                          formatNumber(r.locationError), formatNumber(r.averageError),
                          formatNumber(r.groundError), formatNumber(r.footSkating),
                          r.secondsPerClip > 0 ? formatNumber(r.secondsPerClip) : ""});
    return t;
}

}  // namespace come::eval
