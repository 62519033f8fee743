#pragma once
// The project's built-in skeletons and its default character:
// - the SMPL 22-joint skeleton with HumanML3D's target bone lengths, in a T-pose (bone i is
//   HumanML3D joint i, named like SMPL's joints: Pelvis, L_Hip, ...), metres;
// - the Bandai Namco rig (joint_Root > Hips > Spine > Chest ...), its bone lengths derived from
//   the dataset's BVH header, in a T-pose, centimetres as in the dataset;
// - the mannequin: a low-poly skinned humanoid (a box per bone) on the SMPL skeleton.
#include <string_view>

#include "come/skeleton/character.hpp"

namespace come {

std::string_view smplBoneName(int joint);  // "Pelvis", "L_Hip", ... for HumanML3D joint order
Skeleton smplSkeleton();
Skeleton bandaiSkeleton();
Character makeMannequin();

}  // namespace come
