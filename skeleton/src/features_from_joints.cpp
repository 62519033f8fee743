// HumanML3D's process_file: global joint positions -> 263-dim features. The steps and their
// precision follow the reference (motion_representation.ipynb), see humanml3d_kinematics.hpp.
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "come/skeleton/features.hpp"
#include "come/skeleton/humanml3d_kinematics.hpp"

namespace come {
namespace {

using hml::Quatf;
using hml::Vec3d;
using hml::Vec3f;

constexpr int kLowerLegA = 5, kLowerLegB = 8;  // HumanML3D's l_idx1, l_idx2 (leg length)
constexpr int kFeetLeft[2] = {kLeftAnkle, kLeftFoot};
constexpr int kFeetRight[2] = {kRightAnkle, kRightFoot};

double legLength(const SkeletonOffsets& o) {
    auto maxAbs = [](const glm::vec3& v) {
        return double(std::max({std::fabs(v.x), std::fabs(v.y), std::fabs(v.z)}));
    };
    return maxAbs(o[kLowerLegA]) + maxAbs(o[kLowerLegB]);
}

// The reference divides float64 leg lengths (its target offsets are float64 at that point) and
// NumPy then multiplies the float32 positions by the ratio rounded to float32; a ratio within
// half an ulp of 1 therefore leaves the positions untouched, which the published root heights
// show bit for bit.
float legScale(const JointClip& joints, const SkeletonOffsets& target) {
    return static_cast<float>(legLength(target) / legLength(offsetsFromJoints(joints, 0)));
}

std::vector<Vec3f> flatten(const JointClip& clip) {
    return std::vector<Vec3f>(clip.positions.begin(), clip.positions.end());
}

void validate(const JointClip& joints, int minFrames) {
    if (joints.frames < minFrames)
        throw std::runtime_error("featuresFromJoints: needs at least " + std::to_string(minFrames) +
                                 " frames, got " + std::to_string(joints.frames));
    if (joints.positions.size() != static_cast<size_t>(joints.frames) * kNumJoints)
        throw std::runtime_error("featuresFromJoints: joint clip size does not match its frames");
    for (size_t i = 0; i < joints.positions.size(); ++i) {
        const glm::vec3& p = joints.positions[i];
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
            throw std::runtime_error("featuresFromJoints: non-finite position at frame " +
                                     std::to_string(i / kNumJoints) + ", joint " +
                                     std::to_string(i % kNumJoints));
    }
}

// uniform_skeleton in float64 (the reference's FK output): IK on the clip, FK on `target` with
// the root trajectory scaled by the ratio of the lower-leg lengths.
std::vector<Vec3d> uniformSkeletonD(const JointClip& joints, const SkeletonOffsets& target) {
    const int frames = joints.frames;
    const std::vector<Vec3f> src = flatten(joints);
    const float scale = legScale(joints, target);
    if (!std::isfinite(scale) || scale <= 0)
        throw std::runtime_error("uniformSkeleton: the first frame has zero-length legs");
    std::vector<Vec3f> root(frames);
    for (int t = 0; t < frames; ++t) root[t] = src[static_cast<size_t>(t) * kNumJoints] * scale;
    return hml::forwardKinematics(hml::inverseKinematics(src, frames, false), root, frames, target);
}

}  // namespace

JointClip uniformSkeleton(const JointClip& joints, const SkeletonOffsets& target) {
    validate(joints, 1);
    const std::vector<Vec3d> out = uniformSkeletonD(joints, target);
    JointClip result(joints.frames);
    for (size_t i = 0; i < out.size(); ++i) result.positions[i] = glm::vec3(out[i]);
    return result;
}

FeatureClip featuresFromJoints(const JointClip& joints, const JointsToFeaturesOptions& options) {
    validate(joints, 2);
    const SkeletonOffsets& target =
        options.targetOffsets ? *options.targetOffsets : humanml3dTargetOffsets();
    const int frames = joints.frames;
    const size_t count = static_cast<size_t>(frames) * kNumJoints;
    auto idx = [](int t, int j) { return static_cast<size_t>(t) * kNumJoints + j; };

    std::vector<Vec3d> pos = uniformSkeletonD(joints, target);

    // Put on the floor, root XZ of the first frame at the origin.
    double floor = std::numeric_limits<double>::infinity();
    for (const Vec3d& v : pos) floor = std::min(floor, v.y);
    for (Vec3d& v : pos) v.y -= floor;
    std::array<Vec3d, kNumJoints> first;
    std::copy(pos.begin(), pos.begin() + kNumJoints, first.begin());
    const Vec3d originXZ(first[0].x, 0.0, first[0].z);
    for (Vec3d& v : pos) v -= originXZ;

    // Face +Z initially (this step uses the proper right - left order).
    Vec3d across =
        (first[kRightHip] - first[kLeftHip]) + (first[kRightShoulder] - first[kLeftShoulder]);
    across /= std::sqrt(across.x * across.x + across.y * across.y + across.z * across.z);
    Vec3d forwardInit(across.z, 0.0, -across.x);
    forwardInit /= std::sqrt(forwardInit.x * forwardInit.x + forwardInit.z * forwardInit.z);
    const Quatf faceZ = qbetween(Vec3f(forwardInit), Vec3f(0.0f, 0.0f, 1.0f));
    std::vector<Vec3f> global(count);
    for (size_t i = 0; i < count; ++i) global[i] = qrot(faceZ, Vec3f(pos[i]));

    // Foot contacts: squared frame-to-frame displacement below the threshold.
    const float threshold = options.footContactThreshold;
    auto contact = [&](int t, int j) {
        const Vec3f d = global[idx(t + 1, j)] - global[idx(t, j)];
        const float x = d.x * d.x, y = d.y * d.y, z = d.z * d.z;
        return (x + y + z) < threshold ? 1.0f : 0.0f;
    };

    // Rotations from IK with the smoothed facing direction; its root is the motion's heading.
    const std::vector<Quatf> quats = hml::inverseKinematics(global, frames, true);
    std::vector<Quatf> heading(frames);
    for (int t = 0; t < frames; ++t) heading[t] = quats[idx(t, 0)];

    FeatureClip out(frames - 1);
    for (int t = 0; t + 1 < frames; ++t) {
        float* row = out.frame(t);
        const Vec3f velocity = qrot(heading[t + 1], global[idx(t + 1, 0)] - global[idx(t, 0)]);
        const Quatf turn = qmul(heading[t + 1], qinv(heading[t]));
        row[columns::kRootAngularVelocity] = std::asin(turn.y);
        row[columns::kRootLinearVelocity] = velocity.x;
        row[columns::kRootLinearVelocity + 1] = velocity.z;

        // Rotation-invariant positions: root XZ removed, rotated into the heading frame.
        const Vec3f rootXZ(global[idx(t, 0)].x, 0.0f, global[idx(t, 0)].z);
        row[columns::kRootHeight] = qrot(heading[t], global[idx(t, 0)] - rootXZ).y;
        for (int j = 1; j < kNumJoints; ++j) {
            const Vec3f ric = qrot(heading[t], global[idx(t, j)] - rootXZ);
            float* dst = row + columns::kJointPositions + 3 * (j - 1);
            dst[0] = ric.x;
            dst[1] = ric.y;
            dst[2] = ric.z;
            quatToCont6d(quats[idx(t, j)], row + columns::kJointRotations + 6 * (j - 1));
        }
        for (int j = 0; j < kNumJoints; ++j) {
            const Vec3f v = qrot(heading[t], global[idx(t + 1, j)] - global[idx(t, j)]);
            float* dst = row + columns::kJointVelocities + 3 * j;
            dst[0] = v.x;
            dst[1] = v.y;
            dst[2] = v.z;
        }
        row[columns::kFootContacts + 0] = contact(t, kFeetLeft[0]);
        row[columns::kFootContacts + 1] = contact(t, kFeetLeft[1]);
        row[columns::kFootContacts + 2] = contact(t, kFeetRight[0]);
        row[columns::kFootContacts + 3] = contact(t, kFeetRight[1]);
    }
    for (size_t i = 0; i < out.values.size(); ++i)
        if (!std::isfinite(out.values[i]))
            throw std::runtime_error(
                "featuresFromJoints: degenerate pose (zero-length bone or no facing direction) "
                "near frame " +
                std::to_string(i / kFeatureDim));
    return out;
}

}  // namespace come
