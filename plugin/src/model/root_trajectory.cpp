#include "model/root_trajectory.hpp"

#include <stdexcept>
#include <string>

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

}  // namespace come::model
