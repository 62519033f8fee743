#pragma once
// The generation pipeline on a loaded model, as tensors: text -> guided diffusion in the latent
// space (+ ControlNet) -> MoCMAE decoder -> real features. Shared by come::Generator, evaluation
// and the trainers' previews, so all of them sample exactly the same way.
#include <torch/torch.h>

#include <optional>
#include <string>
#include <vector>

#include "diffusion/sampler.hpp"
#include "runtime/constraint_guidance.hpp"
#include "runtime/generator.hpp"
#include "runtime/model_directory.hpp"

namespace come {

// Frames a request of `seconds` produces: rounded to whole latent steps, within 40..196.
int framesForSeconds(float seconds, int64_t framesPerLatent);

diffusion::SamplerConfig samplerConfigFor(const ModelManifest& manifest, SamplerChoice choice,
                                          int steps);

struct LatentBatchRequest {
    std::vector<std::string> prompts;  // one per clip (already expanded for samples)
    std::vector<int> frames;           // per clip, multiples of the latent rate
    float cfgScale = 2.5f;
    int steps = 10;
    SamplerChoice sampler = kDefaultSampler;
    uint64_t seed = 0;
    // Optional control: (B, T, 3) pelvis positions and (B, T) constrained flags at the frame rate.
    torch::Tensor controlPositions, controlMask;
    float controlScale = 1.0f;
    // Optional (B, T) bool: the constrained frames the decoded root is moved onto in x and z
    // (model/root_path_fit); undefined: the ControlNet's own path.
    torch::Tensor fitMask;
    // Optional joint targets (B, T, 22, 3) the sampler is guided towards (constraint_guidance);
    // pelvisTargets makes them from a trajectory.
    JointTargets targets;
    GuidanceSettings guidance;
};

// Targets for the pelvis from (B, T, 3) positions and (B, T) bool constrained frames: x and z
// weighted `weight`, the height free (a path drawn at one height does not flatten a walk's bob).
JointTargets pelvisTargets(const torch::Tensor& positions, const torch::Tensor& constrained,
                           float weight = 1.0f);
// A request's targets as tensors for `rows` clips of `frames` frames (every row the same).
JointTargets jointTargets(const std::vector<JointTarget>& targets, int64_t rows, int64_t frames);
// a with b's non-zero weights laid over it (either may be empty; same shapes otherwise).
JointTargets mergeTargets(const JointTargets& a, const JointTargets& b);

// A trajectory over `frames` frames as tensors: (1, T, 3) positions, (1, T) bool constrained
// (any non-zero mask) and exact (kTrajectoryExact: met by the root path fit); entries past the
// trajectory's end are unconstrained.
struct TrajectoryTensors {
    torch::Tensor positions, constrained, exact;
};
TrajectoryTensors trajectoryTensors(const PelvisTrajectory& trajectory, int64_t frames);

struct LatentBatchResult {
    // On the CPU whatever the model's device (every tensor of the steps stays on the model's).
    torch::Tensor features;   // (B, Tmax, 263) real (denormalised) features; padded rows are 0
    torch::Tensor frameMask;  // (B, Tmax) bool
    std::vector<std::vector<std::string>> unknownWords;
};

LatentBatchResult generateBatch(const LoadedModel& model, const LatentBatchRequest& request,
                                const diffusion::StepCallback& onStep = {});

}  // namespace come
