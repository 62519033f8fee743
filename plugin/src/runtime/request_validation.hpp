#pragma once
// The one place a generation request is checked (prompt sizes, batch size, finite numbers and
// their ranges, the trajectory's shape, what the model can do): come::Generator runs it before
// any work, and the C ABI, the CLI and the viewer call it to refuse a request up front.
#include <stdexcept>
#include <string>

#include "come/skeleton/humanml3d.hpp"
#include "runtime/generator.hpp"

namespace come {

// The ranges a request is checked against (the C ABI documents the same numbers).
inline constexpr float kMinSeconds = kMinFrames / kFps;  // 2.0
inline constexpr float kMaxSeconds = kMaxFrames / kFps;  // 9.8
inline constexpr float kMaxCfgScale = 20.0f;
inline constexpr float kMaxControlScale = 10.0f;
inline constexpr int kMaxSteps = 1000;
inline constexpr float kMaxGuidance = 2.0f;
inline constexpr float kMaxHeading = 6.2831855f;  // one turn either way (radians)

// A well-formed request that needs something the model lacks (a ControlNet for a trajectory).
struct UnsupportedRequest : std::invalid_argument {
    using std::invalid_argument::invalid_argument;
};

// Throws std::invalid_argument "FIELD must be a finite number in [lo, hi] (got v)".
void requireFiniteIn(float v, float lo, float hi, const std::string& field);
// 1..maxFrames positions with a mask value each, every constrained one finite (throws
// std::invalid_argument "trajectory: ...").
void validateTrajectory(const PelvisTrajectory& trajectory, size_t maxFrames);
// Each target's joint, finite position (|v| <= 1000 m), weight and frame (< `frames`); throws
// std::invalid_argument "target N: ...".
void validateTargets(const std::vector<JointTarget>& targets, int frames);
// UnsupportedRequest for the lcm sampler on a model without a student; std::invalid_argument
// for more steps than its grid has.
void validateSampler(SamplerChoice sampler, int steps, const Generator& generator);
// Throws std::invalid_argument naming the first field out of range. Needs no model.
void validateRequest(const GenerationRequest& request, const GeneratorLimits& limits = {});
// The same, then what `generator` can do (UnsupportedRequest for a trajectory without a
// ControlNet).
void validateRequest(const GenerationRequest& request, const Generator& generator);

}  // namespace come
