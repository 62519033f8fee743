// The root path fit on real clips (HumanML3D's 012314, its mirror, and Bandai takes of a run, a
// turn and a kick): the fitted clip is the same motion moved over the
// ground by the offsets (every joint, every frame), its pelvis passes exactly through the
// constraints in x and z, heights stay the motion's own, and its velocity columns are those of
// the moved joints (checked with the skeleton library's own root rotations, not the fit's
// trigonometry).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include <glm/gtc/quaternion.hpp>

#include "bvh/bandai_files.hpp"
#include "come/skeleton/features.hpp"
#include "come/skeleton/mirror.hpp"
#include "come/skeleton/npy.hpp"
#include "model/root_path_fit.hpp"
#include "model/root_trajectory.hpp"
#include "model_test_util.hpp"
#include "support/shared_dir.hpp"

using namespace come;

namespace {

// A smooth horizontal detour that starts at zero (frame 0 stays at the origin).
glm::vec3 detour(int frame, int frames) {
    const float u = float(frame) / float(frames - 1);
    return {0.6f * std::sin(3.0f * u), 0.0f, -0.9f * u * u};
}

// The pelvis path moved by the detour, its heights raised by `lift` (which the fit ignores).
torch::Tensor pathPlusDetour(const torch::Tensor& pelvis, int frames, float lift = 0.0f) {
    auto target = pelvis.clone();
    for (int f = 0; f < frames; ++f) {
        const glm::vec3 d = detour(f, frames);
        target[0][f] += torch::tensor({d.x, lift, d.z});
    }
    return target;
}

// A dense fit of `clip` onto its own path plus a detour.
void checkDenseFit(const std::string& name, const FeatureClip& clip) {
    SCOPED_TRACE(name);
    const int frames = clip.frames;
    const auto features = model::test::featuresAsTensor(clip);
    const auto pelvis = model::rootPositionsFromFeatures(features);
    const auto target = pathPlusDetour(pelvis, frames, 0.3f);
    const auto all = torch::ones({1, frames}, torch::kBool);
    const FeatureClip fitted =
        model::test::clipFromTensor(model::fitRootPath(features, all, target, all));

    const JointClip before = jointsFromFeatures(clip), after = jointsFromFeatures(fitted);
    for (int f = 0; f < frames; ++f)
        for (int j = 0; j < kNumJoints; ++j) {
            const glm::vec3 expected = before.at(f, j) + detour(f, frames);
            ASSERT_NEAR(glm::length(after.at(f, j) - expected), 0.0f, 2e-4)
                << "frame " << f << " joint " << j;
        }
    // Local joint velocities are the moved joints' displacements in frame t's heading.
    std::vector<glm::quat> heading;
    std::vector<glm::vec3> root;
    recoverRoot(clip, heading, root);
    for (int f = 0; f + 1 < frames; ++f) {
        const glm::vec3 step = detour(f + 1, frames) - detour(f, frames);
        const glm::vec3 local = heading[size_t(f)] * step;
        for (int j = 0; j < kNumJoints; ++j)
            for (int k = 0; k < 3; ++k) {
                const int c = columns::kJointVelocities + 3 * j + k;
                ASSERT_NEAR(fitted.frame(f)[c] - clip.frame(f)[c], local[k], 1e-5)
                    << "frame " << f << " joint " << j << " axis " << k;
            }
    }
    // Facing, heights, poses, rotations and contacts are the motion's own.
    for (int f = 0; f < frames; ++f) {
        EXPECT_EQ(fitted.frame(f)[columns::kRootAngularVelocity],
                  clip.frame(f)[columns::kRootAngularVelocity]);
        for (int c = columns::kRootHeight; c < columns::kJointVelocities; ++c)
            ASSERT_EQ(fitted.frame(f)[c], clip.frame(f)[c]);
        for (int c = columns::kFootContacts; c < kFeatureDim; ++c)
            ASSERT_EQ(fitted.frame(f)[c], clip.frame(f)[c]);
    }
}

}  // namespace

TEST(RootPathFit, DenseFitMovesTheWholeMotionOntoThePath) {
    COME_REQUIRE_SHARED(clipPath, "data/humanml3d-reference/new_joint_vecs/012314.npy");
    checkDenseFit("012314", readFeatureClip(clipPath));
    checkDenseFit("M012314", mirrorFeatures(readFeatureClip(clipPath)));
}

// Real Bandai takes of other contents (a run, a turn, a kick), whose heading changes and fast
// root motion the reference walk lacks.
TEST(RootPathFit, DenseFitOnBandaiTakes) {
    COME_REQUIRE_BANDAI_MOTIONS(motions, kMaxFrames);
    ASSERT_EQ(motions.size(), 3u);
    for (const auto& m : motions) checkDenseFit(m.name, m.features);
}

TEST(RootPathFit, KeyframesAreHitAndTheOffsetIsLinearBetweenThem) {
    COME_REQUIRE_SHARED(clipPath, "data/humanml3d-reference/new_joint_vecs/012314.npy");
    const FeatureClip clip = readFeatureClip(clipPath);
    const int frames = clip.frames;
    ASSERT_GT(frames, 60);
    const auto features = model::test::featuresAsTensor(clip);
    const auto pelvis = model::rootPositionsFromFeatures(features);
    const auto target = pathPlusDetour(pelvis, frames);
    auto keys = torch::zeros({1, frames}, torch::kBool);
    const int k1 = 20, k2 = 50;
    keys[0][k1] = true;
    keys[0][k2] = true;
    const auto valid = torch::ones({1, frames}, torch::kBool);
    const auto fitted = model::fitRootPath(features, valid, target, keys);
    const auto path = model::rootPositionsFromFeatures(fitted);
    for (int f : {k1, k2})
        for (int d : {0, 2})
            EXPECT_NEAR(path[0][f][d].item<float>(), target[0][f][d].item<float>(), 1e-4);
    const auto offset = path - pelvis;
    for (int d = 0; d < 3; ++d) {
        EXPECT_NEAR(offset[0][0][d].item<float>(), 0.0f, 1e-6) << "frame 0 keeps its place";
        // Halfway between frame 0 and the first keyframe, half the first offset.
        EXPECT_NEAR(offset[0][k1 / 2][d].item<float>(), 0.5f * offset[0][k1][d].item<float>(),
                    1e-4);
        EXPECT_NEAR(offset[0][frames - 1][d].item<float>(), offset[0][k2][d].item<float>(), 1e-4)
            << "held after the last keyframe";
    }
}

TEST(RootPathFit, LeavesPaddingAndUnconstrainedClipsAlone) {
    COME_REQUIRE_SHARED(clipPath, "data/humanml3d-reference/new_joint_vecs/012314.npy");
    const FeatureClip clip = readFeatureClip(clipPath);
    const int frames = clip.frames, length = frames - 12;
    const auto features = model::test::featuresAsTensor(clip).repeat({2, 1, 1});
    auto valid = torch::ones({2, frames}, torch::kBool);
    valid[0].narrow(0, length, frames - length).fill_(false);
    auto constrained = torch::zeros({2, frames}, torch::kBool);
    constrained[0].fill_(true);  // clip 0: dense, past its end too (ignored); clip 1: none
    const auto target = torch::full({2, frames, 3}, 0.5f);
    const auto fitted = model::fitRootPath(features, valid, target, constrained);
    EXPECT_TRUE(torch::equal(fitted[1], features[1]));
    EXPECT_TRUE(torch::equal(fitted[0].narrow(0, length, frames - length),
                             features[0].narrow(0, length, frames - length)));
    const auto path = model::rootPositionsFromFeatures(fitted.narrow(0, 0, 1).narrow(1, 0, length));
    EXPECT_NEAR(path[0][length - 1][0].item<float>(), 0.5f, 1e-4);
    EXPECT_NEAR(path[0][length - 1][2].item<float>(), 0.5f, 1e-4);
    EXPECT_EQ(path[0][0][0].item<float>(), 0.0f) << "frame 0 stays at the origin";
    EXPECT_THROW(model::fitRootPath(features, valid.narrow(1, 0, 5), target, constrained),
                 std::invalid_argument);
    EXPECT_THROW(model::fitRootPath(features.select(2, 0), valid, target, constrained),
                 std::invalid_argument);
}
