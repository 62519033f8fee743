// Pelvis trajectory files: both layouts parse into the per-frame constraint, every malformed
// input is refused with the file and field named, and writing reads back bit for bit.
#include "come/skeleton/trajectory.hpp"

#include <gtest/gtest.h>

#include <string>

#include "come/skeleton/atomic_file.hpp"
#include "support/shared_dir.hpp"

namespace {

using come::parseTrajectory;

// The message of the error parsing `json` for a 40-frame clip raises ("no error" when none).
std::string errorOf(const std::string& json, int frames = 40) {
    try {
        parseTrajectory(json, frames, "path.json");
    } catch (const std::runtime_error& e) {
        return e.what();
    }
    return "no error";
}

std::string keyframes(const std::string& body) {
    return "{\"fps\": 20, \"keyframes\": [" + body + "]}";
}

#define EXPECT_ERROR(json, fragment)                                                       \
    do {                                                                                   \
        const std::string message = errorOf(json);                                         \
        EXPECT_NE(message.find("path.json"), std::string::npos) << message;                \
        EXPECT_NE(message.find(fragment), std::string::npos) << message;                   \
    } while (0)

TEST(Trajectory, KeyframesLandOnRoundedFrames) {
    const auto t = parseTrajectory(
        keyframes(R"({"t": 0, "x": 0, "y": 0, "z": 0}, {"t": 0.52, "x": 1.5, "y": 0.9, "z": -2})"),
        40, "path.json");
    ASSERT_EQ(t.frames, 40);
    ASSERT_EQ(t.xyz.size(), 120u);
    ASSERT_EQ(t.mask.size(), 40u);
    // (0, 0, 0) is a constraint like any other point: the mask says so, not the values.
    EXPECT_EQ(t.mask[0], 1);
    EXPECT_EQ(t.mask[10], 1);  // round(0.52 * 20) = 10
    int constrained = 0;
    for (uint8_t m : t.mask) constrained += m;
    EXPECT_EQ(constrained, 2);
    EXPECT_FLOAT_EQ(t.xyz[30], 1.5f);
    EXPECT_FLOAT_EQ(t.xyz[31], 0.9f);
    EXPECT_FLOAT_EQ(t.xyz[32], -2.0f);
}

TEST(Trajectory, DenseFramesWithNullsAndShortArray) {
    const auto t = parseTrajectory(R"({"fps": 20, "frames": [[0, 0, 0], null, [1, 2, 3]]})", 5,
                                   "path.json");
    EXPECT_EQ(t.mask, (std::vector<uint8_t>{1, 0, 1, 0, 0}));
    EXPECT_FLOAT_EQ(t.xyz[6], 1.0f);
    EXPECT_FLOAT_EQ(t.xyz[8], 3.0f);
}

TEST(Trajectory, RefusesNonFiniteAndOutOfRangeValues) {
    // nlohmann refuses numbers beyond double (1e400) while parsing, so no infinity gets through.
    EXPECT_ERROR(keyframes(R"({"t": 0, "x": 1e400, "y": 0, "z": 0})"), "number overflow parsing '1e400'");
    EXPECT_ERROR(keyframes(R"({"t": 0, "x": "NaN", "y": 0, "z": 0})"), "keyframes[0].x: must be a number");
    EXPECT_ERROR(keyframes(R"({"t": 0, "x": 0, "y": 1000.5, "z": 0})"), "keyframes[0].y: must be within");
    EXPECT_ERROR(R"({"fps": 20, "frames": [null, [0, -1e5, 0]]})", "frames[1][1]: must be within");
    EXPECT_ERROR(keyframes(R"({"t": -1e400, "x": 0, "y": 0, "z": 0})"), "number overflow");
    EXPECT_ERROR(keyframes(R"({"t": 1e308, "x": 0, "y": 0, "z": 0})"), "keyframes[0].t: 1e+308 s is beyond the clip");
}

TEST(Trajectory, RefusesBadTimes) {
    const std::string a = R"({"t": 0.5, "x": 0, "y": 0, "z": 0})";
    const std::string b = R"({"t": 0.2, "x": 0, "y": 0, "z": 0})";
    EXPECT_ERROR(keyframes(a + "," + b), "keyframes[1].t: times must be strictly increasing");
    EXPECT_ERROR(keyframes(a + "," + a), "keyframes[1].t: times must be strictly increasing");
    EXPECT_ERROR(keyframes(R"({"t": 0.50, "x": 0, "y": 0, "z": 0}, {"t": 0.51, "x": 0, "y": 0, "z": 0})"),
                 "keyframes[1].t: 0.51 s falls on frame 10");
    EXPECT_ERROR(keyframes(R"({"t": -0.1, "x": 0, "y": 0, "z": 0})"), "keyframes[0].t: must be >= 0");
    EXPECT_ERROR(keyframes(R"({"t": 2.0, "x": 0, "y": 0, "z": 0})"),
                 "keyframes[0].t: 2 s is beyond the clip (40 frames, last frame at 1.95 s)");
    EXPECT_EQ(errorOf(keyframes(R"({"t": 1.95, "x": 0, "y": 0, "z": 0})")), "no error");
}

TEST(Trajectory, RefusesTooManyPoints) {
    std::string many;
    for (int i = 0; i < 41; ++i) many += std::string(i ? "," : "") + "null";
    EXPECT_ERROR("{\"fps\": 20, \"frames\": [" + many + "]}", "frames: 41 entries for a clip of 40 frames");
    std::string keys;
    for (int i = 0; i < 41; ++i)
        keys += std::string(i ? "," : "") + "{\"t\": " + std::to_string(i * 0.04) +
                ", \"x\": 0, \"y\": 0, \"z\": 0}";
    EXPECT_ERROR(keyframes(keys), "keyframes: 41 keyframes for a clip of 40 frames");
}

TEST(Trajectory, RefusesWrongTypesAndShapes) {
    EXPECT_ERROR("[]", "must be a JSON object");
    EXPECT_ERROR(R"({"fps": "20", "frames": [[0,0,0]]})", "fps: must be 20");
    EXPECT_ERROR(R"({"fps": 30, "frames": [[0,0,0]]})", "fps: must be 20");
    EXPECT_ERROR(R"({"frames": [[0,0,0]]})", "fps: missing");
    EXPECT_ERROR(R"({"fps": 20})", "exactly one of");
    EXPECT_ERROR(R"({"fps": 20, "frames": [], "keyframes": []})", "exactly one of");
    EXPECT_ERROR(R"({"fps": 20, "frames": {}})", "frames: must be an array");
    EXPECT_ERROR(R"({"fps": 20, "frames": [[0, 0]]})", "frames[0]: must be [x, y, z] or null");
    EXPECT_ERROR(R"({"fps": 20, "frames": [[0, 0, true]]})", "frames[0][2]: must be a number");
    EXPECT_ERROR(keyframes("[0, 0, 0, 0]"), "keyframes[0]: must be an object");
    EXPECT_ERROR(keyframes(R"({"t": 0, "x": 0, "z": 0})"), "keyframes[0].y: missing");
    EXPECT_ERROR(R"({"fps": 20, "frames": [null]})", "frames: constrains no frame");
    EXPECT_ERROR(keyframes(""), "keyframes: constrains no frame");
    EXPECT_ERROR("{\"fps\": 20, \"frames\": [[0, 0, 0]", "invalid JSON");
    EXPECT_ERROR(std::string("{\"fps\": 20, \"fr\xff\": []}"), "invalid JSON");
}

TEST(Trajectory, RefusesUnknownAndDuplicateKeys) {
    EXPECT_ERROR(R"({"fps": 20, "frames": [[0,0,0]], "speed": 1})", "field speed: unknown field");
    EXPECT_ERROR(keyframes(R"({"t": 0, "x": 0, "y": 0, "z": 0, "w": 1})"),
                 "field keyframes[0].w: unknown field");
    EXPECT_ERROR(R"({"fps": 20, "fps": 20, "frames": [[0,0,0]]})", "duplicate key \"fps\"");
    EXPECT_ERROR(keyframes(R"({"t": 0, "x": 0, "x": 5, "y": 0, "z": 0})"), "duplicate key \"x\"");
}

TEST(Trajectory, RefusesDeepNestingAndLargeFiles) {
    EXPECT_ERROR(R"({"fps": 20, "frames": [[[0], 0, 0]]})", "nested deeper than 3 levels");
    EXPECT_ERROR(std::string(1000000, '['), "nested deeper than 3 levels");
    std::string big = R"({"fps": 20, "frames": [[0,0,0]]})";
    big += std::string(come::kMaxTrajectoryBytes, ' ');
    EXPECT_ERROR(big, "larger than");
    const auto dir = come::test::scratchDir("trajectory_large");
    come::writeFileAtomically(dir / "big.json", big);
    try {
        come::readTrajectory(dir / "big.json", 40);
        ADD_FAILURE() << "a file over the limit was read";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("big.json"), std::string::npos) << e.what();
    }
    EXPECT_THROW(parseTrajectory(keyframes(""), 0, "path.json"), std::invalid_argument);
}

TEST(Trajectory, WritesAndReadsBackExactlyInBothLayouts) {
    come::TrajectoryConstraint t;
    t.frames = 60;
    t.xyz.assign(180, 0.0f);
    t.mask.assign(60, 0);
    for (int f : {0, 7, 33, 58}) {
        t.mask[size_t(f)] = 1;
        t.xyz[3 * size_t(f)] = 0.1f * float(f) + 1e-7f;
        t.xyz[3 * size_t(f) + 1] = f == 0 ? 0.0f : 0.93f;
        t.xyz[3 * size_t(f) + 2] = -1.0f / 3.0f * float(f);
    }
    const auto dir = come::test::scratchDir("trajectory_round_trip");
    for (auto layout : {come::TrajectoryLayout::kKeyframes, come::TrajectoryLayout::kFrames}) {
        const auto path = dir / "path.json";
        come::writeTrajectory(path, t, layout);
        const auto back = come::readTrajectory(path, 60);
        EXPECT_EQ(back.mask, t.mask);
        EXPECT_EQ(back.xyz, t.xyz);  // bit for bit
    }
    t.xyz[3 * 7] = std::numeric_limits<float>::infinity();
    EXPECT_THROW(come::formatTrajectory(t), std::runtime_error);
    t.mask.assign(60, 0);
    EXPECT_THROW(come::formatTrajectory(t), std::runtime_error);
}

}  // namespace
