// The reader, writer and forward kinematics on real Bandai Namco clips: the documented rig, a
// plausible pose, exact read-write-read round trips and a byte-mutation loop that never crashes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <random>
#include <string>

#include "bandai_files.hpp"
#include "come/skeleton/atomic_file.hpp"
#include "come/skeleton/bvh.hpp"
#include "support/shared_dir.hpp"

namespace {

const std::vector<std::string> kBandaiJoints = {
    "joint_Root", "Hips",       "Spine",      "Chest",      "Neck",       "Head",
    "Shoulder_L", "UpperArm_L", "LowerArm_L", "Hand_L",     "Shoulder_R", "UpperArm_R",
    "LowerArm_R", "Hand_R",     "UpperLeg_L", "LowerLeg_L", "Foot_L",     "Toes_L",
    "UpperLeg_R", "LowerLeg_R", "Foot_R",     "Toes_R"};

TEST(BvhBandai, ParsesTheDocumentedRig) {
    COME_REQUIRE_BANDAI_CLIPS(dir);
    for (const auto& name : come::test::bandaiClipNames()) {
        SCOPED_TRACE(name);
        const auto clip = come::readBvh(dir / (name + ".bvh"));
        ASSERT_GE(clip.joints.size(), 20u);
        ASSERT_LE(clip.joints.size(), 30u);
        for (const auto& joint : kBandaiJoints) EXPECT_GE(clip.findJoint(joint), 0) << joint;
        EXPECT_EQ(clip.joints[0].name, "joint_Root");
        EXPECT_EQ(clip.joints[0].parent, -1);
        for (std::size_t j = 1; j < clip.joints.size(); ++j) EXPECT_GE(clip.joints[j].parent, 0);
        EXPECT_EQ(clip.joints[clip.findJoint("Head")].parent, clip.findJoint("Neck"));
        EXPECT_EQ(clip.joints[clip.findJoint("Toes_R")].parent, clip.findJoint("Foot_R"));
        EXPECT_TRUE(clip.joints[clip.findJoint("Head")].hasEndSite);
        EXPECT_FALSE(clip.joints[clip.findJoint("Hips")].hasEndSite);
        for (const auto& joint : clip.joints) {
            ASSERT_EQ(joint.channels.size(), 6u) << joint.name;
            EXPECT_EQ(joint.channels[0], come::BvhChannel::Xposition);
            EXPECT_EQ(joint.channels[3], come::BvhChannel::Zrotation);
            EXPECT_EQ(joint.channels[4], come::BvhChannel::Xrotation);
            EXPECT_EQ(joint.channels[5], come::BvhChannel::Yrotation);
        }
        EXPECT_TRUE(come::bvhPortabilityIssues(clip).empty());
        EXPECT_GT(clip.frames, 30);
        EXPECT_NEAR(clip.frameTime, 1.0 / 30.0, 1e-6);
        EXPECT_EQ(clip.motion.size(), static_cast<std::size_t>(clip.frames) * clip.channelCount());
    }
}

TEST(BvhBandai, ForwardKinematicsGivesAStandingHuman) {
    COME_REQUIRE_BANDAI_CLIPS(dir);
    for (const auto& name : come::test::bandaiClipNames()) {
        SCOPED_TRACE(name);
        const auto clip = come::readBvh(dir / (name + ".bvh"));
        const int hips = clip.findJoint("Hips"), head = clip.findJoint("Head");
        const int toesL = clip.findJoint("Toes_L"), toesR = clip.findJoint("Toes_R");
        const int footL = clip.findJoint("Foot_L"), handL = clip.findJoint("Hand_L");
        const int upperLegL = clip.findJoint("UpperLeg_L"),
                  lowerLegL = clip.findJoint("LowerLeg_L");
        float lowestToe = 1e9f, highestHead = -1e9f;
        double thigh0 = 0.0;
        for (int f = 0; f < clip.frames; f += 5) {
            const auto p = come::bvhGlobalPositions(clip, f);
            // Y up, centimetres: head above the hips (well above when standing at the start; a
            // bow brings them closer), hips above the feet.
            EXPECT_GT(p[head].y - p[hips].y, f == 0 ? 35.0f : 10.0f) << "frame " << f;
            EXPECT_GT(p[hips].y - p[footL].y, 60.0f) << "frame " << f;
            EXPECT_GT(p[head].y, 100.0f);
            EXPECT_LT(p[head].y, 200.0f);
            EXPECT_LT(std::fabs(p[handL].y - p[hips].y), 100.0f);
            lowestToe = std::min({lowestToe, p[toesL].y, p[toesR].y});
            highestHead = std::max(highestHead, p[head].y);
            // Bone lengths are rigid: the thigh keeps its length in every frame.
            const double thigh = glm::length(p[lowerLegL] - p[upperLegL]);
            if (f == 0) thigh0 = thigh;
            EXPECT_NEAR(thigh, thigh0, 1e-3 * thigh0);
            EXPECT_GT(thigh, 30.0);
            EXPECT_LT(thigh, 60.0);
        }
        // The feet touch the floor (y = 0) at some point.
        EXPECT_LT(lowestToe, 12.0f);
        EXPECT_GT(lowestToe, -5.0f);
        EXPECT_GT(highestHead, 130.0f);
    }
}

void expectSameClip(const come::BvhClip& a, const come::BvhClip& b) {
    ASSERT_EQ(a.joints.size(), b.joints.size());
    for (std::size_t j = 0; j < a.joints.size(); ++j) {
        EXPECT_EQ(a.joints[j].name, b.joints[j].name);
        EXPECT_EQ(a.joints[j].parent, b.joints[j].parent);
        EXPECT_EQ(a.joints[j].channels, b.joints[j].channels);
        EXPECT_EQ(a.joints[j].hasEndSite, b.joints[j].hasEndSite);
        for (int i = 0; i < 3; ++i) {
            EXPECT_NEAR(a.joints[j].offset[i], b.joints[j].offset[i], 1e-5);
            EXPECT_NEAR(a.joints[j].endSiteOffset[i], b.joints[j].endSiteOffset[i], 1e-5);
        }
    }
    EXPECT_EQ(a.frames, b.frames);
    EXPECT_NEAR(a.frameTime, b.frameTime, 1e-12);
    ASSERT_EQ(a.motion.size(), b.motion.size());
    double worst = 0.0;
    for (std::size_t i = 0; i < a.motion.size(); ++i)
        worst = std::max(worst, std::fabs(double(a.motion[i]) - b.motion[i]));
    EXPECT_LE(worst, 1e-5);
}

TEST(BvhBandai, ReadWriteReadRoundTrip) {
    COME_REQUIRE_BANDAI_CLIPS(dir);
    const auto scratch = come::test::scratchDir("bvh_round_trip");
    for (const auto& name : come::test::bandaiClipNames()) {
        SCOPED_TRACE(name);
        const auto original = come::readBvh(dir / (name + ".bvh"));
        const auto path = scratch / (name + ".bvh");
        come::writeBvh(path, original);
        const auto again = come::readBvh(path);
        expectSameClip(original, again);
        // The writer's shortest exact numbers make the round trip bit-exact.
        EXPECT_EQ(original.motion, again.motion);
        // Writing what was read back gives the same bytes: the format is a fixed point.
        EXPECT_EQ(come::formatBvh(again), come::readFileLimited(path, 1u << 26));
        for (int f = 0; f < original.frames; f += 7) {
            const auto p = come::bvhGlobalPositions(original, f);
            const auto q = come::bvhGlobalPositions(again, f);
            for (std::size_t j = 0; j < p.size(); ++j)
                EXPECT_LE(glm::length(p[j] - q[j]), 1e-4f) << "frame " << f << " joint " << j;
            const auto e = come::bvhEndSitePositions(again, f);
            EXPECT_EQ(e.size(), p.size());
        }
    }
}

TEST(BvhBandai, RewrittenInAnotherEulerOrderKeepsPositions) {
    // Re-expressing every rotation in XYZ order with bvhEulerFromQuat must leave the pose alone:
    // checks the conversion a writer of generated motion relies on, on real rotations.
    COME_REQUIRE_BANDAI_CLIPS(dir);
    const auto original = come::readBvh(dir / (come::test::bandaiClipNames()[0] + ".bvh"));
    auto xyz = original;
    const come::BvhChannel order[3] = {come::BvhChannel::Xrotation, come::BvhChannel::Yrotation,
                                       come::BvhChannel::Zrotation};
    for (auto& joint : xyz.joints)
        joint.channels = {come::BvhChannel::Xposition,
                          come::BvhChannel::Yposition,
                          come::BvhChannel::Zposition,
                          order[0],
                          order[1],
                          order[2]};
    for (int f = 0; f < original.frames; ++f) {
        const auto rotations = come::bvhLocalRotations(original, f);
        float* values = xyz.frame(f);
        for (std::size_t j = 0; j < rotations.size(); ++j) {
            const glm::vec3 e = come::bvhEulerFromQuat(rotations[j], order);
            values[6 * j + 3] = e.x;
            values[6 * j + 4] = e.y;
            values[6 * j + 5] = e.z;
        }
    }
    const auto reread = come::parseBvh(come::formatBvh(xyz), "xyz");
    for (int f = 0; f < original.frames; f += 3) {
        const auto p = come::bvhGlobalPositions(original, f);
        const auto q = come::bvhGlobalPositions(reread, f);
        for (std::size_t j = 0; j < p.size(); ++j)
            EXPECT_LE(glm::length(p[j] - q[j]), 1e-3f) << "frame " << f << " joint " << j;
    }
}

TEST(BvhBandai, ByteMutationsNeverCrash) {
    COME_REQUIRE_BANDAI_CLIPS(dir);
    const std::string text =
        come::readFileLimited(dir / (come::test::bandaiClipNames()[1] + ".bvh"), 1u << 26);
    std::mt19937 rng(12345);
    int parsed = 0, refused = 0;
    const char interesting[] = {'{', '}', '\n', '\r', ' ',  '\t', '-',
                                '.', 'e', '0',  '9',  '\0', 'N',  char(0xff)};
    // COME_BVH_FUZZ_ITERATIONS runs a longer loop by hand (e.g. under COME_SANITIZE).
    const char* env = std::getenv("COME_BVH_FUZZ_ITERATIONS");
    const int trials = env ? std::max(1, std::atoi(env)) : 400;
    const std::size_t hierarchyEnd = text.find("Frame Time") + 40;
    for (int trial = 0; trial < trials; ++trial) {
        std::string m = text;
        const int edits = 1 + static_cast<int>(rng() % 4);
        // Half the trials edit the hierarchy and motion header, where most of the grammar is.
        const bool header = trial % 2 == 0;
        for (int e = 0; e < edits; ++e) {
            const std::size_t at = rng() % (header ? std::min(hierarchyEnd, m.size()) : m.size());
            switch (rng() % 6) {
                case 0:
                    m[at] = static_cast<char>(rng());
                    break;
                case 1:
                    m[at] = interesting[rng() % sizeof interesting];
                    break;
                case 2:
                    m.erase(at, 1 + rng() % 64);
                    break;
                case 3:
                    m.insert(at,
                             std::string(1 + rng() % 8, interesting[rng() % sizeof interesting]));
                    break;
                case 4:
                    m.resize(at);
                    break;
                case 5: {  // duplicate a chunk (lines, braces, numbers)
                    const std::size_t len = std::min<std::size_t>(1 + rng() % 300, m.size() - at);
                    m.insert(rng() % m.size(), m.substr(at, len));
                    break;
                }
            }
            if (m.empty()) m = "H";
        }
        try {
            const auto clip = come::parseBvh(m, "mutant");
            ++parsed;
            ASSERT_EQ(clip.motion.size(),
                      static_cast<std::size_t>(clip.frames) * clip.channelCount());
            if (clip.frames > 0) {
                const auto p = come::bvhGlobalPositions(clip, clip.frames - 1);
                ASSERT_EQ(p.size(), clip.joints.size());
            }
        } catch (const std::runtime_error& e) {
            ++refused;
            const std::string what = e.what();
            ASSERT_EQ(what.rfind("mutant:", 0), 0u) << what;
        }
    }
    EXPECT_EQ(parsed + refused, trials);
    EXPECT_GT(refused, trials / 2);  // most mutations of a strict format are errors
    std::printf("byte mutations: %d parsed, %d refused with an error\n", parsed, refused);
}

}  // namespace
