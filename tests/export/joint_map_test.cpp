// Automatic joint maps for common rig namings, and JSON maps with their errors.
#include <gtest/gtest.h>

#include "come/skeleton/joint_map.hpp"
#include "come/skeleton/mannequin.hpp"
#include "support/expect_error.hpp"
#include "test_rigs.hpp"

namespace come {
namespace {

// A skeleton from (name, parent name) pairs; positions do not matter for naming.
Skeleton named(const std::vector<std::pair<std::string, std::string>>& bones) {
    Skeleton s;
    for (const auto& [name, parent] : bones) {
        Bone b;
        b.name = name;
        b.parent = parent.empty() ? -1 : s.find(parent);
        b.translation = glm::vec3(0, 0.1f, 0);
        s.bones.push_back(b);
    }
    return s;
}

std::string mapped(const Skeleton& s, const JointMap& m, int joint) {
    return m.bone[joint] < 0 ? "-" : s.bones[m.bone[joint]].name;
}

TEST(JointMap, Smpl) {
    const Skeleton s = smplSkeleton();
    const JointMap m = autoJointMap(s, "smpl");
    for (int j = 0; j < kNumJoints; ++j) EXPECT_EQ(m.bone[j], j) << jointName(j);
}

TEST(JointMap, SmplLowercaseAndPrefixed) {
    const Skeleton s = named({{"m_avg_root", ""},
                              {"m_avg_Pelvis", "m_avg_root"},
                              {"left_hip", "m_avg_Pelvis"},
                              {"right_hip", "m_avg_Pelvis"},
                              {"spine1", "m_avg_Pelvis"},
                              {"left_knee", "left_hip"},
                              {"right_knee", "right_hip"},
                              {"spine2", "spine1"},
                              {"left_ankle", "left_knee"},
                              {"right_ankle", "right_knee"},
                              {"spine3", "spine2"},
                              {"left_foot", "left_ankle"},
                              {"right_foot", "right_ankle"},
                              {"neck", "spine3"},
                              {"left_collar", "spine3"},
                              {"right_collar", "spine3"},
                              {"head", "neck"},
                              {"left_shoulder", "left_collar"},
                              {"right_shoulder", "right_collar"},
                              {"left_elbow", "left_shoulder"},
                              {"right_elbow", "right_shoulder"},
                              {"left_wrist", "left_elbow"},
                              {"right_wrist", "right_elbow"}});
    const JointMap m = autoJointMap(s, "smpl lowercase");
    EXPECT_EQ(mapped(s, m, kPelvis), "m_avg_Pelvis");
    EXPECT_EQ(mapped(s, m, kLeftFoot), "left_foot");
    EXPECT_EQ(mapped(s, m, kLeftAnkle), "left_ankle");
    EXPECT_EQ(mapped(s, m, kLeftCollar), "left_collar");
    EXPECT_EQ(mapped(s, m, kLeftShoulder), "left_shoulder");
    EXPECT_EQ(mapped(s, m, kSpine2), "spine2");
}

TEST(JointMap, Mixamo) {
    const Skeleton s = test::mixamoNamedSkeleton();
    const JointMap m = autoJointMap(s, "mixamo");
    EXPECT_EQ(mapped(s, m, kPelvis), "mixamorig:Hips");
    EXPECT_EQ(mapped(s, m, kLeftHip), "mixamorig:LeftUpLeg");
    EXPECT_EQ(mapped(s, m, kLeftKnee), "mixamorig:LeftLeg");
    EXPECT_EQ(mapped(s, m, kLeftAnkle), "mixamorig:LeftFoot");
    EXPECT_EQ(mapped(s, m, kLeftFoot), "mixamorig:LeftToeBase");
    EXPECT_EQ(mapped(s, m, kSpine1), "mixamorig:Spine");
    EXPECT_EQ(mapped(s, m, kSpine2), "mixamorig:Spine1");
    EXPECT_EQ(mapped(s, m, kSpine3), "mixamorig:Spine2");
    EXPECT_EQ(mapped(s, m, kLeftCollar), "mixamorig:LeftShoulder");
    EXPECT_EQ(mapped(s, m, kLeftShoulder), "mixamorig:LeftArm");
    EXPECT_EQ(mapped(s, m, kRightElbow), "mixamorig:RightForeArm");
    EXPECT_EQ(mapped(s, m, kRightWrist), "mixamorig:RightHand");
    EXPECT_EQ(mapped(s, m, kHead), "mixamorig:Head");
}

TEST(JointMap, UnrealMannequin) {
    const Skeleton s = named({{"root", ""},
                              {"pelvis", "root"},
                              {"spine_01", "pelvis"},
                              {"spine_02", "spine_01"},
                              {"spine_03", "spine_02"},
                              {"spine_04", "spine_03"},
                              {"spine_05", "spine_04"},
                              {"neck_01", "spine_05"},
                              {"neck_02", "neck_01"},
                              {"head", "neck_02"},
                              {"clavicle_l", "spine_05"},
                              {"upperarm_l", "clavicle_l"},
                              {"upperarm_twist_01_l", "upperarm_l"},
                              {"lowerarm_l", "upperarm_l"},
                              {"hand_l", "lowerarm_l"},
                              {"index_01_l", "hand_l"},
                              {"clavicle_r", "spine_05"},
                              {"upperarm_r", "clavicle_r"},
                              {"lowerarm_r", "upperarm_r"},
                              {"hand_r", "lowerarm_r"},
                              {"thigh_l", "pelvis"},
                              {"thigh_twist_01_l", "thigh_l"},
                              {"calf_l", "thigh_l"},
                              {"foot_l", "calf_l"},
                              {"ball_l", "foot_l"},
                              {"thigh_r", "pelvis"},
                              {"calf_r", "thigh_r"},
                              {"foot_r", "calf_r"},
                              {"ball_r", "foot_r"}});
    const JointMap m = autoJointMap(s, "unreal");
    EXPECT_EQ(mapped(s, m, kPelvis), "pelvis");
    EXPECT_EQ(mapped(s, m, kLeftHip), "thigh_l");
    EXPECT_EQ(mapped(s, m, kLeftKnee), "calf_l");
    EXPECT_EQ(mapped(s, m, kLeftAnkle), "foot_l");
    EXPECT_EQ(mapped(s, m, kLeftFoot), "ball_l");
    EXPECT_EQ(mapped(s, m, kSpine1), "spine_01");
    EXPECT_EQ(mapped(s, m, kSpine2), "spine_03");
    EXPECT_EQ(mapped(s, m, kSpine3), "spine_05");
    EXPECT_EQ(mapped(s, m, kNeck), "neck_01");
    EXPECT_EQ(mapped(s, m, kLeftCollar), "clavicle_l");
    EXPECT_EQ(mapped(s, m, kLeftShoulder), "upperarm_l");
    EXPECT_EQ(mapped(s, m, kLeftElbow), "lowerarm_l");
    EXPECT_EQ(mapped(s, m, kRightWrist), "hand_r");
}

TEST(JointMap, BandaiWithTwoSpineBones) {
    const Skeleton s = bandaiSkeleton();
    const JointMap m = autoJointMap(s, "bandai");
    EXPECT_EQ(mapped(s, m, kPelvis), "Hips");
    EXPECT_EQ(mapped(s, m, kSpine1), "Spine");
    EXPECT_EQ(m.bone[kSpine2], -1);  // optional, the rig has fewer spine bones
    EXPECT_EQ(mapped(s, m, kSpine3), "Chest");
    EXPECT_EQ(mapped(s, m, kLeftCollar), "Shoulder_L");
    EXPECT_EQ(mapped(s, m, kLeftShoulder), "UpperArm_L");
    EXPECT_EQ(mapped(s, m, kLeftElbow), "LowerArm_L");
    EXPECT_EQ(mapped(s, m, kLeftWrist), "Hand_L");
    EXPECT_EQ(mapped(s, m, kLeftHip), "UpperLeg_L");
    EXPECT_EQ(mapped(s, m, kLeftKnee), "LowerLeg_L");
    EXPECT_EQ(mapped(s, m, kLeftAnkle), "Foot_L");
    EXPECT_EQ(mapped(s, m, kLeftFoot), "Toes_L");
    EXPECT_EQ(mapped(s, m, kRightFoot), "Toes_R");
}

TEST(JointMap, Biped) {
    const Skeleton s = named({{"Bip01", ""},
                              {"Bip01 Pelvis", "Bip01"},
                              {"Bip01 Spine", "Bip01 Pelvis"},
                              {"Bip01 Spine1", "Bip01 Spine"},
                              {"Bip01 Neck", "Bip01 Spine1"},
                              {"Bip01 Head", "Bip01 Neck"},
                              {"Bip01 L Clavicle", "Bip01 Neck"},
                              {"Bip01 L UpperArm", "Bip01 L Clavicle"},
                              {"Bip01 L Forearm", "Bip01 L UpperArm"},
                              {"Bip01 L Hand", "Bip01 L Forearm"},
                              {"Bip01 R Clavicle", "Bip01 Neck"},
                              {"Bip01 R UpperArm", "Bip01 R Clavicle"},
                              {"Bip01 R Forearm", "Bip01 R UpperArm"},
                              {"Bip01 R Hand", "Bip01 R Forearm"},
                              {"Bip01 L Thigh", "Bip01 Pelvis"},
                              {"Bip01 L Calf", "Bip01 L Thigh"},
                              {"Bip01 L Foot", "Bip01 L Calf"},
                              {"Bip01 L Toe0", "Bip01 L Foot"},
                              {"Bip01 R Thigh", "Bip01 Pelvis"},
                              {"Bip01 R Calf", "Bip01 R Thigh"},
                              {"Bip01 R Foot", "Bip01 R Calf"}});
    const JointMap m = autoJointMap(s, "biped");
    EXPECT_EQ(mapped(s, m, kLeftHip), "Bip01 L Thigh");
    EXPECT_EQ(mapped(s, m, kLeftFoot), "Bip01 L Toe0");
    EXPECT_EQ(m.bone[kRightFoot], -1);
    EXPECT_EQ(mapped(s, m, kRightElbow), "Bip01 R Forearm");
    // Biped's clavicles hang off the neck: the spine's top is the deepest common ancestor.
    EXPECT_EQ(mapped(s, m, kSpine3), "Bip01 Spine1");
}

TEST(JointMap, UnknownNamesNeedAMap) {
    const Skeleton s = named({{"a", ""}, {"b", "a"}, {"c", "b"}});
    try {
        autoJointMap(s, "odd.glb");
        FAIL() << "expected an error";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("odd.glb"), std::string::npos);
        EXPECT_NE(std::string(e.what()).find("l_hip"), std::string::npos);
    }
}

TEST(JointMap, JsonOverridesAndUnmaps) {
    const Skeleton s = bandaiSkeleton();
    const JointMap m = jointMapFromJson(R"({"l_foot": null, "spine1": "Spine"})", s, "map.json");
    EXPECT_EQ(m.bone[kLeftFoot], -1);
    EXPECT_EQ(mapped(s, m, kSpine1), "Spine");
    EXPECT_EQ(mapped(s, m, kRightFoot), "Toes_R");
}

TEST(JointMap, JsonFromScratch) {
    const Skeleton s = named({{"a", ""}, {"b", "a"}, {"c", "b"}});
    // Every required joint must be covered; a three-bone rig cannot be.
    test::expectThrowNaming(
        [&] { jointMapFromJson(R"({"pelvis": "a", "l_hip": "b"})", s, "map.json"); }, "map.json");
}

void expectJsonError(const std::string& text, const std::string& needle) {
    const Skeleton s = bandaiSkeleton();
    try {
        jointMapFromJson(text, s, "map.json");
        FAIL() << "expected an error for " << text.substr(0, 80);
    } catch (const std::runtime_error& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("map.json"), std::string::npos) << what;
        EXPECT_NE(what.find(needle), std::string::npos) << what;
    }
}

TEST(JointMap, JsonErrors) {
    expectJsonError("[1, 2]", "JSON object");
    expectJsonError("{\"l_hip\": ", "invalid JSON");
    expectJsonError(R"({"l_hip": "UpperLeg_L", "l_hip": "UpperLeg_R"})", "duplicate key \"l_hip\"");
    expectJsonError(R"({"left_thumb": "Hips"})", "unknown joint 'left_thumb'");
    expectJsonError(R"({"l_hip": 3})", "bone name or null");
    expectJsonError(R"({"l_hip": "NoSuchBone"})", "NoSuchBone");
    expectJsonError(R"({"l_hip": "UpperLeg_L", "r_hip": "UpperLeg_L"})", "two joints");
    expectJsonError(R"({"l_knee": "joint_Root"})", "does not descend");
    expectJsonError(R"({"pelvis": null})", "pelvis");
    expectJsonError(std::string(100000, '[') + std::string(100000, ']'), "nested deeper");
    expectJsonError(std::string(2 << 20, ' '), "larger than 1 MiB");
}

}  // namespace
}  // namespace come
