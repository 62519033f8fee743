#include "train/path_warp.hpp"

#include <cmath>

#include "come/skeleton/humanml3d.hpp"
#include "come/skeleton/json_fields.hpp"
#include "model/root_trajectory.hpp"

namespace come::train {

using nlohmann::json;

namespace {

constexpr double kPi = 3.14159265358979323846;

double uniform(torch::Generator& g, double lo, double hi) {
    return lo + (hi - lo) * torch::rand({1}, g).item<double>();
}

// Per frame and joint, the displacement to the next frame in frame t's root frame (B, T-1, 22,
// 3): what the features' local velocities hold.
torch::Tensor localSteps(const torch::Tensor& features) {
    const int64_t frames = features.size(1);
    const torch::Tensor joints = model::jointPositionsFromFeatures(features);
    const torch::Tensor step = joints.narrow(1, 1, frames - 1) - joints.narrow(1, 0, frames - 1);
    const torch::Tensor theta =
        model::rootYawFromFeatures(features).narrow(1, 0, frames - 1).unsqueeze(2);
    const torch::Tensor c = torch::cos(theta), s = torch::sin(theta);
    const torch::Tensor gx = step.select(3, 0), gz = step.select(3, 2);
    // The inverse of the rotation jointPositionsFromFeatures applies to the local positions.
    return torch::stack({gx * c + gz * s, step.select(3, 1), -gx * s + gz * c}, 3);
}

}  // namespace

json PathWarpConfig::toJson() const {
    return {{"probability", probability}, {"max_rate", maxRate}, {"max_turn", maxTurn}};
}

PathWarpConfig PathWarpConfig::fromJson(const json& j, const std::string& source) {
    const std::string where = source + ": path_warp";
    if (!j.is_object()) json_fields::fail(where, "", "must be a JSON object");
    json_fields::checkKeys(j, {"probability", "max_rate", "max_turn"}, where, "");
    PathWarpConfig c;
    const auto number = [&](const char* key, double fallback, double lo, double hi) {
        return json_fields::optionalNumberIn(j, key, fallback, lo, hi, where);
    };
    c.probability = number("probability", c.probability, 0.0, 1.0);
    c.maxRate = number("max_rate", c.maxRate, 0.0, 2.0 * kPi);
    c.maxTurn = number("max_turn", c.maxTurn, 0.0, kPi);
    return c;
}

torch::Tensor drawYawRates(const PathWarpConfig& config, int length, int64_t maxFrames, double fps,
                           torch::Generator& g) {
    torch::Tensor rates = torch::zeros({maxFrames});
    if (!config.enabled() || length < 2 || uniform(g, 0.0, 1.0) >= config.probability) return rates;
    const double maxPerFrame = config.maxRate / fps;
    const double sign = uniform(g, 0.0, 1.0) < 0.5 ? -1.0 : 1.0;
    auto r = rates.accessor<float, 1>();
    const int kind = int(uniform(g, 0.0, 3.0));
    if (kind == 0) {  // an arc: one rate throughout
        const double rate = sign * uniform(g, 0.25, 1.0) * maxPerFrame;
        for (int t = 0; t < length; ++t) r[t] = float(rate);
    } else if (kind == 1) {  // a turn onto a new heading over 0.5 to 1.5 s, anywhere
        const int span = std::min(length, int(std::lround(uniform(g, 0.5, 1.5) * fps)));
        const int start = int(uniform(g, 0.0, double(length - span + 1)));
        const double angle = sign * uniform(g, 0.25, 1.0) * config.maxTurn;
        for (int k = 0; k < span; ++k) {  // a raised cosine: the turn starts and ends gently
            const double w = 1.0 - std::cos(2.0 * kPi * (k + 0.5) / span);
            r[start + k] = float(angle * w / span);
        }
    } else {  // a weave: the rate swings with a period of 2 to 5 s
        const double amplitude = sign * uniform(g, 0.4, 1.0) * maxPerFrame;
        const double period = uniform(g, 2.0, 5.0) * fps, phase = uniform(g, 0.0, 2.0 * kPi);
        for (int t = 0; t < length; ++t)
            r[t] = float(amplitude * std::sin(2.0 * kPi * t / period + phase));
    }
    return rates;
}

torch::Tensor warpRootYaw(const torch::Tensor& features, const torch::Tensor& yawRates) {
    if (features.dim() != 3 || features.size(2) != kFeatureDim)
        throw std::invalid_argument("warpRootYaw: expected (B, T, 263) features");
    if (yawRates.sizes() != features.sizes().slice(0, 2))
        throw std::invalid_argument("warpRootYaw: yaw rates must be (B, T) like the clips");
    torch::Tensor warped = features.clone();
    // The column holds half the yaw step (model/root_trajectory).
    warped.select(2, columns::kRootAngularVelocity) += 0.5 * yawRates.to(features.dtype());
    if (features.size(1) < 2) return warped;
    const int64_t frames = features.size(1), batch = features.size(0);
    torch::Tensor change = localSteps(warped) - localSteps(features);  // (B, T-1, 22, 3)
    // The last frame has no next one: it takes the change of the frame before.
    change = torch::cat({change, change.narrow(1, frames - 2, 1)}, 1);
    warped.narrow(2, columns::kJointVelocities, 3 * kNumJoints) +=
        change.reshape({batch, frames, 3 * kNumJoints});
    return warped;
}

}  // namespace come::train
