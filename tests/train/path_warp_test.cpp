// Path warping for ControlNet training (tools/train/path_warp) on real Bandai takes (a run, a turn
// while walking, a kick), checked with the skeleton library's own recovery, not the warp's
// trigonometry: the warped clip is the same motion with its body turned by the accumulated added
// yaw (frame 0 unturned), its root's step lengths and heights unchanged, so the path bends; its
// local velocity columns are the warped joints' displacements in each frame's heading; every
// other column is untouched. Draws stay inside the configured rates and turns and are zero
// beyond the clip; bad configurations are refused naming the field.
#include <gtest/gtest.h>

#include <cmath>

#include <glm/gtc/quaternion.hpp>

#include "bvh/bandai_files.hpp"
#include "come/skeleton/features.hpp"
#include "model/model_test_util.hpp"
#include "support/shared_dir.hpp"
#include "train/path_warp.hpp"
#include "train/rng_state.hpp"

using namespace come;

namespace {

constexpr int kTakeFrames = 160;

glm::vec2 turned(glm::vec2 v, float angle) {  // the rotation the features' yaw applies
    return {v.x * std::cos(angle) - v.y * std::sin(angle),
            v.x * std::sin(angle) + v.y * std::cos(angle)};
}

glm::vec2 ground(glm::vec3 v) {
    return {v.x, v.z};
}

// A turn of 0.9 rad over frames 20..40 and an arc of 0.03 rad per frame after it.
torch::Tensor testRates(int frames) {
    auto rates = torch::zeros({1, frames});
    for (int f = 20; f < 40; ++f) rates[0][f] = 0.9f / 20.0f;
    for (int f = 40; f < frames; ++f) rates[0][f] = 0.03f;
    return rates;
}

void checkWarp(const std::string& name, const FeatureClip& clip) {
    SCOPED_TRACE(name);
    const int frames = clip.frames;
    ASSERT_GT(frames, 60);
    const torch::Tensor rates = testRates(frames);
    const FeatureClip warped =
        model::test::clipFromTensor(train::warpRootYaw(model::test::featuresAsTensor(clip), rates));
    const JointClip before = jointsFromFeatures(clip), after = jointsFromFeatures(warped);

    float turn = 0.0f;  // what frame f faces beyond the original
    float bend = 0.0f;  // the largest distance the warp moves the pelvis
    for (int f = 0; f < frames; ++f) {
        if (f > 0) turn += rates[0][f - 1].item<float>();
        const glm::vec3 rootBefore = before.at(f, 0), rootAfter = after.at(f, 0);
        ASSERT_NEAR(rootAfter.y, rootBefore.y, 1e-6) << "frame " << f;
        for (int j = 1; j < kNumJoints; ++j) {
            const glm::vec2 expected =
                turned(ground(before.at(f, j) - rootBefore), turn) + ground(rootAfter);
            ASSERT_NEAR(glm::length(ground(after.at(f, j)) - expected), 0.0f, 2e-5)
                << "frame " << f << " joint " << j;
            ASSERT_NEAR(after.at(f, j).y, before.at(f, j).y, 1e-6);
        }
        if (f + 1 < frames) {  // the root steps as far, in the turned direction
            const glm::vec2 stepBefore = ground(before.at(f + 1, 0) - rootBefore);
            const glm::vec2 stepAfter = ground(after.at(f + 1, 0) - rootAfter);
            const float next = turn + rates[0][f].item<float>();
            ASSERT_NEAR(glm::length(stepAfter - turned(stepBefore, next)), 0.0f, 2e-5)
                << "frame " << f;
        }
        bend = std::max(bend, glm::length(ground(rootAfter - rootBefore)));
    }
    EXPECT_GT(bend, 0.2f) << "the path did not bend";

    // Local velocities: the warped joints' displacements in frame t's warped heading.
    std::vector<glm::quat> heading;
    std::vector<glm::vec3> root;
    recoverRoot(warped, heading, root);
    for (int f = 0; f + 1 < frames; ++f)
        for (int j = 0; j < kNumJoints; ++j) {
            const glm::vec3 local = heading[size_t(f)] * (after.at(f + 1, j) - after.at(f, j));
            for (int k = 0; k < 3; ++k)
                ASSERT_NEAR(warped.frame(f)[columns::kJointVelocities + 3 * j + k], local[k], 2e-5)
                    << "frame " << f << " joint " << j << " axis " << k;
        }
    // Everything else is the motion's own; frame 0's turning too (rates[0] is 0).
    for (int f = 0; f < frames; ++f) {
        EXPECT_NEAR(warped.frame(f)[columns::kRootAngularVelocity],
                    clip.frame(f)[columns::kRootAngularVelocity] + 0.5f * rates[0][f].item<float>(),
                    1e-6);
        for (int c = columns::kRootLinearVelocity; c < columns::kJointVelocities; ++c)
            ASSERT_EQ(warped.frame(f)[c], clip.frame(f)[c]);
        for (int c = columns::kFootContacts; c < kFeatureDim; ++c)
            ASSERT_EQ(warped.frame(f)[c], clip.frame(f)[c]);
    }
}

}  // namespace

TEST(PathWarp, TurnsTheBodyAndBendsThePathOfRealTakes) {
    COME_REQUIRE_BANDAI_MOTIONS(motions, kTakeFrames);
    ASSERT_EQ(motions.size(), 3u);
    for (const auto& m : motions) checkWarp(m.name, m.features);
}

TEST(PathWarp, ZeroRatesLeaveTheClipAsItWas) {
    auto features = torch::randn({2, 30, kFeatureDim}) * 0.1;
    const auto warped = train::warpRootYaw(features, torch::zeros({2, 30}));
    EXPECT_TRUE(torch::allclose(warped, features, 0.0, 1e-6));
    EXPECT_THROW(train::warpRootYaw(features, torch::zeros({2, 31})), std::invalid_argument);
    EXPECT_THROW(train::warpRootYaw(torch::zeros({2, 30, 12}), torch::zeros({2, 30})),
                 std::invalid_argument);
}

TEST(PathWarp, DrawsStayWithinTheConfiguration) {
    train::PathWarpConfig config;
    config.probability = 0.75;
    config.maxRate = 0.8;
    config.maxTurn = 1.6;
    const double fps = 20.0, maxPerFrame = config.maxRate / fps;
    int warped = 0;
    const int draws = 400;
    for (int i = 0; i < draws; ++i) {
        torch::Generator g = train::makeCpuGenerator(uint64_t(1000 + i));
        const int length = 40 + i % 150;
        const torch::Tensor r = train::drawYawRates(config, length, 196, fps, g);
        ASSERT_EQ(r.size(0), 196);
        EXPECT_EQ(r.narrow(0, length, 196 - length).abs().max().item<float>(), 0.0f);
        if (r.abs().max().item<float>() == 0.0f) continue;
        ++warped;
        // An arc or weave keeps within the rate; a turn's angle within max_turn.
        const double total = r.sum().abs().item<double>();
        const double peak = r.abs().max().item<double>();
        EXPECT_TRUE(peak <= maxPerFrame * (1 + 1e-6) || total <= config.maxTurn * (1 + 1e-5))
            << "draw " << i << ": peak " << peak << ", total " << total;
        torch::Generator again = train::makeCpuGenerator(uint64_t(1000 + i));
        EXPECT_TRUE(torch::equal(train::drawYawRates(config, length, 196, fps, again), r));
    }
    EXPECT_NEAR(double(warped) / draws, config.probability, 0.06);

    config.probability = 0.0;
    torch::Generator g = train::makeCpuGenerator(7);
    EXPECT_EQ(train::drawYawRates(config, 100, 196, fps, g).abs().sum().item<float>(), 0.0f);
}

TEST(PathWarp, ConfigurationErrorsNameTheField) {
    const auto message = [](const nlohmann::json& j) {
        try {
            train::PathWarpConfig::fromJson(j, "stage.json");
        } catch (const std::exception& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    EXPECT_NE(message({{"probability", 1.5}}).find("probability"), std::string::npos);
    EXPECT_NE(message({{"max_rate", "fast"}}).find("max_rate"), std::string::npos);
    EXPECT_NE(message({{"max_turn", -1}}).find("max_turn"), std::string::npos);
    EXPECT_NE(message({{"turns", 2}}).find("turns"), std::string::npos);
    EXPECT_NE(message(nlohmann::json::array()).find("path_warp"), std::string::npos);
    const auto c = train::PathWarpConfig::fromJson(
        {{"probability", 0.5}, {"max_rate", 0.6}, {"max_turn", 1.0}}, "stage.json");
    EXPECT_EQ(c.toJson(),
              nlohmann::json({{"probability", 0.5}, {"max_rate", 0.6}, {"max_turn", 1.0}}));
}
