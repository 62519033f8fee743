#include "model/root_trajectory.hpp"

#include <stdexcept>

namespace come::model {

torch::Tensor rootPositionsFromFeatures(const torch::Tensor& features) {
    if (features.dim() != 3 || features.size(2) < 4 || features.size(1) < 1)
        throw std::invalid_argument("rootPositionsFromFeatures: expected (B, T, 263) features");
    const int64_t batch = features.size(0), frames = features.size(1);
    const auto zeros = torch::zeros({batch, 1}, features.options());
    const auto velocities = features.narrow(1, 0, frames - 1);
    // Yaw half-angle of each frame: the sum of the previous frames' angular velocities.
    const auto halfAngle = torch::cat({zeros, velocities.select(2, 0).cumsum(1)}, 1);
    // Frame t's step is the previous frame's local velocity rotated by the inverse of frame t's
    // yaw (a rotation by -2 * halfAngle about +Y).
    const auto theta = halfAngle.narrow(1, 1, frames - 1) * 2.0;
    const auto c = torch::cos(theta), s = torch::sin(theta);
    const auto vx = velocities.select(2, 1), vz = velocities.select(2, 2);
    const auto stepX = vx * c - vz * s;
    const auto stepZ = vx * s + vz * c;
    const auto x = torch::cat({zeros, stepX.cumsum(1)}, 1);
    const auto z = torch::cat({zeros, stepZ.cumsum(1)}, 1);
    return torch::stack({x, features.select(2, 3), z}, 2);
}

}  // namespace come::model
