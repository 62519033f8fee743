#pragma once
// Conversions between global joint positions and HumanML3D's 263-dim features
// (motion_representation.ipynb: process_file, recover_from_ric, recover_from_rot).
#include <array>
#include <vector>

#include <glm/gtc/quaternion.hpp>

#include "come/skeleton/humanml3d.hpp"
#include "come/skeleton/target_skeleton.hpp"

namespace come {

// HumanML3D's recover_from_ric: root yaw from the integrated angular velocity, root position
// from the rotated linear velocities and the root height, then the rotation-invariant joint
// positions rotated back by the root yaw and offset by the root XZ.
JointClip jointsFromFeatures(const FeatureClip& features);

// HumanML3D's recover_from_rot: root as above, the 21 joints' 6D rotations, then forward
// kinematics on `offsets` (default: the target skeleton).
JointClip jointsFromRotations(const FeatureClip& features,
                              const SkeletonOffsets& offsets = humanml3dTargetOffsets());

// Per frame: [0] the root yaw quaternion (recovered as above), [1..21] the joints' rotations
// from their 6D columns, exactly as HumanML3D's forward kinematics uses them (the rotation
// of joint j is the parent-chain rotation applied to the bone from j to its child).
std::vector<std::array<glm::quat, kNumJoints>> localRotationsFromFeatures(
    const FeatureClip& features);

// Root yaw quaternion and root position per frame, as recover_root_rot_pos.
void recoverRoot(const FeatureClip& features, std::vector<glm::quat>& rootRotation,
                 std::vector<glm::vec3>& rootPosition);

struct JointsToFeaturesOptions {
    float footContactThreshold = 0.002f;             // squared velocity, HumanML3D's feet_thre
    const SkeletonOffsets* targetOffsets = nullptr;  // nullptr = humanml3dTargetOffsets()
};

// HumanML3D's process_file: uniform skeleton (IK then FK on the target offsets), put on the
// floor, root XZ at the origin, face +Z, foot contacts, 6D rotations, local velocities.
// Returns frames - 1 rows (the last frame only provides velocities). Needs >= 2 frames.
FeatureClip featuresFromJoints(const JointClip& joints,
                               const JointsToFeaturesOptions& options = {});

// HumanML3D's uniform_skeleton alone: IK on the clip, FK on `target` with the clip's root
// trajectory scaled by the leg-length ratio.
JointClip uniformSkeleton(const JointClip& joints, const SkeletonOffsets& target);

}  // namespace come
