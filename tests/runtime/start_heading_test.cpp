// Start headings (runtime/start_heading, come/skeleton/heading) without a model: the turn about
// +Y, where a request's path starts, and the heading that lines a prompt's own motion up with
// it (forward, sideways or backwards).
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

TEST(StartHeading, PathStartIsWhereADrawnPathFirstPassesAMetre) {
    const int frames = 120;
    // 5 cm per frame along +X: 1 m at frame 20.
    auto start = pathStart(line(0.05f, 0.0f, frames), frames);
    ASSERT_TRUE(start);
    EXPECT_EQ(start->frame, 20);
    EXPECT_NEAR(start->ground.x, 1.0f, 1e-5f);
    // Guide-only frames count; a path keyed on every other frame is still drawn.
    PelvisTrajectory everyOther = line(0.05f, 0.0f, frames, kTrajectoryGuide);
    for (size_t f = 1; f < everyOther.mask.size(); f += 2) everyOther.mask[f] = 0;
    start = pathStart(everyOther, frames);
    ASSERT_TRUE(start);
    EXPECT_EQ(start->frame, 20);
    // Scattered keyframes, a path that stays within 1 m or reaches it only after 2 s, frames
    // past the clip, no trajectory: no start (the clip faces +Z).
    PelvisTrajectory keyframes = line(0.05f, 0.0f, frames, 0);
    keyframes.mask[0] = keyframes.mask[10] = keyframes.mask[30] = kTrajectoryExact;
    EXPECT_FALSE(pathStart(keyframes, frames));
    EXPECT_FALSE(pathStart(line(0.008f, 0.0f, frames), frames));
    EXPECT_FALSE(pathStart(line(0.02f, 0.0f, frames), frames));  // 1 m at frame 50
    EXPECT_FALSE(pathStart(line(0.05f, 0.0f, frames), 15));
    EXPECT_FALSE(pathStart(std::nullopt, frames));
}

TEST(StartHeading, AlignedHeadingPutsThePromptsOwnMotionOnThePath) {
    const PathStart diagonal{24, {0.8f, 0.8f}};
    // A walk straight forward faces the path: 45 degrees; one drifting 10 degrees to the right
    // (-X) starts 10 degrees further left, so that it drifts onto the path.
    EXPECT_NEAR(alignedHeading(diagonal, {0.0f, 1.2f}), 0.25f * kPi, 1e-5f);
    const float drift = -10.0f * kPi / 180.0f;
    EXPECT_NEAR(alignedHeading(diagonal, {1.2f * std::sin(drift), 1.2f * std::cos(drift)}),
                0.25f * kPi - drift, 1e-5f);
    // A backwards walk turns its back to it; a sidestep to the left (+X) its side.
    EXPECT_NEAR(alignedHeading(diagonal, {0.0f, -1.2f}), wrapHeading(0.25f * kPi - kPi), 1e-5f);
    EXPECT_NEAR(alignedHeading(diagonal, {1.2f, 0.0f}), -0.25f * kPi, 1e-5f);
    // Whatever is turned by the heading lands on the path's start direction.
    const glm::vec3 turned =
        turnedBy(glm::vec3(0.7f, 0.0f, 0.9f), alignedHeading(diagonal, {0.7f, 0.9f}));
    EXPECT_NEAR(headingOf(turned.x, turned.z), 0.25f * kPi, 1e-5f);
    // A motion that stays in place faces the path.
    EXPECT_NEAR(alignedHeading(diagonal, {0.1f, -0.1f}), 0.25f * kPi, 1e-5f);
}
