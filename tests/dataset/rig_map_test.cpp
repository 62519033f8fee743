// Rig maps: the shipped Bandai map parses and binds; malformed maps name the offending field.
#include "come/skeleton/rig_map.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "come/skeleton/atomic_file.hpp"
#include "support/expect_error.hpp"
#include "support/shared_dir.hpp"

namespace {

std::string shippedMapText() {
    return come::readFileLimited(come::test::sourceDir() / "assets/rigs/bandai.json", 1 << 16);
}

std::vector<std::string> bandaiJointNames() {
    return {"joint_Root", "Hips",       "Spine",      "Chest",      "Neck",       "Head",
            "Shoulder_L", "UpperArm_L", "LowerArm_L", "Hand_L",     "Shoulder_R", "UpperArm_R",
            "LowerArm_R", "Hand_R",     "UpperLeg_L", "LowerLeg_L", "Foot_L",     "Toes_L",
            "UpperLeg_R", "LowerLeg_R", "Foot_R",     "Toes_R"};
}

// The error message of parsing the shipped map after `edit`.
std::string errorAfter(const std::function<void(nlohmann::json&)>& edit) {
    nlohmann::json j = nlohmann::json::parse(shippedMapText());
    edit(j);
    try {
        come::parseRigMap(j.dump(), "edited.json");
    } catch (const std::runtime_error& e) {
        return e.what();
    }
    return "no error";
}

TEST(RigMap, ShippedBandaiMapParsesAndBinds) {
    const come::RigMap map = come::parseRigMap(shippedMapText(), "bandai.json");
    EXPECT_EQ(map.name, "bandai-namco");
    EXPECT_DOUBLE_EQ(map.unitsToMetres, 0.01);
    EXPECT_EQ(map.joints[come::kPelvis].from, "Hips");
    EXPECT_EQ(map.joints[come::kSpine1].to, "Spine");
    const auto names = bandaiJointNames();
    const come::BoundRigMap bound = come::bindRigMap(map, names, "clip.bvh");
    // Interpolated and direct joints land where the map says, in metres.
    std::vector<glm::vec3> source(names.size());
    for (size_t i = 0; i < names.size(); ++i) source[i] = glm::vec3(float(i) * 10, 100, 0);
    glm::vec3 out[come::kNumJoints];
    come::applyRigMap(bound, source, out);
    EXPECT_NEAR(out[come::kPelvis].x, 0.1f, 1e-6f);          // Hips = index 1 -> 10 cm
    EXPECT_NEAR(out[come::kSpine1].x, 0.1f + 0.06f, 1e-6f);  // 60 % from Hips to Spine
    EXPECT_NEAR(out[come::kRightWrist].x, 1.3f, 1e-6f);
    EXPECT_NEAR(out[come::kHead].y, 1.0f, 1e-6f);
}

TEST(RigMap, BindingNamesTheMissingSourceJoints) {
    const come::RigMap map = come::parseRigMap(shippedMapText(), "bandai.json");
    auto names = bandaiJointNames();
    names[9] = "Wrist_L";  // Hand_L renamed
    try {
        come::bindRigMap(map, names, "odd.bvh");
        FAIL() << "expected an error";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("odd.bvh"), std::string::npos);
        EXPECT_NE(std::string(e.what()).find("l_wrist needs \"Hand_L\""), std::string::npos);
    }
}

TEST(RigMap, ZUpSourcesAreTurnedToYUp) {
    nlohmann::json j = nlohmann::json::parse(shippedMapText());
    j["up_axis"] = "Z";
    const come::RigMap map = come::parseRigMap(j.dump(), "z.json");
    const auto names = bandaiJointNames();
    const come::BoundRigMap bound = come::bindRigMap(map, names, "z.bvh");
    std::vector<glm::vec3> source(names.size(), glm::vec3(0, 30, 170));  // 1.7 m up in Z
    glm::vec3 out[come::kNumJoints];
    come::applyRigMap(bound, source, out);
    EXPECT_NEAR(out[come::kHead].y, 1.7f, 1e-6f);
    EXPECT_NEAR(out[come::kHead].z, -0.3f, 1e-6f);
}

TEST(RigMap, MalformedMapsNameTheField) {
    using J = nlohmann::json;
    EXPECT_NE(errorAfter([](J& j) { j["colour"] = 1; }).find("field colour: unknown field"),
              std::string::npos);
    EXPECT_NE(errorAfter([](J& j) {
                  j["joints"]["spine1"]["t"] = 1.5;
              }).find("field joints.spine1.t: must be in [0, 1]"),
              std::string::npos);
    EXPECT_NE(errorAfter([](J& j) {
                  j["joints"]["spine1"]["weight"] = 0.5;
              }).find("field joints.spine1.weight: unknown field"),
              std::string::npos);
    EXPECT_NE(errorAfter([](J& j) {
                  j["joints"]["tail"] = "Hips";
              }).find("field joints.tail: not one of"),
              std::string::npos);
    EXPECT_NE(
        errorAfter([](J& j) { j["joints"].erase("r_knee"); }).find("field joints.r_knee: missing"),
        std::string::npos);
    EXPECT_NE(errorAfter([](J& j) { j["joints"]["head"] = 3; }).find("field joints.head: must be"),
              std::string::npos);
    EXPECT_NE(errorAfter([](J& j) { j["units_to_metres"] = -1; }).find("field units_to_metres"),
              std::string::npos);
    EXPECT_NE(errorAfter([](J& j) { j["up_axis"] = "X"; }).find("field up_axis"),
              std::string::npos);
    EXPECT_NE(errorAfter([](J& j) { j.erase("pelvis"); }).find("field pelvis: missing"),
              std::string::npos);
    EXPECT_NE(errorAfter([](J& j) { j["joints"]["pelvis"] = "Hips"; }).find("field joints.pelvis"),
              std::string::npos);
    come::test::expectThrowNaming([] { come::parseRigMap("{ not json", "broken.json"); },
                                  "broken.json");
    come::test::expectThrowNaming([] { come::parseRigMap(std::string(70000, ' '), "big.json"); },
                                  "big.json");
}

TEST(RigMap, DuplicateKeysAreErrors) {
    std::string text = shippedMapText();
    text.insert(text.rfind('}'), ", \"pelvis\": \"Spine\"");
    try {
        come::parseRigMap(text, "dup.json");
        FAIL() << "a duplicate key was accepted";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("dup.json: duplicate key \"pelvis\""),
                  std::string::npos)
            << e.what();
    }
}

}  // namespace
