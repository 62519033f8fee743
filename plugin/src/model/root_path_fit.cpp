#include "model/root_path_fit.hpp"

#include <stdexcept>

#include "come/skeleton/humanml3d.hpp"
#include "model/root_trajectory.hpp"

namespace come::model {

namespace {

void checkShapes(const torch::Tensor& pelvisOrFeatures, int64_t lastDim,
                 const torch::Tensor& frameMask, const torch::Tensor& target,
                 const torch::Tensor& constrained) {
    if (pelvisOrFeatures.dim() != 3 || pelvisOrFeatures.size(2) != lastDim)
        throw std::invalid_argument("fitRootPath: expected (B, T, " + std::to_string(lastDim) +
                                    ") input");
    const auto batch = pelvisOrFeatures.size(0), frames = pelvisOrFeatures.size(1);
    if (frameMask.sizes() != torch::IntArrayRef{batch, frames} ||
        constrained.sizes() != torch::IntArrayRef{batch, frames} ||
        target.sizes() != torch::IntArrayRef{batch, frames, 3})
        throw std::invalid_argument("fitRootPath: mask, target and constraints must be (B, T)");
}

// A 2-vector in the world XZ plane rotated into the local frame of a root whose yaw is `theta`
// (the inverse of the rotation rootPositionsFromFeatures applies to each velocity).
std::pair<torch::Tensor, torch::Tensor> toLocal(const torch::Tensor& x, const torch::Tensor& z,
                                                const torch::Tensor& theta) {
    const auto c = torch::cos(theta), s = torch::sin(theta);
    return {x * c + z * s, z * c - x * s};
}

}  // namespace

torch::Tensor rootPathOffsets(const torch::Tensor& pelvis, const torch::Tensor& frameMask,
                              const torch::Tensor& target, const torch::Tensor& constrained) {
    checkShapes(pelvis, 3, frameMask, target, constrained);
    const int64_t batch = pelvis.size(0), frames = pelvis.size(1);
    const auto p = pelvis.to(torch::kCPU, torch::kFloat).contiguous();
    const auto q = target.to(torch::kCPU, torch::kFloat).contiguous();
    const auto valid = frameMask.to(torch::kCPU, torch::kBool).contiguous();
    const auto fixed = constrained.to(torch::kCPU, torch::kBool).contiguous();
    auto offsets = torch::zeros({batch, frames, 3});
    auto pa = p.accessor<float, 3>(), qa = q.accessor<float, 3>(),
         oa = offsets.accessor<float, 3>();
    auto va = valid.accessor<bool, 2>(), fa = fixed.accessor<bool, 2>();
    for (int64_t b = 0; b < batch; ++b) {
        int64_t length = 0;
        while (length < frames && va[b][length]) ++length;
        // Anchors: frame 0 (at the origin, where it stays) and every later constrained frame.
        struct Anchor {
            int64_t frame;
            float x, z;
        };
        std::vector<Anchor> anchors{{0, 0.0f, 0.0f}};
        for (int64_t f = 1; f < length; ++f)
            if (fa[b][f])
                anchors.push_back({f, qa[b][f][0] - pa[b][f][0], qa[b][f][2] - pa[b][f][2]});
        if (anchors.size() == 1) continue;
        for (size_t k = 0; k + 1 < anchors.size(); ++k) {
            const Anchor &a = anchors[k], &n = anchors[k + 1];
            for (int64_t f = a.frame; f < n.frame; ++f) {
                const float w = float(f - a.frame) / float(n.frame - a.frame);
                oa[b][f][0] = a.x + w * (n.x - a.x);
                oa[b][f][2] = a.z + w * (n.z - a.z);
            }
        }
        for (int64_t f = anchors.back().frame; f < length; ++f) {
            oa[b][f][0] = anchors.back().x;
            oa[b][f][2] = anchors.back().z;
        }
    }
    return offsets.to(pelvis.device(), pelvis.scalar_type());
}

torch::Tensor fitRootPath(const torch::Tensor& features, const torch::Tensor& frameMask,
                          const torch::Tensor& target, const torch::Tensor& constrained) {
    checkShapes(features, kFeatureDim, frameMask, target, constrained);
    const int64_t frames = features.size(1);
    if (frames < 2) return features;
    namespace col = columns;
    const auto offsets =
        rootPathOffsets(rootPositionsFromFeatures(features), frameMask, target, constrained);
    // Per-frame change of the offset, only between two frames of the clip.
    const auto mask = frameMask.to(features.device(), torch::kBool);
    const auto pair = (mask.narrow(1, 0, frames - 1) & mask.narrow(1, 1, frames - 1))
                          .unsqueeze(2)
                          .to(features.scalar_type());
    const auto step = (offsets.narrow(1, 1, frames - 1) - offsets.narrow(1, 0, frames - 1)) * pair;
    const auto zeros = torch::zeros({features.size(0), 1, 3}, features.options());
    const auto delta = torch::cat({step, zeros}, 1);  // frame t: offset(t + 1) - offset(t)
    const auto theta = rootYawFromFeatures(features);
    const auto thetaNext =
        torch::cat({theta.narrow(1, 1, frames - 1), theta.narrow(1, frames - 1, 1)}, 1);
    const auto dx = delta.select(2, 0), dz = delta.select(2, 2);

    auto out = features.clone();
    // Root: the velocity stored at frame t moves the pelvis from t to t + 1 in frame t + 1's
    // heading.
    const auto [rootX, rootZ] = toLocal(dx, dz, thetaNext);
    out.select(2, col::kRootLinearVelocity) += rootX;
    out.select(2, col::kRootLinearVelocity + 1) += rootZ;
    // Every joint moves with the root: the joint velocities, in frame t's heading (the
    // rotation-invariant positions are relative to the root and do not change).
    const auto [jointX, jointZ] = toLocal(dx, dz, theta);
    for (int j = 0; j < kNumJoints; ++j) {
        const int v = col::kJointVelocities + 3 * j;
        out.select(2, v) += jointX;
        out.select(2, v + 2) += jointZ;
    }
    return out;
}

}  // namespace come::model
