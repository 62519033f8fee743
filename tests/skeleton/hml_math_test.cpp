// Quaternion/6D helpers, normalization statistics, mirroring and input validation, on
// synthetic inputs with hand-computed answers.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "come/skeleton/features.hpp"
#include "come/skeleton/mirror.hpp"
#include "come/skeleton/normalization.hpp"
#include "come/skeleton/npy.hpp"
#include "come/skeleton/quaternion.hpp"
#include "support/shared_dir.hpp"

namespace {

using come::Quat;
using come::Vec3;

TEST(Quaternion, MatchesGlmAndHumanML3DConventions) {
    const glm::quat a = glm::normalize(glm::quat(0.9f, 0.1f, -0.3f, 0.2f));
    const glm::quat b = glm::normalize(glm::quat(0.2f, 0.7f, 0.1f, -0.4f));
    const glm::quat ab = come::qmul(a, b), ref = a * b;
    EXPECT_NEAR(ab.w, ref.w, 1e-6f);
    EXPECT_NEAR(ab.x, ref.x, 1e-6f);
    EXPECT_NEAR(ab.y, ref.y, 1e-6f);
    EXPECT_NEAR(ab.z, ref.z, 1e-6f);
    const glm::vec3 v(0.3f, -1.2f, 2.0f);
    const glm::vec3 r = come::qrot(a, v), rr = a * v;
    EXPECT_NEAR(glm::length(r - rr), 0.0f, 1e-6f);
    EXPECT_NEAR(glm::length(come::qrot(come::qinv(a), r) - v), 0.0f, 1e-5f);

    // qbetween takes a onto b's direction; +X onto +Z is -90 degrees about Y.
    const glm::quat q = come::qbetween(glm::vec3(1, 0, 0), glm::vec3(0, 0, 3));
    EXPECT_NEAR(glm::length(come::qrot(q, glm::vec3(1, 0, 0)) - glm::vec3(0, 0, 1)), 0, 1e-6f);
    EXPECT_NEAR(q.w, std::sqrt(0.5f), 1e-6f);
    EXPECT_NEAR(q.y, -std::sqrt(0.5f), 1e-6f);

    // HumanML3D's yaw quaternion (cos a, 0, sin a, 0) turns by 2a.
    const glm::vec3 z = come::qrot(come::qYawHalfAngle(0.25f * 3.14159265f), glm::vec3(0, 0, 1));
    EXPECT_NEAR(z.x, 1.0f, 1e-6f);
    EXPECT_NEAR(z.z, 0.0f, 1e-6f);
}

TEST(Quaternion, Cont6dLayoutAndRoundTrip) {
    const glm::quat q = glm::normalize(glm::quat(0.5f, -0.4f, 0.6f, 0.3f));
    float c6[6];
    come::quatToCont6d(q, c6);
    const glm::mat3 m = glm::mat3_cast(q);
    // [R00, R10, R20, R01, R11, R21]: the first column, then the second.
    for (int r = 0; r < 3; ++r) {
        EXPECT_NEAR(c6[r], m[0][r], 1e-6f);
        EXPECT_NEAR(c6[3 + r], m[1][r], 1e-6f);
    }
    const glm::mat3 back = come::cont6dToMatrix(c6);
    for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r) EXPECT_NEAR(back[c][r], m[c][r], 1e-6f);
    const glm::quat q2 = come::cont6dToQuat(c6);
    EXPECT_NEAR(std::fabs(glm::dot(q, q2)), 1.0f, 1e-6f);
    // Gram-Schmidt repairs a non-orthonormal 6D vector.
    const float skew[6] = {2, 0, 0, 1, 1, 0};
    const glm::mat3 s = come::cont6dToMatrix(skew);
    EXPECT_NEAR(glm::length(s[0] - glm::vec3(1, 0, 0)), 0, 1e-6f);
    EXPECT_NEAR(glm::length(s[1] - glm::vec3(0, 1, 0)), 0, 1e-6f);
    // Near-180-degree rotations survive the matrix -> quaternion step.
    const glm::quat flip = glm::normalize(glm::quat(1e-4f, 0.0f, 1.0f, 0.0f));
    come::quatToCont6d(flip, c6);
    EXPECT_NEAR(std::fabs(glm::dot(come::cont6dToQuat(c6), flip)), 1.0f, 1e-5f);
}

TEST(Quaternion, QfixMakesSequencesContinuous) {
    std::vector<glm::quat> q = {glm::quat(1, 0, 0, 0), glm::quat(-0.99f, -0.1f, 0, 0),
                                glm::quat(-0.98f, -0.2f, 0, 0), glm::quat(0.97f, 0.3f, 0, 0)};
    come::qfix(q.data(), 4);
    for (const auto& x : q) EXPECT_GT(x.w, 0.0f);
}

TEST(Normalization, GroupAveragedStdOnSyntheticData) {
    // Two clips, three frames total. Column k takes values {0, 1, 2} * (k + 1) in group-local
    // patterns, so each column's population std is sqrt(2/3) * (k + 1).
    come::FeatureClip a(2), b(1);
    for (int k = 0; k < come::kFeatureDim; ++k) {
        a.frame(0)[k] = 0.0f;
        a.frame(1)[k] = 1.0f * (k + 1);
        b.frame(0)[k] = 2.0f * (k + 1);
    }
    const come::NormalizationStats s = come::computeNormalizationStats({&a, &b});
    ASSERT_EQ(s.mean.size(), 263u);
    const double c = std::sqrt(2.0 / 3.0);
    for (int k = 0; k < come::kFeatureDim; ++k) EXPECT_NEAR(s.mean[k], k + 1.0, 1e-4);
    // Group {start, count}: mean of (k + 1) over the group is start + (count + 1) / 2.
    for (const auto& [start, count] : come::columns::kGroups)
        for (int k = start; k < start + count; ++k)
            EXPECT_NEAR(s.std[k], c * (start + (count + 1) / 2.0), 1e-4) << "column " << k;
    EXPECT_NEAR(s.std[0], c * 1, 1e-5);        // {0,1}: column 0 alone
    EXPECT_NEAR(s.std[1], c * 2.5, 1e-5);      // {1,2}: columns 1, 2 -> (2 + 3) / 2
    EXPECT_NEAR(s.std[259], c * 261.5, 1e-4);  // feet: (260 + 261 + 262 + 263) / 4

    come::FeatureClip n = a;
    come::normalize(n, s);
    EXPECT_NEAR(n.frame(0)[1], (0.0 - 2.0) / (c * 2.5), 1e-5);
    come::denormalize(n, s);
    for (size_t i = 0; i < n.values.size(); ++i) EXPECT_NEAR(n.values[i], a.values[i], 1e-3);

    const auto dir = come::test::scratchDir("norm_stats");
    come::saveNormalizationStats(s, dir);
    const come::NormalizationStats loaded =
        come::loadNormalizationStats(dir / "Mean.npy", dir / "Std.npy");
    EXPECT_EQ(loaded.mean, s.mean);
    EXPECT_EQ(loaded.std, s.std);
    EXPECT_THROW(come::computeNormalizationStats({}), std::runtime_error);
    // A zero std (constant column) cannot be loaded: it would divide by zero.
    come::NormalizationStats zero = s;
    zero.std[7] = 0.0f;
    come::saveNormalizationStats(zero, dir / "z");
    EXPECT_THROW(come::loadNormalizationStats(dir / "z" / "Mean.npy", dir / "z" / "Std.npy"),
                 std::runtime_error);
}

TEST(Mirror, CaptionsSwapLeftAndRight) {
    EXPECT_EQ(come::mirrorCaption("a person waves the left hand then turns right"),
              "a person waves the right hand then turns left");
    EXPECT_EQ(come::mirrorCaption("Left-hand raise, RIGHT leg kick, leftward step"),
              "Right-hand raise, LEFT leg kick, rightward step");
    EXPECT_EQ(come::mirrorCaption("bright upright man walks straight"),
              "bright upright man walks straight");
    EXPECT_EQ(come::mirrorCaption("left/ADJ hand/NOUN#0.0#0.0"), "right/ADJ hand/NOUN#0.0#0.0");
}

TEST(Mirror, JointsSwapSidesAndNegateX) {
    come::JointClip j(1);
    for (int k = 0; k < come::kNumJoints; ++k) j.at(0, k) = glm::vec3(k + 1, 2 * k, -k);
    const come::JointClip m = come::mirrorJoints(j);
    EXPECT_EQ(m.at(0, come::kLeftHip),
              glm::vec3(-(come::kRightHip + 1), 2 * come::kRightHip, -come::kRightHip));
    EXPECT_EQ(m.at(0, come::kPelvis), glm::vec3(-1, 0, 0));
    EXPECT_EQ(come::mirrorJoints(m).positions, j.positions);
}

TEST(Features, RejectsUnusableInput) {
    come::JointClip one(1);
    EXPECT_THROW(come::featuresFromJoints(one), std::runtime_error);
    come::JointClip flat(3);  // every joint at the origin: no bones, no facing direction
    EXPECT_THROW(come::featuresFromJoints(flat), std::runtime_error);
    come::JointClip bad(2);
    for (int t = 0; t < 2; ++t)
        for (int k = 0; k < come::kNumJoints; ++k) bad.at(t, k) = glm::vec3(k, k * 0.5f, t);
    bad.at(1, 3).y = std::nanf("");
    EXPECT_THROW(come::featuresFromJoints(bad), std::runtime_error);
    come::FeatureClip f(2);
    f.values.pop_back();
    EXPECT_THROW(come::jointsFromFeatures(f), std::runtime_error);
    come::FeatureClip g(2);
    g.frame(1)[4] = std::nanf("");
    EXPECT_THROW(come::jointsFromRotations(g), std::runtime_error);
}

TEST(Features, RootRecoveryIntegratesVelocities) {
    // Constant forward speed 0.1 m/frame in the root frame and a constant turn: the root
    // travels along a circle and the heading turns by 2 * 0.05 rad per frame.
    come::FeatureClip f(4);
    for (int t = 0; t < 4; ++t) {
        f.frame(t)[0] = 0.05f;
        f.frame(t)[2] = 0.1f;
        f.frame(t)[3] = 0.9f;
    }
    std::vector<glm::quat> rot;
    std::vector<glm::vec3> pos;
    come::recoverRoot(f, rot, pos);
    EXPECT_EQ(pos[0], glm::vec3(0, 0.9f, 0));
    EXPECT_NEAR(pos[1].z, 0.1f * std::cos(0.1f), 1e-6f);
    EXPECT_NEAR(pos[1].x, -0.1f * std::sin(0.1f), 1e-6f);  // qinv(yaw) applied
    EXPECT_NEAR(rot[3].y, std::sin(0.15f), 1e-6f);
}

}  // namespace
