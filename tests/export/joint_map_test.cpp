// Automatic joint maps for common rig namings, and JSON maps with their errors.
#include <gtest/gtest.h>

#include <map>

#include <glm/gtc/constants.hpp>
#include <glm/gtc/quaternion.hpp>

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

// A copy of `s` with every bone renamed by `rename(index, original name)`.
template <class F>
Skeleton renamed(const Skeleton& s, F rename) {
    Skeleton out = s;
    for (size_t b = 0; b < out.bones.size(); ++b) out.bones[b].name = rename(b, s.bones[b].name);
    return out;
}

// The rigs the name rules know, with names that say nothing: the skeleton's shape alone must
// give the map the names give (Mixamo: centimetres under a 0.01 armature, fingers and end
// bones; Bandai: two spine bones, local X along the bones; SMPL; the mannequin).
TEST(JointMap, AnonymousBonesMapByTheSkeletonsShape) {
    const std::vector<std::pair<std::string, Skeleton>> rigs = {
        {"mixamo", test::mixamoNamedSkeleton()},
        {"bandai", test::bandaiNamedSkeleton()},
        {"smpl", smplSkeleton()},
        {"mannequin", makeMannequin().skeleton}};
    for (const auto& [name, rig] : rigs) {
        SCOPED_TRACE(name);
        const JointMap byName = autoJointMap(rig, name);
        const Skeleton anonymous =
            renamed(rig, [](size_t b, const std::string&) { return "Bone." + std::to_string(b); });
        EXPECT_EQ(guessJointMap(anonymous).bone[kLeftHip], -1);  // the names say nothing
        const JointMap byShape = autoJointMap(anonymous, name + " anonymous");
        for (int j = 0; j < kNumJoints; ++j)
            EXPECT_EQ(mapped(anonymous, byShape, j), mapped(anonymous, byName, j)) << jointName(j);
    }
}

// The issue's third-party figure: body-part words the chains share, numbered down each chain,
// with side markers; turned to face -z so that the names, not the pose, decide the sides.
TEST(JointMap, NumberedChainsWithSideMarkersMapByShapeAndNames) {
    const Skeleton rig = test::mixamoNamedSkeleton();
    const JointMap byName = autoJointMap(rig, "mixamo");
    std::map<int, std::string> names;
    const auto nameChain = [&](std::initializer_list<int> joints, const std::string& stem) {
        int n = 1;
        for (int j : joints) names[byName.bone[j]] = stem + std::to_string(n++);
    };
    nameChain({kLeftHip, kLeftKnee, kLeftAnkle, kLeftFoot}, "leg_joint_L_");
    nameChain({kRightHip, kRightKnee, kRightAnkle, kRightFoot}, "leg_joint_R_");
    nameChain({kLeftCollar, kLeftShoulder, kLeftElbow, kLeftWrist}, "arm_joint_L_");
    nameChain({kRightCollar, kRightShoulder, kRightElbow, kRightWrist}, "arm_joint_R_");
    nameChain({kSpine1, kSpine2, kSpine3, kNeck, kHead}, "torso_joint_");
    Skeleton figure = renamed(rig, [&](size_t b, const std::string&) {
        const auto it = names.find(int(b));
        return it != names.end() ? it->second : "extra_joint_" + std::to_string(b);
    });
    for (Bone& b : figure.bones)
        if (b.parent < 0)
            b.rotation = glm::angleAxis(glm::pi<float>(), glm::vec3(0, 1, 0)) * b.rotation;
    const JointMap m = autoJointMap(figure, "figure.glb");
    for (int j = 0; j < kNumJoints; ++j)
        EXPECT_EQ(mapped(figure, m, j), mapped(figure, byName, j)) << jointName(j);
    EXPECT_EQ(mapped(figure, m, kLeftElbow), "arm_joint_L_3");
    EXPECT_EQ(mapped(figure, m, kRightKnee), "leg_joint_R_2");
    // Swapping the markers swaps the sides: the names decide, not the pose.
    const Skeleton swapped = renamed(figure, [](size_t, const std::string& n) {
        std::string out = n;
        for (size_t i = 0; i + 2 < out.size(); ++i)
            if (out.compare(i, 3, "_L_") == 0)
                out[i + 1] = 'R';
            else if (out.compare(i, 3, "_R_") == 0)
                out[i + 1] = 'L';
        return out;
    });
    EXPECT_EQ(mapped(swapped, autoJointMap(swapped, "swapped.glb"), kLeftElbow), "arm_joint_L_3");
    EXPECT_EQ(autoJointMap(swapped, "swapped.glb").bone[kLeftElbow], m.bone[kRightElbow]);
}

TEST(JointMap, ProposedMapRoundTripsThroughJson) {
    const Skeleton s = test::bandaiNamedSkeleton();
    const JointMap m = autoJointMap(s, "bandai");
    const std::string json = jointMapToJson(m, s);
    EXPECT_NE(json.find("\"pelvis\": \"" + s.bones[m.bone[kPelvis]].name + "\""), std::string::npos)
        << json;
    EXPECT_EQ(jointMapFromJson(json, s, "saved.json").bone, m.bone);
    // An optional joint left out reads back as left out.
    JointMap partial = m;
    partial.bone[kLeftFoot] = -1;
    EXPECT_NE(jointMapToJson(partial, s).find("\"l_foot\": null"), std::string::npos);
    EXPECT_EQ(jointMapFromJson(jointMapToJson(partial, s), s, "saved.json").bone, partial.bone);
}

TEST(JointMap, ShapesThatAreNotHumanoidsStillNeedAMap) {
    // A spider: eight identical legs and no head or arms above a spine.
    std::vector<std::pair<std::string, std::string>> bones = {{"body", ""}};
    for (int leg = 0; leg < 8; ++leg)
        for (int seg = 0; seg < 3; ++seg)
            bones.push_back(
                {"leg" + std::to_string(leg) + "_" + std::to_string(seg),
                 seg == 0 ? "body" : "leg" + std::to_string(leg) + "_" + std::to_string(seg - 1)});
    come::test::expectThrowNaming([&] { autoJointMap(named(bones), "spider.glb"); },
                                  "spider.glb: no bone found for");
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
