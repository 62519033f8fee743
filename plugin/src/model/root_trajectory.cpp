#include "model/root_trajectory.hpp"

#include <stdexcept>
#include <string>

#include "come/skeleton/humanml3d.hpp"

namespace come::model {

namespace {

void checkFeatures(const torch::Tensor& features, const char* what) {
    if (features.dim() != 3 || features.size(2) < 4 || features.size(1) < 1)
        throw std::invalid_argument(std::string(what) + ": expected (B, T, 263) features");
}

}  // namespace

torch::Tensor rootYawFromFeatures(const torch::Tensor& features) {
    checkFeatures(features, "rootYawFromFeatures");
    const int64_t batch = features.size(0), frames = features.size(1);
    // Twice the half-angle HumanML3D integrates: the sum of the previous frames' angular
    // velocities.
    const auto halfAngle = torch::cat({torch::zeros({batch, 1}, features.options()),
                                       features.narrow(1, 0, frames - 1).select(2, 0).cumsum(1)},
                                      1);
    return halfAngle * 2.0;
}

torch::Tensor rootPositionsFromFeatures(const torch::Tensor& features) {
    checkFeatures(features, "rootPositionsFromFeatures");
    const int64_t batch = features.size(0), frames = features.size(1);
    const auto zeros = torch::zeros({batch, 1}, features.options());
    const auto velocities = features.narrow(1, 0, frames - 1);
    // Frame t's step is the previous frame's local velocity rotated by the inverse of frame t's
    // yaw.
    const auto theta = rootYawFromFeatures(features).narrow(1, 1, frames - 1);
    const auto c = torch::cos(theta), s = torch::sin(theta);
    const auto vx = velocities.select(2, 1), vz = velocities.select(2, 2);
    const auto stepX = vx * c - vz * s;
    const auto stepZ = vx * s + vz * c;
    const auto x = torch::cat({zeros, stepX.cumsum(1)}, 1);
    const auto z = torch::cat({zeros, stepZ.cumsum(1)}, 1);
    return torch::stack({x, features.select(2, 3), z}, 2);
}

torch::Tensor jointPositionsFromFeatures(const torch::Tensor& features) {
    checkFeatures(features, "jointPositionsFromFeatures");
    if (features.size(2) != kFeatureDim)
        throw std::invalid_argument("jointPositionsFromFeatures: expected (B, T, 263) features");
    const int64_t batch = features.size(0), frames = features.size(1);
    const auto root = rootPositionsFromFeatures(features);  // (B, T, 3)
    const auto theta = rootYawFromFeatures(features).unsqueeze(2);
    const auto c = torch::cos(theta), s = torch::sin(theta);
    const auto ric = features.narrow(2, columns::kJointPositions, 3 * (kNumJoints - 1))
                         .reshape({batch, frames, kNumJoints - 1, 3});
    const auto rx = ric.select(3, 0), ry = ric.select(3, 1), rz = ric.select(3, 2);
    // The same rotation the root's velocity steps get (qrot(qinv(yaw), .)), then the root's XZ.
    const auto x = rx * c - rz * s + root.select(2, 0).unsqueeze(2);
    const auto z = rx * s + rz * c + root.select(2, 2).unsqueeze(2);
    const auto joints = torch::stack({x, ry, z}, 3);
    return torch::cat({root.unsqueeze(2), joints}, 2);
}

}  // namespace come::model
