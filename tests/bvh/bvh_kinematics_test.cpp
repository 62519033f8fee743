// Forward kinematics against hand-computed poses: channel orders, 0/3/6-channel joints,
// position channels replacing OFFSET, several roots, and the Euler conversion round trip.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <string>

#include "come/skeleton/bvh.hpp"

namespace {

using come::BvhChannel;

void expectNear(const glm::vec3& a, const glm::vec3& b, float tol = 1e-4f) {
    EXPECT_NEAR(a.x, b.x, tol);
    EXPECT_NEAR(a.y, b.y, tol);
    EXPECT_NEAR(a.z, b.z, tol);
}

// Root with the given rotation channels and one child 1 unit along +Z; one frame of `angles`.
come::BvhClip twoJoints(const std::string& channels, const std::string& values) {
    const int n = static_cast<int>(std::count(channels.begin(), channels.end(), ' ')) + 1;
    const std::string text = "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS " + std::to_string(n) +
                             " " + channels +
                             "\n JOINT b\n {\n  OFFSET 0 0 1\n  CHANNELS 0\n  End Site\n  {\n   "
                             "OFFSET 0 0 2\n  }\n }\n}\nMOTION\nFrames: 1\nFrame Time: 0.5\n" +
                             values + "\n";
    return come::parseBvh(text, "two");
}

TEST(BvhKinematics, ChannelOrderIsIntrinsicInListedOrder) {
    // R = Rx(90) Ry(90): Ry(90) takes +Z to +X, which Rx(90) leaves alone.
    auto xy = twoJoints("Xrotation Yrotation", "90 90");
    expectNear(come::bvhGlobalPositions(xy, 0)[1], {1, 0, 0});
    // R = Ry(90) Rx(90): Rx(90) takes +Z to -Y, which Ry(90) leaves alone.
    auto yx = twoJoints("Yrotation Xrotation", "90 90");
    expectNear(come::bvhGlobalPositions(yx, 0)[1], {0, -1, 0});
    // End Site is 2 further along the child's +Z (child has no rotation of its own).
    expectNear(come::bvhEndSitePositions(yx, 0)[1], {0, -3, 0});
    // Zrotation alone: +Z is on the axis.
    auto z = twoJoints("Zrotation", "37");
    expectNear(come::bvhGlobalPositions(z, 0)[1], {0, 0, 1});
}

// Independent reference: 3x3 matrices built from sines and cosines, multiplied in order.
using Mat = std::array<std::array<double, 3>, 3>;
Mat axisMatrix(int axis, double degrees) {
    const double r = degrees * 3.14159265358979323846 / 180.0, c = std::cos(r), s = std::sin(r);
    Mat m{};
    const int i = (axis + 1) % 3, j = (axis + 2) % 3;
    m[axis][axis] = 1;
    m[i][i] = c;
    m[i][j] = -s;
    m[j][i] = s;
    m[j][j] = c;
    return m;
}
Mat multiply(const Mat& a, const Mat& b) {
    Mat m{};
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            for (int k = 0; k < 3; ++k) m[r][c] += a[r][k] * b[k][c];
    return m;
}

TEST(BvhKinematics, AllSixOrdersMatchMatrixProducts) {
    const char* names[3] = {"Xrotation", "Yrotation", "Zrotation"};
    int perm[3] = {0, 1, 2};
    const double angles[3] = {31.0, -47.0, 112.0};
    int orders = 0;
    do {
        const std::string channels =
            std::string(names[perm[0]]) + " " + names[perm[1]] + " " + names[perm[2]];
        auto clip = twoJoints(channels, "31 -47 112");
        const Mat m =
            multiply(multiply(axisMatrix(perm[0], angles[0]), axisMatrix(perm[1], angles[1])),
                     axisMatrix(perm[2], angles[2]));
        const glm::quat q = come::bvhLocalRotations(clip, 0)[0];
        for (int axis = 0; axis < 3; ++axis) {
            glm::vec3 e(0.0f);
            e[axis] = 1.0f;
            const glm::vec3 got = q * e;
            for (int r = 0; r < 3; ++r) EXPECT_NEAR(got[r], m[r][axis], 1e-5) << channels;
        }
        // The child at +Z lands on the matrix's third column.
        expectNear(come::bvhGlobalPositions(clip, 0)[1], glm::vec3(m[0][2], m[1][2], m[2][2]));
        ++orders;
    } while (std::next_permutation(perm, perm + 3));
    EXPECT_EQ(orders, 6);
}

TEST(BvhKinematics, PositionChannelsReplaceOffsetPerAxis) {
    const std::string text =
        "HIERARCHY\n"
        "ROOT hips\n{\n OFFSET 5 5 5\n CHANNELS 6 Xposition Yposition Zposition Zrotation "
        "Xrotation "
        "Yrotation\n"
        " JOINT spine\n {\n  OFFSET 0 10 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n"
        "  JOINT slider\n  {\n   OFFSET 1 2 3\n   CHANNELS 1 Yposition\n"
        "   End Site\n   {\n    OFFSET 0 0 0\n   }\n  }\n }\n"
        " JOINT fixed\n {\n  OFFSET 4 0 0\n  End Site\n  {\n   OFFSET 0 1 0\n  }\n }\n}\n"
        "MOTION\nFrames: 2\nFrame Time: 0.1\n"
        "1 2 3 0 0 0 0 0 0 7\n"
        "1 2 3 90 0 0 0 0 0 7\n";
    const auto clip = come::parseBvh(text, "mixed");
    ASSERT_EQ(clip.joints.size(), 4u);
    EXPECT_EQ(clip.channelCount(), 10);
    EXPECT_TRUE(clip.joints[3].channels.empty());  // no CHANNELS line at all
    EXPECT_EQ(clip.channelStarts(), (std::vector<int>{0, 6, 9, 10, 10}));
    auto p = come::bvhGlobalPositions(clip, 0);
    expectNear(p[0], {1, 2, 3});  // position channels, not OFFSET 5 5 5
    expectNear(p[1], {1, 12, 3});
    expectNear(p[2], {2, 19, 6});  // OFFSET x and z kept, y replaced by 7
    expectNear(p[3], {5, 2, 3});
    // Frame 1: root turns 90 degrees about Z: local +Y goes to -X, +X to +Y.
    p = come::bvhGlobalPositions(clip, 1);
    expectNear(p[0], {1, 2, 3});
    expectNear(p[1], {-9, 2, 3});
    expectNear(p[2], {-16, 3, 6});
    expectNear(p[3], {1, 6, 3});
    expectNear(come::bvhEndSitePositions(clip, 1)[3], {0, 6, 3});
}

TEST(BvhKinematics, SeveralRootsAreIndependent) {
    const std::string text =
        "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Zposition\n"
        " End Site\n {\n  OFFSET 0 1 0\n }\n}\n"
        "ROOT b\n{\n OFFSET 10 0 0\n CHANNELS 1 Yrotation\n JOINT c\n {\n  OFFSET 0 0 2\n }\n}\n"
        "MOTION\nFrames: 1\nFrame Time: 0.04\n1 1 1 90\n";
    const auto clip = come::parseBvh(text, "roots");
    ASSERT_EQ(clip.joints.size(), 3u);
    EXPECT_EQ(clip.joints[0].parent, -1);
    EXPECT_EQ(clip.joints[1].parent, -1);
    EXPECT_EQ(clip.joints[2].parent, 1);
    const auto p = come::bvhGlobalPositions(clip, 0);
    expectNear(p[0], {1, 1, 1});
    expectNear(p[1], {10, 0, 0});
    expectNear(p[2], {12, 0, 0});  // Ry(90) takes +Z to +X
    // The writer keeps both roots.
    const auto again = come::parseBvh(come::formatBvh(clip), "roots-again");
    ASSERT_EQ(again.joints.size(), 3u);
    EXPECT_EQ(again.joints[1].parent, -1);
    EXPECT_EQ(again.joints[2].name, "c");
    expectNear(come::bvhGlobalPositions(again, 0)[2], {12, 0, 0});
}

TEST(BvhKinematics, EulerRoundTripEveryOrder) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> angle(-179.0f, 179.0f), mid(-89.0f, 89.0f);
    BvhChannel order[3] = {BvhChannel::Xrotation, BvhChannel::Yrotation, BvhChannel::Zrotation};
    int orders = 0;
    do {
        for (int trial = 0; trial < 200; ++trial) {
            float a[3] = {angle(rng), mid(rng), angle(rng)};
            if (trial == 0) a[1] = 90.0f;  // gimbal lock
            if (trial == 1) a[1] = -90.0f;
            const glm::quat q = come::bvhQuatFromEuler(a, order);
            const glm::vec3 e = come::bvhEulerFromQuat(q, order);
            const float back[3] = {e.x, e.y, e.z};
            const glm::quat r = come::bvhQuatFromEuler(back, order);
            EXPECT_GT(std::fabs(glm::dot(q, r)), 1.0f - 1e-6f);
            if (trial > 1) {
                EXPECT_NEAR(e.x, a[0], 0.02f);
                EXPECT_NEAR(e.y, a[1], 0.02f);
                EXPECT_NEAR(e.z, a[2], 0.02f);
            }
        }
        ++orders;
    } while (std::next_permutation(order, order + 3));
    EXPECT_EQ(orders, 6);
    const BvhChannel bad[3] = {BvhChannel::Xrotation, BvhChannel::Xrotation, BvhChannel::Zrotation};
    EXPECT_THROW(come::bvhEulerFromQuat(glm::quat(1, 0, 0, 0), bad), std::invalid_argument);
}

TEST(BvhKinematics, FrameOutOfRangeThrows) {
    auto clip = twoJoints("Zrotation", "10");
    EXPECT_THROW(come::bvhGlobalPositions(clip, 1), std::out_of_range);
    EXPECT_THROW(come::bvhGlobalPositions(clip, -1), std::out_of_range);
    clip.motion.push_back(1.0f);  // inconsistent hand-made clip
    EXPECT_THROW(come::bvhGlobalPositions(clip, 0), std::runtime_error);
}

}  // namespace
