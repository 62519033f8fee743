// HumanML3D's IK/FK, reproducing the reference's float32/float64 mix so that the features it
// derives match the published ones to rounding.
#include "come/skeleton/humanml3d_kinematics.hpp"

#include <algorithm>
#include <cmath>

namespace come::hml {
namespace {

constexpr int kLeftHipIdx = 1, kRightHipIdx = 2, kLeftShoulderIdx = 16, kRightShoulderIdx = 17;

Vec3f normalizedF(const Vec3f& v) {
    return v / std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z);
}

Vec3d normalizedD(const Vec3d& v) {
    return v / std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z);
}

}  // namespace

std::vector<Vec3d> gaussianFilter(const std::vector<Vec3d>& values, double sigma) {
    const int radius = static_cast<int>(4.0 * sigma + 0.5);
    std::vector<double> weights(static_cast<size_t>(radius) + 1);
    double total = 0;
    for (int x = -radius; x <= radius; ++x) total += std::exp(-0.5 / (sigma * sigma) * x * x);
    for (int x = 0; x <= radius; ++x) weights[x] = std::exp(-0.5 / (sigma * sigma) * x * x) / total;
    const int n = static_cast<int>(values.size());
    std::vector<Vec3d> out(values.size());
    auto at = [&](int i) -> const Vec3d& { return values[std::clamp(i, 0, n - 1)]; };
    for (int i = 0; i < n; ++i) {
        // Symmetric kernel, outermost taps first, as scipy's correlate1d sums them.
        Vec3d acc = at(i) * weights[0];
        for (int k = radius; k >= 1; --k) acc += (at(i - k) + at(i + k)) * weights[k];
        out[i] = acc;
    }
    return out;
}

std::vector<Vec3d> facingDirections(const std::vector<Vec3f>& positions, int frames, bool smooth) {
    std::vector<Vec3d> forward(frames);
    for (int t = 0; t < frames; ++t) {
        const Vec3f* p = positions.data() + static_cast<size_t>(t) * kNumJoints;
        // HumanML3D unpacks its face joints (r_hip, l_hip, ...) as (l_hip, r_hip, ...) here;
        // the published features depend on that order, so it is kept.
        const Vec3f across1 = p[kLeftHipIdx] - p[kRightHipIdx];
        const Vec3f across2 = p[kRightShoulderIdx] - p[kLeftShoulderIdx];
        const Vec3f across = normalizedF(across1 + across2);
        forward[t] = Vec3d(double(across.z), 0.0, -double(across.x));  // (0,1,0) x across
    }
    if (smooth) forward = gaussianFilter(forward, 20.0);
    for (auto& f : forward) f = normalizedD(f);
    return forward;
}

std::vector<Quatf> inverseKinematics(const std::vector<Vec3f>& positions, int frames,
                                     bool smoothForward) {
    const std::vector<Vec3d> forward = facingDirections(positions, frames, smoothForward);
    std::vector<Quatf> quats(static_cast<size_t>(frames) * kNumJoints, qIdentity<float>());
    const Vec3f plusZ(0.0f, 0.0f, 1.0f);
    for (int t = 0; t < frames; ++t) {
        const Vec3f* p = positions.data() + static_cast<size_t>(t) * kNumJoints;
        Quatf* q = quats.data() + static_cast<size_t>(t) * kNumJoints;
        const Vec3f f(static_cast<float>(forward[t].x), static_cast<float>(forward[t].y),
                      static_cast<float>(forward[t].z));
        // The reference pins frame 0's root rotation to the identity (its facing direction
        // is used only for the other frames).
        const Quatf root = t == 0 ? qIdentity<float>() : qbetween(f, plusZ);
        q[0] = root;
        for (const auto& chain : kKinematicChains) {
            Quatf r = root;
            for (size_t j = 0; j + 1 < chain.size(); ++j) {
                const int child = chain[j + 1];
                const Vec3f u = kRawOffsets[child];
                const Vec3f v = normalizedF(p[child] - p[chain[j]]);
                const Quatf local = qmul(qinv(r), qbetween(u, v));
                q[child] = local;
                r = qmul(r, local);
            }
        }
    }
    return quats;
}

std::vector<Vec3d> forwardKinematics(const std::vector<Quatf>& rotations,
                                     const std::vector<Vec3f>& rootPositions, int frames,
                                     const SkeletonOffsets& offsets) {
    std::vector<Vec3d> joints(static_cast<size_t>(frames) * kNumJoints, Vec3d(0.0));
    for (int t = 0; t < frames; ++t) {
        const Quatf* q = rotations.data() + static_cast<size_t>(t) * kNumJoints;
        Vec3d* out = joints.data() + static_cast<size_t>(t) * kNumJoints;
        out[0] = Vec3d(rootPositions[t]);
        for (const auto& chain : kKinematicChains) {
            Quatf r = q[0];
            for (size_t i = 1; i < chain.size(); ++i) {
                r = qmul(r, q[chain[i]]);
                out[chain[i]] = Vec3d(qrot(r, offsets[chain[i]])) + out[chain[i - 1]];
            }
        }
    }
    return joints;
}

}  // namespace come::hml
