#pragma once
// Which bone of a character plays each of HumanML3D's 22 joints. Found automatically from
// common namings (SMPL "L_Hip"/"left_hip", Mixamo "mixamorig:LeftUpLeg", Unreal "thigh_l",
// Bandai "UpperLeg_L", "Bip01 L Thigh", ...) plus the hierarchy (the spine bones between pelvis
// and neck are spread over spine1..3), or given as JSON.
#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "come/skeleton/character.hpp"
#include "come/skeleton/humanml3d.hpp"

namespace come {

struct JointMap {
    std::array<int, kNumJoints> bone;  // bone index per HumanML3D joint, -1 when unmapped
    JointMap() { bone.fill(-1); }
};

// Joints a map may leave out: spine1/spine2/spine3 (at least one of them must be mapped),
// the toes, the collars, and one of neck/head.
bool isOptionalJoint(int joint);

// Best-effort map from the bone names (never throws; unmatched joints stay -1).
JointMap guessJointMap(const Skeleton& skeleton);
// The automatic map: from the names where that map is valid, else from the skeleton's shape
// (topologyJointMap, for rigs named "torso_joint_1", "arm_joint_L_2", ...) where that one is,
// else the names' partial map (never throws).
JointMap proposedJointMap(const Skeleton& skeleton);
// proposedJointMap, then validateJointMap: throws naming the joints it could not find.
JointMap autoJointMap(const Skeleton& skeleton, const std::string& what);

// The side a bone's name marks ("LeftArm", "thigh_l", "Hand.R", "Bip01 L Thigh").
enum class BoneSide { kNone, kLeft, kRight };
BoneSide boneSideFromName(std::string_view name);

// The map as the JSON jointMapFromJson reads ({"pelvis": "Hips", ..., "l_foot": null}), so that
// a user can save the proposed map, correct a bone and pass it back.
std::string jointMapToJson(const JointMap& map, const Skeleton& skeleton);

// A JSON object {"pelvis": "Hips", "l_hip": "LeftUpLeg", ..., "spine2": null} keyed by
// HumanML3D joint names (jointName()); entries override the automatic map, null unmaps.
// Unknown keys, non-string values, unknown bones, bones used twice and a result that fails
// validateJointMap are errors naming `what` and the key.
JointMap jointMapFromJson(std::string_view json, const Skeleton& skeleton, const std::string& what);
JointMap readJointMap(const std::string& path, const Skeleton& skeleton);

// Required joints present, no bone used twice, and the hierarchy agrees (each mapped joint's
// bone descends from its nearest mapped HumanML3D ancestor's bone; left and right differ).
void validateJointMap(const JointMap& map, const Skeleton& skeleton, const std::string& what);

// The spine bones between the pelvis and the chest (bottom first) spread over spine1..spine3:
// three or more give the first, middle and last; two give spine1 and spine3; one gives spine3.
void spreadSpine(const std::vector<int>& chain, JointMap& map);

// Nearest mapped ancestor joint in HumanML3D's tree (-1 for none).
int mappedParentJoint(const JointMap& map, int joint);

}  // namespace come
