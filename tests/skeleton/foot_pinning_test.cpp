// Foot pinning on real features (the HumanML3D reference take 012314): writing joints back is
// the exact inverse of jointsFromFeatures; a walk whose root was dragged sideways (what a root
// path fit does to a generated walk) stops skating once pinned, its legs keep their lengths and
// every joint but the knees, ankles and toes is untouched.
#include <gtest/gtest.h>

#include <cmath>

#include "come/skeleton/features.hpp"
#include "come/skeleton/foot_pinning.hpp"
#include "come/skeleton/npy.hpp"
#include "support/shared_dir.hpp"

namespace come {
namespace {

// GMD's measure (eval/foot_skating): toe within 5 cm of the floor in both frames, sliding more
// than 2.5 cm.
int skatingPairs(const JointClip& j) {
    int count = 0;
    for (int f = 1; f < j.frames; ++f)
        for (int toe : {kLeftFoot, kRightFoot}) {
            const glm::vec3 a = j.at(f - 1, toe), b = j.at(f, toe);
            if (a.y < 0.05f && b.y < 0.05f && std::hypot(b.x - a.x, b.z - a.z) > 0.025f) ++count;
        }
    return count;
}

// The take with its root pushed sideways by a wobble of up to 3 cm per frame: the whole body
// slides over its planted feet.
FeatureClip dragged(const FeatureClip& clip) {
    FeatureClip out = clip;
    for (int f = 0; f < out.frames; ++f) {
        const float push = 0.03f * std::sin(0.35f * float(f));
        out.frame(f)[columns::kRootLinearVelocity] += push;
        for (int j = 0; j < kNumJoints; ++j)
            out.frame(f)[columns::kJointVelocities + 3 * j] += push;
    }
    return out;
}

FeatureClip referenceTake(const std::string& path) {
    return readFeatureClip(path);
}

TEST(FootPinning, WritingJointsBackInvertsJointsFromFeatures) {
    COME_REQUIRE_SHARED(path, "data/humanml3d-reference/new_joint_vecs/012314.npy");
    const FeatureClip clip = referenceTake(path);
    FeatureClip rewritten = clip;
    std::vector<int> all;
    for (int j = 1; j < kNumJoints; ++j) all.push_back(j);
    setJointPositions(rewritten, jointsFromFeatures(clip), all);
    double worst = 0.0;
    for (int f = 0; f + 1 < clip.frames; ++f)
        for (int c = 0; c < kFeatureDim; ++c)
            worst = std::max<double>(worst, std::fabs(rewritten.frame(f)[c] - clip.frame(f)[c]));
    EXPECT_LT(worst, 2e-4) << "ric and local velocities must follow HumanML3D's convention";
    for (int c = 0; c < kFeatureDim; ++c)
        if (c < columns::kJointVelocities || c >= columns::kFootContacts)
            EXPECT_NEAR(rewritten.frame(clip.frames - 1)[c], clip.frame(clip.frames - 1)[c], 2e-4);
}

TEST(FootPinning, PinnedFeetStopSkatingAndLegsKeepTheirLengths) {
    COME_REQUIRE_SHARED(path, "data/humanml3d-reference/new_joint_vecs/012314.npy");
    const FeatureClip slid = dragged(referenceTake(path));
    const JointClip before = jointsFromFeatures(slid);
    FootPinReport report;
    const FeatureClip pinned = pinPlantedFeet(slid, {}, &report);
    const JointClip after = jointsFromFeatures(pinned);
    const int skatingBefore = skatingPairs(before), skatingAfter = skatingPairs(after);
    EXPECT_GT(skatingBefore, 10) << "the dragged take should skate";
    EXPECT_LE(skatingAfter * 3, skatingBefore) << before.frames << " frames";
    EXPECT_GT(report.pinnedFrames[0] + report.pinnedFrames[1], before.frames / 2);
    EXPECT_GT(report.maxCorrection, 0.01f);
    EXPECT_LT(report.maxCorrection, 0.3f);
    for (int f = 0; f < after.frames; ++f) {
        for (int side = 0; side < 2; ++side) {
            const int hip = side ? kRightHip : kLeftHip, knee = side ? kRightKnee : kLeftKnee,
                      ankle = side ? kRightAnkle : kLeftAnkle;
            EXPECT_NEAR(glm::distance(after.at(f, hip), after.at(f, knee)),
                        glm::distance(before.at(f, hip), before.at(f, knee)), 1e-3)
                << "thigh, frame " << f;
            EXPECT_NEAR(glm::distance(after.at(f, knee), after.at(f, ankle)),
                        glm::distance(before.at(f, knee), before.at(f, ankle)), 1e-3)
                << "shin, frame " << f;
        }
        for (int j = 0; j < kNumJoints; ++j) {
            if (j == kLeftKnee || j == kRightKnee || j == kLeftAnkle || j == kRightAnkle ||
                j == kLeftFoot || j == kRightFoot)
                continue;
            ASSERT_LT(glm::distance(after.at(f, j), before.at(f, j)), 1e-5)
                << "joint " << j << " moved at frame " << f;
        }
        for (int toe : {kLeftFoot, kRightFoot})
            EXPECT_NEAR(after.at(f, toe).y, before.at(f, toe).y, 1e-5) << "heights stay";
    }
    for (int c = columns::kFootContacts; c < kFeatureDim; ++c)
        EXPECT_EQ(pinned.frame(5)[c], slid.frame(5)[c]) << "contacts stay";
}

TEST(FootPinning, ARealTakeIsBarelyChanged) {
    COME_REQUIRE_SHARED(path, "data/humanml3d-reference/new_joint_vecs/012314.npy");
    const FeatureClip clip = referenceTake(path);
    FootPinReport report;
    const JointClip after = jointsFromFeatures(pinPlantedFeet(clip, {}, &report));
    const JointClip before = jointsFromFeatures(clip);
    EXPECT_LE(skatingPairs(after), skatingPairs(before));
    // The blend into a contact pulls the last swing frames towards the landing point, at most
    // about a step's length.
    EXPECT_LT(report.maxCorrection, 0.25f);
}

}  // namespace
}  // namespace come
