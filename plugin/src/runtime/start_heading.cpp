#include "runtime/start_heading.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "come/skeleton/features.hpp"
#include "runtime/latent_generation.hpp"
#include "tensor/feature_tensors.hpp"

namespace come {

std::vector<glm::vec2> naturalPelvis(const LoadedModel& model, LatentBatchRequest batch,
                                     const std::vector<int>& at) {
    if (at.size() != batch.prompts.size())
        throw std::invalid_argument("naturalPelvis: one frame per prompt is needed");
    const bool student = batch.sampler == SamplerChoice::kLcm;
    if (!student) {
        batch.sampler = SamplerChoice::kDpmppOde;
        batch.steps = std::min(batch.steps, kNaturalSteps);
    }
    batch.controlPositions = batch.controlMask = batch.fitMask = torch::Tensor();
    batch.targets = {};
    const torch::Tensor features = generateBatch(model, batch).features;
    std::vector<glm::vec2> out;
    for (size_t i = 0; i < at.size(); ++i) {
        const int frames = batch.frames[i];
        const FeatureClip clip = featureClipOf(features, int64_t(i), frames);
        const glm::vec3 p = jointsFromFeatures(clip).at(std::clamp(at[i], 0, frames - 1), kPelvis);
        out.emplace_back(p.x, p.z);
    }
    return out;
}

PelvisTrajectory turnedBy(PelvisTrajectory trajectory, float heading) {
    for (glm::vec3& p : trajectory.positions) p = turnedBy(p, heading);
    return trajectory;
}

std::vector<JointTarget> turnedBy(std::vector<JointTarget> targets, float heading) {
    for (JointTarget& t : targets)
        if (t.space == TargetSpace::kWorld) t.position = turnedBy(t.position, heading);
    return targets;
}

std::optional<PathStart> pathStart(const std::optional<PelvisTrajectory>& trajectory, int frames) {
    if (!trajectory) return std::nullopt;
    const int n = std::min({int(trajectory->positions.size()), int(trajectory->mask.size()), frames,
                            kPathStartFrames});
    int constrained = 0;
    for (int f = 0; f < n; ++f) {
        if (!trajectory->mask[size_t(f)]) continue;
        ++constrained;
        const glm::vec3& p = trajectory->positions[size_t(f)];
        if (std::hypot(p.x, p.z) < kPathStartDistance) continue;
        if (2 * constrained < f + 1) return std::nullopt;  // keyframes, not a drawn path
        return PathStart{f, {p.x, p.z}};
    }
    return std::nullopt;
}

float alignedHeading(const PathStart& start, glm::vec2 naturalPelvis) {
    const float path = headingOf(start.ground.x, start.ground.y);
    const float natural = glm::length(naturalPelvis) < kNaturalTravel
                              ? 0.0f
                              : headingOf(naturalPelvis.x, naturalPelvis.y);
    return wrapHeading(path - natural);
}

std::vector<float> startHeadings(const LoadedModel& model, const GenerationRequest& request,
                                 int frames) {
    const size_t prompts = request.prompts.size();
    if (request.headingChoice == HeadingChoice::kFixed)
        return std::vector<float>(prompts, wrapHeading(request.heading));
    const std::optional<PathStart> start = pathStart(request.trajectory, frames);
    if (!start) return std::vector<float>(prompts, 0.0f);
    LatentBatchRequest batch;
    batch.prompts = request.prompts;
    batch.frames.assign(prompts, frames);
    batch.cfgScale = request.cfgScale;
    batch.steps = request.steps;
    batch.sampler = request.sampler;
    batch.seed = request.seed;
    std::vector<float> headings;
    for (const glm::vec2& natural :
         naturalPelvis(model, batch, std::vector<int>(prompts, start->frame)))
        headings.push_back(alignedHeading(*start, natural));
    return headings;
}

}  // namespace come
