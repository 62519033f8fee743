#include "runtime/request_validation.hpp"

#include <cmath>
#include <string>

namespace come {

namespace {

std::string number(float v) {
    std::string s = std::to_string(v);
    s.erase(s.find_last_not_of('0') + 1);
    if (!s.empty() && s.back() == '.') s.pop_back();
    return s;
}

}  // namespace

void requireFiniteIn(float v, float lo, float hi, const std::string& field) {
    if (!std::isfinite(v) || v < lo || v > hi)
        throw std::invalid_argument(field + " must be a finite number in [" + number(lo) + ", " +
                                    number(hi) + "] (got " + number(v) + ")");
}

void validateTrajectory(const PelvisTrajectory& t, size_t maxFrames) {
    if (t.positions.size() != t.mask.size() || t.positions.empty() ||
        t.positions.size() > maxFrames)
        throw std::invalid_argument("trajectory: needs 1.." + std::to_string(maxFrames) +
                                    " positions with a mask value each");
    for (size_t i = 0; i < t.positions.size(); ++i)
        if (t.mask[i] && !(std::isfinite(t.positions[i].x) && std::isfinite(t.positions[i].y) &&
                           std::isfinite(t.positions[i].z)))
            throw std::invalid_argument("trajectory: frame " + std::to_string(i) +
                                        " is constrained but not finite");
}

void validateTargets(const std::vector<JointTarget>& targets, int frames) {
    if (targets.size() > kMaxJointTargets)
        throw std::invalid_argument("targets: at most " + std::to_string(kMaxJointTargets) +
                                    " (got " + std::to_string(targets.size()) + ")");
    for (size_t i = 0; i < targets.size(); ++i) {
        const JointTarget& t = targets[i];
        const std::string name = "target " + std::to_string(i);
        if (t.joint < 0 || t.joint >= kNumJoints)
            throw std::invalid_argument(name + ": joint must be in [0, " +
                                        std::to_string(kNumJoints - 1) + "] (got " +
                                        std::to_string(t.joint) + ")");
        if (t.frame < 0 || t.frame >= frames)
            throw std::invalid_argument(name + ": frame " + std::to_string(t.frame) +
                                        " is outside the clip's frames 0.." +
                                        std::to_string(frames - 1));
        for (int k = 0; k < 3; ++k)
            requireFiniteIn(t.position[k], -1000.0f, 1000.0f,
                            name + ": position " + std::string(1, "xyz"[k]));
        if (!(t.weight > 0.0f))
            throw std::invalid_argument(name + ": weight must be > 0 (got " +
                                        std::to_string(t.weight) + ")");
        requireFiniteIn(t.weight, 0.0f, kMaxTargetWeight, name + ": weight");
        if (t.space != TargetSpace::kWorld && t.space != TargetSpace::kBody)
            throw std::invalid_argument(name + ": unknown space");
    }
}

void validateRequest(const GenerationRequest& r, const GeneratorLimits& limits) {
    if (r.prompts.empty()) throw std::invalid_argument("request: no prompts");
    for (size_t i = 0; i < r.prompts.size(); ++i)
        if (r.prompts[i].size() > limits.maxPromptBytes)
            throw std::invalid_argument("prompt " + std::to_string(i) + " is longer than " +
                                        std::to_string(limits.maxPromptBytes) + " bytes");
    if (r.samplesPerPrompt < 1 ||
        static_cast<int64_t>(r.prompts.size()) * r.samplesPerPrompt > limits.maxBatch)
        throw std::invalid_argument(
            "prompts x samples must be within 1.." + std::to_string(limits.maxBatch) + " (got " +
            std::to_string(r.prompts.size()) + " x " + std::to_string(r.samplesPerPrompt) + ")");
    requireFiniteIn(r.seconds, kMinSeconds, kMaxSeconds, "seconds");
    requireFiniteIn(r.cfgScale, 0.0f, kMaxCfgScale, "cfg scale");
    requireFiniteIn(r.controlScale, 0.0f, kMaxControlScale, "control scale");
    if (r.steps < 1 || r.steps > kMaxSteps)
        throw std::invalid_argument("steps must be in [1, " + std::to_string(kMaxSteps) +
                                    "] (got " + std::to_string(r.steps) + ")");
    requireFiniteIn(r.guidance, 0.0f, kMaxGuidance, "guidance");
    if (r.headingChoice != HeadingChoice::kAuto && r.headingChoice != HeadingChoice::kFixed)
        throw std::invalid_argument("heading: unknown choice");
    requireFiniteIn(r.heading, -kMaxHeading, kMaxHeading, "heading (radians)");
    if (r.trajectory) validateTrajectory(*r.trajectory, static_cast<size_t>(kMaxFrames));
    validateTargets(r.targets, kMaxFrames);
}

void validateSampler(SamplerChoice sampler, int steps, const Generator& generator) {
    if (sampler != SamplerChoice::kLcm) return;
    const std::optional<StudentInfo> student = generator.student();
    if (!student)
        throw UnsupportedRequest(
            "this model has no distilled student, so the lcm sampler cannot be used");
    if (steps > student->maxSteps)
        throw std::invalid_argument("steps: the lcm sampler takes 1 to " +
                                    std::to_string(student->maxSteps) + " (got " +
                                    std::to_string(steps) + ")");
}

void validateRequest(const GenerationRequest& request, const Generator& generator) {
    validateRequest(request, generator.limits());
    if (request.trajectory && !generator.hasControlNet())
        throw UnsupportedRequest("this model has no ControlNet, so a trajectory cannot be used");
    validateSampler(request.sampler, request.steps, generator);
    validateTargets(request.targets, generator.framesFor(request.seconds));
}

}  // namespace come
