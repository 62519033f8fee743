// The differentiable pelvis path equals the skeleton library's HumanML3D root recovery on a
// real reference clip, and its gradient reaches the velocity columns.
#include <gtest/gtest.h>

#include "come/skeleton/features.hpp"
#include "come/skeleton/mirror.hpp"
#include "come/skeleton/npy.hpp"
#include "model/root_trajectory.hpp"
#include "model_test_util.hpp"
#include "support/shared_dir.hpp"

using namespace come;

TEST(RootTrajectory, MatchesRecoverRootOnReferenceClips) {
    COME_REQUIRE_SHARED(clipPath, "data/humanml3d-reference/new_joint_vecs/012314.npy");
    const FeatureClip a = readFeatureClip(clipPath);
    const FeatureClip b = mirrorFeatures(a);  // turns the other way: exercises the rotation sign
    const auto positions = model::rootPositionsFromFeatures(
        torch::cat({model::test::featuresAsTensor(a), model::test::featuresAsTensor(b)}));
    ASSERT_EQ(positions.sizes(), (std::vector<int64_t>{2, a.frames, 3}));
    double travelled = 0.0;
    for (int c = 0; c < 2; ++c) {
        std::vector<glm::quat> rotation;
        std::vector<glm::vec3> root;
        recoverRoot(c == 0 ? a : b, rotation, root);
        for (int t = 0; t < a.frames; ++t)
            for (int k = 0; k < 3; ++k)
                EXPECT_NEAR(positions[c][t][k].item<float>(), root[size_t(t)][k], 2e-4)
                    << "clip " << c << " frame " << t << " axis " << k;
        travelled = std::max<double>(travelled, glm::length(root.back() - root.front()));
    }
    EXPECT_GT(travelled, 0.05) << "the reference clip should move the pelvis";
}

TEST(RootTrajectory, GradientReachesVelocities) {
    auto features = torch::zeros({1, 10, kFeatureDim});
    features.select(2, 0).fill_(0.1);  // turning
    features.select(2, 2).fill_(0.05);
    features.set_requires_grad(true);
    const auto p = model::rootPositionsFromFeatures(features);
    p.select(1, 9).select(1, 0).backward();
    const auto g = features.grad();
    EXPECT_GT(g.select(2, 0).abs().sum().item<float>(), 0.0f);
    EXPECT_GT(g.select(2, 1).abs().sum().item<float>(), 0.0f);
    EXPECT_EQ(g.select(2, 1)[0][9].item<float>(), 0.0f) << "the last frame's velocity is unused";
}

TEST(RootTrajectory, RejectsWrongShapes) {
    EXPECT_THROW(model::rootPositionsFromFeatures(torch::zeros({10, kFeatureDim})),
                 std::invalid_argument);
}

TEST(RootTrajectory, JointPositionsMatchJointsFromFeatures) {
    COME_REQUIRE_SHARED(clipPath, "data/humanml3d-reference/new_joint_vecs/012314.npy");
    const FeatureClip a = readFeatureClip(clipPath);
    const FeatureClip b = mirrorFeatures(a);
    const auto joints = model::jointPositionsFromFeatures(
        torch::cat({model::test::featuresAsTensor(a), model::test::featuresAsTensor(b)}));
    ASSERT_EQ(joints.sizes(), (std::vector<int64_t>{2, a.frames, kNumJoints, 3}));
    double spread = 0.0;
    for (int c = 0; c < 2; ++c) {
        const JointClip reference = jointsFromFeatures(c == 0 ? a : b);
        const auto at = joints[c].contiguous();
        for (int t = 0; t < a.frames; ++t)
            for (int j = 0; j < kNumJoints; ++j)
                for (int k = 0; k < 3; ++k)
                    ASSERT_NEAR(at[t][j][k].item<float>(), reference.at(t, j)[k], 3e-4)
                        << "clip " << c << " frame " << t << " joint " << j << " axis " << k;
        spread = std::max<double>(
            spread, glm::distance(reference.at(0, kLeftWrist), reference.at(0, kRightWrist)));
    }
    EXPECT_GT(spread, 0.2) << "the wrists of a real pose are apart";
}
