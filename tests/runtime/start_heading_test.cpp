// Start headings (runtime/start_heading, come/skeleton/heading) without a model: the turn about
// +Y, where a request's path starts, and the heading that lines a prompt's own motion up with
// it (forward, sideways or backwards to the nearest quarter turn).
#include <gtest/gtest.h>

#include <cmath>

#include "come/skeleton/heading.hpp"
#include "runtime/start_heading.hpp"

using namespace come;

namespace {

constexpr float kPi = 3.14159265358979f;

PelvisTrajectory line(float dx, float dz, int frames, uint8_t mask = kTrajectoryExact) {
    PelvisTrajectory t;
    for (int f = 0; f < frames; ++f) {
        t.positions.emplace_back(dx * float(f), 0.93f, dz * float(f));
        t.mask.push_back(mask);
    }
    return t;
}

}  // namespace

TEST(StartHeading, HeadingsAndTurnsAgree) {
    EXPECT_FLOAT_EQ(headingOf(0.0f, 1.0f), 0.0f);
    EXPECT_FLOAT_EQ(headingOf(1.0f, 0.0f), 0.5f * kPi);
    EXPECT_FLOAT_EQ(headingOf(0.0f, -1.0f), kPi);  // (-pi, pi]: back is +pi
    EXPECT_FLOAT_EQ(wrapHeading(-kPi), kPi);
    EXPECT_NEAR(wrapHeading(2.5f * kPi), 0.5f * kPi, 1e-5f);
    // +Z turned by a heading points where headingOf says, for every quarter and between.
    for (float h : {0.3f, 0.5f * kPi, -2.0f, kPi}) {
        const glm::vec3 p = turnedBy(glm::vec3(0.0f, 0.7f, 2.0f), h);
        EXPECT_NEAR(wrapHeading(headingOf(p.x, p.z) - h), 0.0f, 1e-5f) << h;
        EXPECT_FLOAT_EQ(p.y, 0.7f);
        EXPECT_NEAR(std::hypot(p.x, p.z), 2.0f, 1e-5f);
        const glm::vec3 back = turnedBy(p, -h);
        EXPECT_NEAR(back.x, 0.0f, 1e-5f);
        EXPECT_NEAR(back.z, 2.0f, 1e-5f);
    }
    JointClip clip(2);
    clip.at(1, kPelvis) = {1.0f, 0.9f, 0.0f};
    const JointClip turned = turnedBy(clip, 0.5f * kPi);  // +X goes to -Z
    EXPECT_NEAR(turned.at(1, kPelvis).x, 0.0f, 1e-6f);
    EXPECT_NEAR(turned.at(1, kPelvis).z, -1.0f, 1e-6f);
}

TEST(StartHeading, WorldTargetsTurnBodyTargetsStay) {
    JointTarget world, body;
    world.position = body.position = {0.0f, 1.5f, 1.0f};
    body.space = TargetSpace::kBody;
    const auto turned = turnedBy(std::vector<JointTarget>{world, body}, 0.5f * kPi);
    EXPECT_NEAR(turned[0].position.x, 1.0f, 1e-6f);
    EXPECT_NEAR(turned[0].position.z, 0.0f, 1e-6f);
    EXPECT_EQ(turned[1].position, body.position);
    const PelvisTrajectory path = turnedBy(line(0.0f, 0.1f, 10), kPi);
    EXPECT_NEAR(path.positions[9].z, -0.9f, 1e-5f);
    EXPECT_EQ(path.mask, line(0.0f, 0.1f, 10).mask);
}

TEST(StartHeading, PathStartIsTheFirstConstrainedFrameHalfAMetreOut) {
    const int frames = 120;
    // 5 cm per frame along +X: 0.5 m at frame 10.
    auto start = pathStart(line(0.05f, 0.0f, frames), {}, frames);
    ASSERT_TRUE(start);
    EXPECT_EQ(start->frame, 10);
    EXPECT_NEAR(start->ground.x, 0.5f, 1e-5f);
    // Unconstrained frames do not count; guide-only frames do.
    PelvisTrajectory sparse = line(0.05f, 0.0f, frames, 0);
    sparse.mask[40] = kTrajectoryGuide;
    start = pathStart(sparse, {}, frames);
    ASSERT_TRUE(start);
    EXPECT_EQ(start->frame, 40);
    // A world-space pelvis waypoint counts when it comes first; other joints and body-space
    // pelvis targets do not.
    JointTarget waypoint;
    waypoint.frame = 30;
    waypoint.position = {0.0f, 0.9f, -2.0f};
    JointTarget wrist = waypoint, bodyPelvis = waypoint;
    wrist.joint = kRightWrist;
    wrist.frame = 5;
    bodyPelvis.space = TargetSpace::kBody;
    bodyPelvis.frame = 6;
    start = pathStart(sparse, {wrist, bodyPelvis, waypoint}, frames);
    ASSERT_TRUE(start);
    EXPECT_EQ(start->frame, 30);
    // A path that stays within 0.5 m, or frames past the clip: no start.
    EXPECT_FALSE(pathStart(line(0.004f, 0.0f, frames), {}, frames));
    EXPECT_FALSE(pathStart(sparse, {}, 40));
    EXPECT_FALSE(pathStart(std::nullopt, {wrist}, frames));
}

TEST(StartHeading, AlignedHeadingTakesThePromptsWayToTheNearestQuarter) {
    const PathStart diagonal{12, {0.4f, 0.4f}};
    // A walk forward (drifting 10 degrees) faces the path: 45 degrees.
    EXPECT_NEAR(alignedHeading(diagonal, {0.1f, 0.6f}), 0.25f * kPi, 1e-5f);
    // A backwards walk turns its back to it; a sidestep to the left (+X) its side.
    EXPECT_NEAR(alignedHeading(diagonal, {0.05f, -0.6f}), wrapHeading(0.25f * kPi - kPi), 1e-5f);
    EXPECT_NEAR(alignedHeading(diagonal, {0.6f, 0.05f}), -0.25f * kPi, 1e-5f);
    // A motion that stays in place faces the path.
    EXPECT_NEAR(alignedHeading(diagonal, {0.1f, -0.1f}), 0.25f * kPi, 1e-5f);
}
