#include "runtime/start_heading.hpp"

#include <algorithm>
#include <cmath>

#include "come/skeleton/features.hpp"
#include "runtime/latent_generation.hpp"

namespace come {

namespace {

constexpr float kPi = 3.14159265358979f;

// The pelvis over the ground at `frame` of each prompt's own motion without control.
std::vector<glm::vec2> naturalPelvis(const LoadedModel& model, const GenerationRequest& request,
                                     int frames, int frame) {
    LatentBatchRequest batch;
    batch.prompts = request.prompts;
    batch.frames.assign(request.prompts.size(), frames);
    batch.cfgScale = request.cfgScale;
    const bool student = request.sampler == SamplerChoice::kLcm;
    batch.sampler = student ? SamplerChoice::kLcm : SamplerChoice::kDpmppOde;
    batch.steps = student ? request.steps : std::min(request.steps, kNaturalSteps);
    batch.seed = request.seed;
    const torch::Tensor features = generateBatch(model, batch).features.to(torch::kFloat32);
    std::vector<glm::vec2> out;
    for (int64_t i = 0; i < features.size(0); ++i) {
        FeatureClip clip(frames);
        const torch::Tensor rows = features[i].narrow(0, 0, frames).contiguous();
        std::copy(rows.data_ptr<float>(), rows.data_ptr<float>() + rows.numel(),
                  clip.values.begin());
        const glm::vec3 p = jointsFromFeatures(clip).at(frame, kPelvis);
        out.emplace_back(p.x, p.z);
    }
    return out;
}

}  // namespace

PelvisTrajectory turnedBy(PelvisTrajectory trajectory, float heading) {
    for (glm::vec3& p : trajectory.positions) p = turnedBy(p, heading);
    return trajectory;
}

std::vector<JointTarget> turnedBy(std::vector<JointTarget> targets, float heading) {
    for (JointTarget& t : targets)
        if (t.space == TargetSpace::kWorld) t.position = turnedBy(t.position, heading);
    return targets;
}

std::optional<PathStart> pathStart(const std::optional<PelvisTrajectory>& trajectory,
                                   const std::vector<JointTarget>& targets, int frames) {
    std::optional<PathStart> best;
    const auto consider = [&](int frame, float x, float z) {
        if (frame < 0 || frame >= frames || std::hypot(x, z) < kPathStartDistance) return;
        if (!best || frame < best->frame) best = PathStart{frame, {x, z}};
    };
    if (trajectory) {
        const size_t n = std::min(trajectory->positions.size(), trajectory->mask.size());
        for (size_t f = 0; f < n; ++f)
            if (trajectory->mask[f])
                consider(int(f), trajectory->positions[f].x, trajectory->positions[f].z);
    }
    for (const JointTarget& t : targets)
        if (t.joint == kPelvis && t.space == TargetSpace::kWorld)
            consider(t.frame, t.position.x, t.position.z);
    return best;
}

float alignedHeading(const PathStart& start, glm::vec2 naturalPelvis) {
    const float path = headingOf(start.ground.x, start.ground.y);
    const float quarter = 0.5f * kPi;
    const float natural =
        glm::length(naturalPelvis) < kNaturalTravel
            ? 0.0f
            : quarter * std::round(headingOf(naturalPelvis.x, naturalPelvis.y) / quarter);
    return wrapHeading(path - natural);
}

std::vector<float> startHeadings(const LoadedModel& model, const GenerationRequest& request,
                                 int frames) {
    const size_t prompts = request.prompts.size();
    if (request.headingChoice == HeadingChoice::kFixed)
        return std::vector<float>(prompts, wrapHeading(request.heading));
    const std::optional<PathStart> start = pathStart(request.trajectory, request.targets, frames);
    if (!start) return std::vector<float>(prompts, 0.0f);
    std::vector<float> headings;
    for (const glm::vec2& natural : naturalPelvis(model, request, frames, start->frame))
        headings.push_back(alignedHeading(*start, natural));
    return headings;
}

}  // namespace come
