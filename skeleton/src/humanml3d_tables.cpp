// HumanML3D's skeleton tables (paramUtil.py: t2m_kinematic_chain, t2m_raw_offsets).
#include "come/skeleton/humanml3d.hpp"

namespace come {

const std::array<std::vector<int>, 5> kKinematicChains = {{
    {0, 2, 5, 8, 11}, {0, 1, 4, 7, 10}, {0, 3, 6, 9, 12, 15}, {9, 14, 17, 19, 21}, {9, 13, 16, 18, 20}}};

const std::array<int, kNumJoints> kJointParents = {
    -1, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19};

const std::array<glm::vec3, kNumJoints> kRawOffsets = {{
    {0, 0, 0}, {1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, -1, 0}, {0, 1, 0}, {0, -1, 0},
    {0, -1, 0}, {0, 1, 0}, {0, 0, 1}, {0, 0, 1}, {0, 1, 0}, {1, 0, 0}, {-1, 0, 0}, {0, 0, 1},
    {0, -1, 0}, {0, -1, 0}, {0, -1, 0}, {0, -1, 0}, {0, -1, 0}, {0, -1, 0}}};

const std::array<int, kNumJoints> kMirrorJoint = {
    0, 2, 1, 3, 5, 4, 6, 8, 7, 9, 11, 10, 12, 14, 13, 15, 17, 16, 19, 18, 21, 20};

std::string_view jointName(int joint) {
    static constexpr std::string_view names[kNumJoints] = {
        "pelvis", "l_hip", "r_hip", "spine1", "l_knee", "r_knee", "spine2", "l_ankle",
        "r_ankle", "spine3", "l_foot", "r_foot", "neck", "l_collar", "r_collar", "head",
        "l_shoulder", "r_shoulder", "l_elbow", "r_elbow", "l_wrist", "r_wrist"};
    if (joint < 0 || joint >= kNumJoints) return "invalid";
    return names[joint];
}

}  // namespace come
