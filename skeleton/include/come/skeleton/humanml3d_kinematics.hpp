#pragma once
// HumanML3D's inverse and forward kinematics on the 22-joint chains (common/skeleton.py), with
// the reference's precision: quaternion arithmetic in float32, FK positions accumulated in
// float64. Used by featuresFromJoints and the uniform-skeleton retargeting.
#include <vector>

#include "come/skeleton/humanml3d.hpp"
#include "come/skeleton/quaternion.hpp"

namespace come::hml {

using Vec3f = Vec3<float>;
using Vec3d = Vec3<double>;
using Quatf = Quat<float>;

// Per frame, the facing direction HumanML3D derives from the hips and shoulders, keeping its
// operand order: across = (l_hip - r_hip) + (r_shoulder - l_shoulder), forward = Y x across.
// `smooth` applies its Gaussian filter (sigma 20 frames, edges repeated). Unit length, y = 0.
std::vector<Vec3d> facingDirections(const std::vector<Vec3f>& positions, int frames, bool smooth);

// inverse_kinematics_np: per frame 22 quaternions; [0] the root rotation taking the facing
// direction to +Z (the identity on frame 0, as in the reference), [j] joint j's rotation relative
// to the accumulated rotation of its chain, taking the raw offset direction to the bone direction.
// `positions` is frames x 22.
std::vector<Quatf> inverseKinematics(const std::vector<Vec3f>& positions, int frames,
                                     bool smoothForward);

// forward_kinematics_np: chain by chain from the root rotation, offsets rotated in float32 and
// accumulated in float64.
std::vector<Vec3d> forwardKinematics(const std::vector<Quatf>& rotations,
                                     const std::vector<Vec3f>& rootPositions, int frames,
                                     const SkeletonOffsets& offsets);

// A Gaussian filter along time (scipy's gaussian_filter1d, truncate 4, mode 'nearest').
std::vector<Vec3d> gaussianFilter(const std::vector<Vec3d>& values, double sigma);

}  // namespace come::hml
