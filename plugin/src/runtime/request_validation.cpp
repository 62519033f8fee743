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
    if (r.trajectory) validateTrajectory(*r.trajectory, static_cast<size_t>(kMaxFrames));
}

void validateRequest(const GenerationRequest& request, const Generator& generator) {
    validateRequest(request, generator.limits());
    if (request.trajectory && !generator.hasControlNet())
        throw UnsupportedRequest("this model has no ControlNet, so a trajectory cannot be used");
}

}  // namespace come
