#pragma once
// The joint map of a rig whose bone names say nothing the name rules know ("torso_joint_1",
// "arm_joint_L_2", "Bone.017"): found from the skeleton's shape alone. The pelvis is the
// shallowest bone with three limb chains below it (two legs and the spine); the chest is where
// the spine splits into the arms and the head; each limb chain follows its longest branch; the
// knee and elbow are the chain bones nearest the middle of their limb, the ankle the first leg
// bone near the floor. Left and right come from side markers in the names (L/R, Left/Right,
// "_l", ".L") where both chains carry one, else from the rest pose: the character faces where
// its toes point and its left is up x forward (HumanML3D's +x).
#include "come/skeleton/character.hpp"
#include "come/skeleton/joint_map.hpp"

namespace come {

// Best effort (never throws; joints it cannot place stay -1): validateJointMap judges the result.
JointMap topologyJointMap(const Skeleton& skeleton);

}  // namespace come
