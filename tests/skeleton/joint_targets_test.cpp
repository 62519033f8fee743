// Joint target files (come generate --targets): targets and keyframe poses parse onto their
// frames in their spaces, a pose is its clip frame's joints (the real HumanML3D take 012314),
// and every malformed input is refused with the file and field named.
#include "come/skeleton/joint_targets.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "come/skeleton/humanml3d.hpp"
#include "come/skeleton/npy.hpp"
#include "support/shared_dir.hpp"

namespace fs = std::filesystem;
using namespace come;

namespace {

std::string errorOf(const std::string& json, const fs::path& base = "/nonexistent") {
    try {
        parseJointTargets(json, 40, "targets.json", base);
    } catch (const std::runtime_error& e) {
        return e.what();
    }
    return "no error";
}

std::string targets(const std::string& body) {
    return "{\"fps\": 20, \"targets\": [" + body + "]}";
}

#define EXPECT_ERROR(json, fragment)                                           \
    do {                                                                       \
        const std::string message = errorOf(json);                             \
        EXPECT_NE(message.find("targets.json"), std::string::npos) << message; \
        EXPECT_NE(message.find(fragment), std::string::npos) << message;       \
    } while (0)

}  // namespace

TEST(JointTargets, TargetsLandOnTheirFramesAndJoints) {
    const auto t = parseJointTargets(
        targets(R"({"t": 1.02, "joint": "r_wrist", "position": [0.3, 1.6, -0.4], "weight": 2.5},
                   {"t": 0, "joint": "pelvis", "position": [0, 0.9, 1], "horizontal": true,
                    "space": "body"})"),
        40, "targets.json", "/nonexistent");
    ASSERT_EQ(t.size(), 2u);
    EXPECT_EQ(t[0].frame, 20);
    EXPECT_EQ(t[0].joint, kRightWrist);
    EXPECT_EQ(t[0].position, glm::vec3(0.3f, 1.6f, -0.4f));
    EXPECT_EQ(t[0].weight, 2.5f);
    EXPECT_EQ(t[0].space, TargetSpace::kWorld);
    EXPECT_FALSE(t[0].horizontal);
    EXPECT_EQ(t[1].joint, kPelvis);
    EXPECT_EQ(t[1].weight, 1.0f);
    EXPECT_EQ(t[1].space, TargetSpace::kBody);
    EXPECT_TRUE(t[1].horizontal);
    EXPECT_EQ(jointIndex("l_foot"), kLeftFoot);
    EXPECT_EQ(jointIndex("left_foot"), -1);
}

TEST(JointTargets, APoseIsItsClipFramesJoints) {
    COME_REQUIRE_SHARED(take, "data/humanml3d-reference/new_joint_vecs/012314.npy");
    const fs::path dir = fs::temp_directory_path() / "come_joint_targets_test";
    fs::create_directories(dir);
    const FeatureClip clip = readFeatureClip(take);
    writeFeatureClip(dir / "source.npy", clip);
    const auto body = parseJointTargets(
        R"({"fps": 20, "poses": [{"t": 1.5, "clip": "source.npy", "frame": 30, "weight": 3}]})", 40,
        "targets.json", dir);
    ASSERT_EQ(body.size(), size_t(kNumJoints));
    const float* row = clip.frame(30);
    EXPECT_EQ(body[0].position, glm::vec3(0.0f, row[columns::kRootHeight], 0.0f));
    for (int j = 1; j < kNumJoints; ++j) {
        const float* ric = row + columns::kJointPositions + 3 * (j - 1);
        EXPECT_EQ(body[size_t(j)].position, glm::vec3(ric[0], ric[1], ric[2])) << j;
        EXPECT_EQ(body[size_t(j)].frame, 30);
        EXPECT_EQ(body[size_t(j)].space, TargetSpace::kBody);
        EXPECT_EQ(body[size_t(j)].weight, 3.0f);
    }
    const auto world = parseJointTargets(
        R"({"fps": 20, "poses": [{"t": 0, "clip": "source.npy", "frame": 30, "space": "world"}]})",
        40, "targets.json", dir);
    const JointClip joints = jointsFromFeatures(clip);
    for (int j = 0; j < kNumJoints; ++j) EXPECT_EQ(world[size_t(j)].position, joints.at(30, j));
    const std::string past =
        errorOf(R"({"fps": 20, "poses": [{"t": 0, "clip": "source.npy", "frame": 100000}]})", dir);
    EXPECT_NE(past.find("poses[0].frame"), std::string::npos) << past;
    fs::remove_all(dir);
}

TEST(JointTargets, MalformedFilesNameTheField) {
    EXPECT_ERROR("[]", "JSON object");
    EXPECT_ERROR(R"({"targets": []})", "fps");
    EXPECT_ERROR(R"({"fps": 30, "targets": []})", "fps");
    EXPECT_ERROR(R"({"fps": 20})", "needs \"targets\" or \"poses\"");
    EXPECT_ERROR(R"({"fps": 20, "targets": []})", "no target");
    EXPECT_ERROR(R"({"fps": 20, "targets": [], "extra": 1})", "extra");
    EXPECT_ERROR(targets(R"({"t": 2.0, "joint": "head", "position": [0, 1, 0]})"),
                 "targets[0].t: 2 s is beyond the clip");
    EXPECT_ERROR(targets(R"({"t": -1, "joint": "head", "position": [0, 1, 0]})"), "targets[0].t");
    EXPECT_ERROR(targets(R"({"t": 0, "joint": "hand", "position": [0, 1, 0]})"),
                 "targets[0].joint: unknown joint 'hand'");
    EXPECT_ERROR(targets(R"({"t": 0, "joint": 3, "position": [0, 1, 0]})"), "targets[0].joint");
    EXPECT_ERROR(targets(R"({"t": 0, "joint": "head"})"), "targets[0].position: missing");
    EXPECT_ERROR(targets(R"({"t": 0, "joint": "head", "position": [0, 1]})"),
                 "targets[0].position");
    EXPECT_ERROR(targets(R"({"t": 0, "joint": "head", "position": [0, 1e400, 0]})"),
                 "number overflow");
    EXPECT_ERROR(targets(R"({"t": 0, "joint": "head", "position": [0, 2000, 0]})"),
                 "targets[0].position[1]");
    EXPECT_ERROR(targets(R"({"t": 0, "joint": "head", "position": [0, 1, 0], "weight": 0})"),
                 "targets[0].weight");
    EXPECT_ERROR(targets(R"({"t": 0, "joint": "head", "position": [0, 1, 0], "space": "local"})"),
                 "targets[0].space");
    EXPECT_ERROR(targets(R"({"t": 0, "joint": "head", "position": [0, 1, 0], "horizontal": 1})"),
                 "targets[0].horizontal");
    EXPECT_ERROR(targets(R"({"t": 0, "joint": "head", "position": [0, 1, 0], "size": 1})"),
                 "targets[0].size");
    EXPECT_ERROR(targets(R"({"t": 0, "t": 1, "joint": "head", "position": [0, 1, 0]})"),
                 "duplicate");
    EXPECT_ERROR(R"({"fps": 20, "poses": [{"t": 0, "clip": "missing.npy", "frame": 0}]})",
                 "poses[0].clip");
    EXPECT_ERROR(R"({"fps": 20, "poses": [{"t": 0, "clip": "a.npy", "frame": 1.5}]})",
                 "poses[0].frame");
    EXPECT_ERROR(R"({"fps": 20, "poses": [{"t": 0, "frame": 1}]})", "poses[0].clip");
    EXPECT_ERROR(std::string(kMaxJointTargetsBytes + 1, ' '), "larger than");
}
