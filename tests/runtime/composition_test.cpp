// Composition on the shipped default model (runtime/motion_composition): a timeline longer than
// one clip whose segments do what their prompts say, and continuation, in-betweening and a span
// redone, each keeping the given frames bit for bit and joining them smoothly: no seam's joint
// acceleration exceeds what the clip's own motion reaches elsewhere or real motion's 99th
// percentile (a HumanML3D take); naive concatenation of two clips fails the first bound.
// A timeline's trajectory and targets steer it by guidance (guide-only waypoints are approached
// that the unguided timeline misses), and its planted feet are pinned as a single clip's are.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "come/skeleton/features.hpp"
#include "come/skeleton/foot_pinning.hpp"
#include "come/skeleton/npy.hpp"
#include "runtime/composition_request.hpp"
#include "runtime/generator.hpp"
#include "support/shared_dir.hpp"

namespace fs = std::filesystem;
using namespace come;

namespace {

const char* kWalk = "A person walks forward in a normal way.";
const char* kRaise = "A thug raises the right hand above the head with a swagger.";

// Largest second difference of any joint's position over frames [from, to) (metres/frame^2).
double maxAcceleration(const JointClip& j, int from, int to) {
    double worst = 0.0;
    for (int f = std::max(1, from); f < std::min(to, j.frames - 1); ++f)
        for (int k = 0; k < kNumJoints; ++k)
            worst = std::max<double>(
                worst, glm::length(j.at(f + 1, k) - 2.0f * j.at(f, k) + j.at(f - 1, k)));
    return worst;
}

double seamAcceleration(const JointClip& j, int frame) {
    return maxAcceleration(j, frame - 2, frame + 2);
}

// The largest acceleration of the clip's own motion: every frame but those near a seam.
double ownAcceleration(const JointClip& j, const std::vector<int>& seams) {
    double worst = 0.0;
    for (int f = 1; f + 1 < j.frames; ++f) {
        bool nearSeam = false;
        for (int s : seams) nearSeam = nearSeam || std::abs(f - s) <= 3;
        if (!nearSeam) worst = std::max(worst, maxAcceleration(j, f, f + 1));
    }
    return worst;
}

// The 99th percentile over frames of the largest joint acceleration in the frame.
double acceleration99(const JointClip& j) {
    std::vector<double> perFrame;
    for (int f = 1; f + 1 < j.frames; ++f) perFrame.push_back(maxAcceleration(j, f, f + 1));
    std::sort(perFrame.begin(), perFrame.end());
    return perFrame[perFrame.size() * 99 / 100];
}

double horizontalTravel(const JointClip& j, int from, int to) {
    const glm::vec3 d = j.at(to - 1, kPelvis) - j.at(from, kPelvis);
    return std::hypot(d.x, d.z);
}

double handAboveHeadShare(const JointClip& j, int from, int to) {
    int above = 0;
    for (int f = from; f < to; ++f) above += j.at(f, kRightWrist).y > j.at(f, kHead).y;
    return static_cast<double>(above) / (to - from);
}

void expectFramesEqual(const FeatureClip& a, int aFrom, const FeatureClip& b, int bFrom, int n) {
    for (int f = 0; f < n; ++f)
        ASSERT_TRUE(
            std::equal(a.frame(aFrom + f), a.frame(aFrom + f) + kFeatureDim, b.frame(bFrom + f)))
            << "frame " << aFrom + f << " differs";
}

}  // namespace

class Composition : public ::testing::Test {
  protected:
    void SetUp() override {
        const fs::path model = test::sourceDir() / "assets/models/default";
        if (!fs::exists(model / "model.json"))
            GTEST_SKIP() << model.string() << " not found (no shipped model); skipping";
        const auto shared = test::sharedDir();
        const fs::path real =
            shared ? *shared / "data/humanml3d-reference/new_joint_vecs/012314.npy" : fs::path();
        if (!shared || !fs::exists(real))
            GTEST_SKIP() << "the real HumanML3D take under ../shared is needed as the seams' "
                            "bound (set COME_SHARED_DIR); skipping";
        if (!generator_) {
            generator_ = Generator::load(model);
            const JointClip joints = jointsFromFeatures(readFeatureClip(real));
            realBound_ = acceleration99(joints);
            std::printf(
                "[composition] real take: largest acceleration %.4f, 99th percentile "
                "%.4f m/frame^2\n",
                maxAcceleration(joints, 0, joints.frames), realBound_);
        }
    }

    static GeneratedClip single(const std::string& prompt, float seconds, uint64_t seed) {
        GenerationRequest request;
        request.prompts = {prompt};
        request.seconds = seconds;
        request.seed = seed;
        return generator_->generate(request).at(0);
    }

    // A seam must not stand out: no larger than the clip's own motion moves elsewhere, and
    // within real motion's range.
    static void expectSmoothSeams(const JointClip& j, const std::vector<int>& seams) {
        const double own = ownAcceleration(j, seams);
        for (int seam : seams) {
            const double a = seamAcceleration(j, seam);
            std::printf(
                "[composition] seam at frame %d: %.4f m/frame^2 (the clip elsewhere: "
                "up to %.4f; real motion's 99th percentile %.4f)\n",
                seam, a, own, realBound_);
            EXPECT_LE(a, own) << "seam at frame " << seam;
            EXPECT_LE(a, realBound_) << "seam at frame " << seam;
        }
    }

    static std::shared_ptr<const Generator> generator_;
    static double realBound_;
};
std::shared_ptr<const Generator> Composition::generator_;
double Composition::realBound_ = 0.0;

TEST_F(Composition, ATimelineLongerThanOneClipFollowsEachSegment) {
    CompositionRequest r;
    r.frames = 320;  // 16 s
    r.segments = {{kWalk, 0, 120, std::nullopt},
                  {kRaise, 120, 200, std::nullopt},
                  {kWalk, 200, 320, std::nullopt}};
    r.seed = 3;
    const GeneratedClip clip = generator_->compose(r);
    ASSERT_EQ(clip.features.frames, 320);
    EXPECT_EQ(clip.transitions, (std::vector<int>{120, 200}));
    for (float v : clip.features.values) ASSERT_TRUE(std::isfinite(v));
    EXPECT_GT(horizontalTravel(clip.joints, 0, 120), 1.0);
    EXPECT_GT(horizontalTravel(clip.joints, 200, 320), 1.0);
    EXPECT_GE(handAboveHeadShare(clip.joints, 120, 200), 0.1);
    EXPECT_LT(handAboveHeadShare(clip.joints, 0, 110), 0.05);
    expectSmoothSeams(clip.joints, clip.transitions);
    // The same request gives the same clip.
    EXPECT_EQ(generator_->compose(r).features.values, clip.features.values);
}

// The same timeline with the distilled student in 2 steps (each window's own guidance scale an
// input of the network): every segment still does what it says, kept frames stay exact.
TEST_F(Composition, TheDistilledStudentComposesInTwoSteps) {
    ASSERT_TRUE(generator_->student()) << "the shipped model has no distilled student";
    CompositionRequest r;
    r.frames = 320;
    r.segments = {
        {kWalk, 0, 120, std::nullopt}, {kRaise, 120, 200, 3.5f}, {kWalk, 200, 320, std::nullopt}};
    r.seed = 3;
    r.sampler = SamplerChoice::kLcm;
    r.steps = 2;
    const GeneratedClip clip = generator_->compose(r);
    ASSERT_EQ(clip.features.frames, 320);
    EXPECT_GT(horizontalTravel(clip.joints, 0, 120), 1.0);
    EXPECT_GT(horizontalTravel(clip.joints, 200, 320), 1.0);
    EXPECT_GE(handAboveHeadShare(clip.joints, 120, 200), 0.1);
    EXPECT_LT(handAboveHeadShare(clip.joints, 0, 110), 0.05);
    EXPECT_EQ(generator_->compose(r).features.values, clip.features.values);

    const GeneratedClip first = single(kWalk, 4.0f, 11);
    CompositionRequest extend = continuationRequest(first.features, kRaise, 3.0f);
    extend.sampler = SamplerChoice::kLcm;
    extend.steps = 2;
    const GeneratedClip extended = generator_->compose(extend);
    expectFramesEqual(extended.features, 0, first.features, 0, 80);
    EXPECT_GE(handAboveHeadShare(extended.joints, 90, 140), 0.1);
}

TEST_F(Composition, ContinuationKeepsTheClipAndJoinsItSmoothly) {
    const GeneratedClip first = single(kWalk, 4.0f, 11);

    const CompositionRequest r = continuationRequest(first.features, kRaise, 3.0f);
    const GeneratedClip clip = generator_->compose(r);
    ASSERT_EQ(clip.features.frames, 140);
    expectFramesEqual(clip.features, 0, first.features, 0, 80);
    for (int f = 0; f < 80; ++f)
        ASSERT_EQ(clip.joints.at(f, kRightWrist), first.joints.at(f, kRightWrist)) << f;
    expectSmoothSeams(clip.joints, {80});
    EXPECT_GE(handAboveHeadShare(clip.joints, 90, 140), 0.1);

    // Naive concatenation of the same clip and a separately generated one jumps at the seam.
    const GeneratedClip second = single(kRaise, 3.0f, 12);
    FeatureClip naive(first.features.frames + second.features.frames);
    std::copy(first.features.values.begin(), first.features.values.end(), naive.values.begin());
    std::copy(second.features.values.begin(), second.features.values.end(),
              naive.values.begin() + first.features.values.size());
    const JointClip naiveJoints = jointsFromFeatures(naive);
    std::printf("[composition] naive concatenation: seam %.4f, elsewhere up to %.4f\n",
                seamAcceleration(naiveJoints, 80), ownAcceleration(naiveJoints, {80}));
    EXPECT_GT(seamAcceleration(naiveJoints, 80), ownAcceleration(naiveJoints, {80}));
}

TEST_F(Composition, InbetweeningKeepsBothClips) {
    const GeneratedClip a = single(kWalk, 3.0f, 21);
    const GeneratedClip b = single(kRaise, 3.0f, 22);
    const GeneratedClip clip =
        generator_->compose(inbetweenRequest(a.features, b.features, kWalk, 2.0f));
    ASSERT_EQ(clip.features.frames, 160);
    expectFramesEqual(clip.features, 0, a.features, 0, 60);
    expectFramesEqual(clip.features, 100, b.features, 0, 60);
    expectSmoothSeams(clip.joints, {60, 100});
}

TEST_F(Composition, RedoingASpanKeepsTheRest) {
    const GeneratedClip original = single(kWalk, 6.0f, 31);
    const GeneratedClip clip = generator_->compose(spanRequest(original.features, 40, 80, kRaise));
    ASSERT_EQ(clip.features.frames, 120);
    expectFramesEqual(clip.features, 0, original.features, 0, 40);
    expectFramesEqual(clip.features, 80, original.features, 80, 40);
    expectSmoothSeams(clip.joints, {40, 80});
    EXPECT_GE(handAboveHeadShare(clip.joints, 40, 80), 0.1);
    EXPECT_LT(handAboveHeadShare(original.joints, 40, 80), 0.05);
}

TEST_F(Composition, ATimelineMeetsItsTrajectoryOverTheWholeClip) {
    CompositionRequest r;
    r.frames = 280;  // 14 s, past one clip's 9.8 s
    r.segments = {
        {kWalk, 0, 140, std::nullopt},
        {"A person walks forward and turns right in a normal way.", 140, 280, std::nullopt}};
    r.seed = 5;
    PelvisTrajectory path;
    path.positions.assign(280, glm::vec3(0.0f));
    path.mask.assign(280, 0);
    const std::pair<int, glm::vec3> keys[] = {
        {100, {0.5f, 0.9f, 5.0f}}, {200, {2.0f, 0.9f, 8.0f}}, {279, {4.0f, 0.9f, 9.0f}}};
    for (const auto& [frame, p] : keys) {
        path.positions[size_t(frame)] = p;
        path.mask[size_t(frame)] = kTrajectoryExact;
    }
    r.trajectory = path;
    const GeneratedClip clip = generator_->compose(r);
    ASSERT_EQ(clip.features.frames, 280);
    for (const auto& [frame, p] : keys) {
        const glm::vec3 pelvis = clip.joints.at(frame, kPelvis);
        EXPECT_NEAR(pelvis.x, p.x, 1e-3) << "frame " << frame;
        EXPECT_NEAR(pelvis.z, p.z, 1e-3) << "frame " << frame;
    }
    expectSmoothSeams(clip.joints, clip.transitions);
}

// Guide-only waypoints (no root path fit): guidance brings the pelvis near them over a timeline
// longer than one clip; without guidance the same timeline passes far from them.
TEST_F(Composition, GuidanceSteersATimelineTowardsItsWaypoints) {
    CompositionRequest r;
    r.frames = 240;  // 12 s
    r.segments = {
        {kWalk, 0, 120, std::nullopt},
        {"A person walks forward and turns left in a normal way.", 120, 240, std::nullopt}};
    r.seed = 9;
    r.pinFeet = false;
    PelvisTrajectory path;
    path.positions.assign(240, glm::vec3(0.0f));
    path.mask.assign(240, 0);
    const std::pair<int, glm::vec3> keys[] = {
        {80, {1.0f, 0.9f, 3.0f}}, {160, {2.5f, 0.9f, 5.0f}}, {239, {1.0f, 0.9f, 7.0f}}};
    for (const auto& [frame, p] : keys) {
        path.positions[size_t(frame)] = p;
        path.mask[size_t(frame)] = kTrajectoryGuide;
    }
    r.trajectory = path;
    const auto miss = [&](float guidance) {
        CompositionRequest q = r;
        q.guidance = guidance;
        const GeneratedClip clip = generator_->compose(q);
        double worst = 0.0;
        for (const auto& [frame, p] : keys) {
            const glm::vec3 pelvis = clip.joints.at(frame, kPelvis);
            worst = std::max(worst, double(std::hypot(pelvis.x - p.x, pelvis.z - p.z)));
        }
        return worst;
    };
    const double guided = miss(1.0f), unguided = miss(0.0f);
    std::printf("[composition] waypoints: %.3f m off at worst with guidance, %.3f m without\n",
                guided, unguided);
    EXPECT_LT(guided, 0.10);
    EXPECT_GT(unguided, 0.5);
}

// A world-space end-effector target in a timeline: the right wrist 0.4 m above where the
// unguided timeline has it at frame 100, reached with guidance.
TEST_F(Composition, GuidanceBringsAWristOntoItsTarget) {
    CompositionRequest r;
    r.frames = 240;
    r.segments = {
        {kWalk, 0, 40, std::nullopt}, {kRaise, 40, 70, 4.0f}, {kWalk, 70, 240, std::nullopt}};
    r.pinFeet = false;
    r.guidance = 0.0f;
    const glm::vec3 free = generator_->compose(r).joints.at(100, kRightWrist);
    const JointTarget raise{100, kRightWrist, free + glm::vec3(0.0f, 0.4f, 0.0f), 1.0f};
    r.targets = {raise};
    r.guidance = 1.0f;
    const glm::vec3 guided = generator_->compose(r).joints.at(100, kRightWrist);
    std::printf("[composition] wrist target: %.3f m off with guidance, 0.400 m without\n",
                glm::distance(guided, raise.position));
    EXPECT_LT(glm::distance(guided, raise.position), 0.08f);
}

// Pinning a timeline is the skeleton library's pinning of the unpinned timeline; kept frames
// (a continuation) are never pinned, so they stay exact (ContinuationKeepsTheClip checks that
// with pinning on, the default).
TEST_F(Composition, ATimelineIsPinnedAsASingleClipIs) {
    CompositionRequest r;
    r.frames = 160;
    r.segments = {{kWalk, 0, 160, std::nullopt}};
    r.seed = 4;
    r.pinFeet = false;
    const GeneratedClip loose = generator_->compose(r);
    r.pinFeet = true;
    const GeneratedClip pinned = generator_->compose(r);
    const FeatureClip expected = pinPlantedFeet(loose.features);
    ASSERT_EQ(pinned.features.frames, expected.frames);
    EXPECT_EQ(pinned.features.values, expected.values);
    EXPECT_NE(pinned.features.values, loose.features.values) << "the walk has no planted foot";
}
