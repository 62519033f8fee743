// The viewer's trajectory tool: what a drawn stroke or placed keyframes ask the generator for.
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include "trajectory_tool.hpp"

using come::viewer::TrajectoryTool;

TEST(TrajectoryTool, AStrokeBegunAwayFromTheCharacterStartsAtTheOrigin) {
    // The clip's first frame is at the origin: a stroke drawn 2 m to the side leads there first,
    // so frame 0 asks for no jump; points closer than 5 cm to the last are dropped.
    TrajectoryTool tool;
    tool.addPoint({2.0f, 0.0f, 0.0f}, 0.0f);
    tool.addPoint({2.01f, 0.0f, 0.0f}, 0.0f);
    tool.addPoint({2.0f, 0.0f, 2.0f}, 0.0f);
    ASSERT_EQ(tool.points().size(), 3u);
    EXPECT_EQ(tool.points()[0].position, glm::vec3(0.0f));
    const auto path = tool.constraint(41);
    ASSERT_TRUE(path.has_value());
    ASSERT_EQ(path->positions.size(), 41u);
    EXPECT_EQ(path->mask[0], 1);
    EXPECT_NEAR(path->positions[0].x, 0.0f, 1e-6);
    EXPECT_NEAR(path->positions[0].z, 0.0f, 1e-6);
    EXPECT_NEAR(path->positions[0].y, TrajectoryTool::kPelvisHeight, 1e-6);
    // Constant speed along 4 m of path: frame 20 is at the corner, the last frame at the end.
    EXPECT_NEAR(
        glm::length(path->positions[20] - glm::vec3(2.0f, TrajectoryTool::kPelvisHeight, 0.0f)),
        0.0f, 1e-4);
    EXPECT_NEAR(
        glm::length(path->positions[40] - glm::vec3(2.0f, TrajectoryTool::kPelvisHeight, 2.0f)),
        0.0f, 1e-4);

    // A stroke begun at the character gets no extra point.
    TrajectoryTool here;
    here.addPoint({0.02f, 0.0f, 0.0f}, 0.0f);
    here.addPoint({0.0f, 0.0f, 1.0f}, 0.0f);
    EXPECT_EQ(here.points().size(), 2u);
}

TEST(TrajectoryTool, KeyframesConstrainTheirFramesOnly) {
    TrajectoryTool tool;
    tool.mode = TrajectoryTool::Mode::kKeyframes;
    tool.addPoint({1.0f, 0.0f, 1.0f}, 1.0f);
    tool.addPoint({0.0f, 0.0f, 2.0f}, 0.5f);
    ASSERT_EQ(tool.points().size(), 2u);
    EXPECT_FLOAT_EQ(tool.points()[0].time, 0.5f) << "kept in time order";
    const auto path = tool.constraint(40);
    ASSERT_TRUE(path.has_value());
    int constrained = 0;
    for (uint8_t m : path->mask) constrained += m != 0;
    EXPECT_EQ(constrained, 2);
    EXPECT_EQ(path->mask[10], 1);
    EXPECT_EQ(path->mask[20], 1);
    EXPECT_FALSE(tool.constraint(10).has_value()) << "both keyframes lie past a 10-frame clip";
}
