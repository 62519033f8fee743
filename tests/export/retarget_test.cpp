// Retargeting real motion (HumanML3D's 012314 and Bandai takes of a run, a turn and a kick) onto
// the mannequin and onto rigs with other namings, axes, units and bone counts; forward kinematics
// back must land on the source joints.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "bvh/bandai_files.hpp"
#include "come/skeleton/features.hpp"
#include "come/skeleton/joint_map.hpp"
#include "come/skeleton/mannequin.hpp"
#include "come/skeleton/npy.hpp"
#include "come/skeleton/retarget.hpp"
#include "support/shared_dir.hpp"
#include "test_rigs.hpp"

namespace come {
namespace {

struct Errors {
    double mean = 0.0, max = 0.0;
    int worstJoint = -1;                         // where the max is
    std::array<double, kNumJoints> jointMean{};  // per joint, over the frames
};

// Mean and max distance (metres) between the character's joints (scaled back) and the clip's,
// over the joints the map covers.
Errors roundTripErrors(const Skeleton& s, const JointMap& map, const JointClip& clip,
                       const RetargetResult& r) {
    const JointClip back = characterJointPositions(s, map, r.animation, r.scale);
    Errors e;
    int n = 0;
    for (int f = 0; f < clip.frames; ++f)
        for (int j = 0; j < kNumJoints; ++j) {
            if (map.bone[j] < 0) continue;
            const double d = glm::distance(back.at(f, j), clip.at(f, j));
            e.mean += d;
            if (d > e.max) {
                e.max = d;
                e.worstJoint = j;
            }
            ++n;
        }
    e.mean /= n;
    return e;
}

struct Rig {
    const char* name;
    Skeleton skeleton;
};

std::vector<Rig> rigs() {
    return {{"mannequin", makeMannequin().skeleton},
            {"mixamo-named", test::mixamoNamedSkeleton()},
            {"bandai-named", test::bandaiNamedSkeleton()}};
}

// Thresholds: 012314 itself swings a forearm by 66 degrees in one frame (frame 27), so twist
// steps up to ~40 degrees are real motion; a flipped bone turns by ~180.
TEST(Retarget, RoundTripOnReferenceJoints) {
    COME_REQUIRE_SHARED(path, "data/humanml3d-reference/new_joints/012314.npy");
    const JointClip clip = readJointClip(path);
    for (const Rig& rig : rigs()) {
        const JointMap map = autoJointMap(rig.skeleton, rig.name);
        RetargetInput input;
        input.joints = clip;
        const RetargetResult r = retarget(rig.skeleton, map, input);
        const Errors e = roundTripErrors(rig.skeleton, map, clip, r);
        int joint = -1, frame = -1;
        const float jump =
            test::maxTwistJumpDegrees(rig.skeleton, map, r.animation, &joint, &frame);
        std::printf(
            "[retarget] %-13s scale %.4f  mean %.2f mm  max %.2f mm  rotation step %.1f deg, twist "
            "step %.1f deg (%s @%d)\n",
            rig.name, r.scale, e.mean * 1000, e.max * 1000,
            test::maxFrameToFrameDegrees(r.animation), jump, std::string(jointName(joint)).c_str(),
            frame);
        EXPECT_LT(e.mean, 0.02) << rig.name;
        EXPECT_LT(jump, 90.0f) << rig.name;
    }
}

// Joints and rotations recovered from features, with both twist sources, on every rig; the mean
// joint error must stay below `meanBound` metres.
void checkRoundTripFromFeatures(const std::string& name, const FeatureClip& features,
                                double meanBound) {
    SCOPED_TRACE(name);
    const JointClip clip = jointsFromFeatures(features);
    for (const Rig& rig : rigs()) {
        const JointMap map = autoJointMap(rig.skeleton, rig.name);
        RetargetInput input;
        input.joints = clip;
        input.rotations = localRotationsFromFeatures(features);
        for (TwistSource twist : {TwistSource::kMinimal, TwistSource::kClipRotations}) {
            RetargetOptions options;
            options.twist = twist;
            const RetargetResult r = retarget(rig.skeleton, map, input, options);
            const Errors e = roundTripErrors(rig.skeleton, map, clip, r);
            const float jump = test::maxTwistJumpDegrees(rig.skeleton, map, r.animation);
            std::printf(
                "[retarget features, twist %s] %-36s %-13s mean %.2f mm  max %.2f mm (%s)  jump "
                "%.1f deg\n",
                twist == TwistSource::kMinimal ? "minimal" : "clip   ", name.c_str(), rig.name,
                e.mean * 1000, e.max * 1000,
                e.worstJoint < 0 ? "-" : std::string(jointName(e.worstJoint)).c_str(), jump);
            EXPECT_LT(e.mean, meanBound) << rig.name;
            EXPECT_LT(jump, 90.0f) << rig.name;
        }
    }
}

TEST(Retarget, RoundTripFromFeatures) {
    COME_REQUIRE_SHARED(path, "data/humanml3d-reference/new_joint_vecs/012314.npy");
    checkRoundTripFromFeatures("012314", readFeatureClip(path), 0.02);
}

// Real Bandai takes of other contents than 012314 (which the mannequin was measured on). Their
// hips sit elsewhere around the pelvis than 012314's (the rig map's pelvis is Bandai's Hips
// joint), so a rig with 012314's pelvis-to-hip offsets misses both hips by 69 mm on every frame
// and the legs carry part of it: measured mean 13.7 to 19.6 mm over all joints (max 69 mm, the
// hips), where 012314 itself gives 0.00 mm. The bound leaves room for that and no more.
TEST(Retarget, RoundTripOnBandaiTakes) {
    COME_REQUIRE_BANDAI_MOTIONS(motions, kMaxFrames);
    ASSERT_EQ(motions.size(), 3u);
    for (const auto& m : motions) checkRoundTripFromFeatures(m.name, m.features, 0.025);
}

// The clip turned about the vertical by several angles, retargeted onto the mannequin (mean joint
// error below `meanBound` metres).
void checkRotatedClips(const std::string& name, const JointClip& original, double meanBound) {
    SCOPED_TRACE(name);
    const Skeleton s = makeMannequin().skeleton;
    const JointMap map = autoJointMap(s, "mannequin");
    for (float degrees : {180.0f, 90.0f, -135.0f}) {
        const JointClip clip = test::rotateClip(original, degrees);
        RetargetInput input;
        input.joints = clip;
        const RetargetResult r = retarget(s, map, input);
        const Errors e = roundTripErrors(s, map, clip, r);
        const float jump = test::maxTwistJumpDegrees(s, map, r.animation);
        std::printf("[retarget rotated %.0f] %s mean %.2f mm  jump %.1f deg\n", degrees,
                    name.c_str(), e.mean * 1000, jump);
        EXPECT_LT(e.mean, meanBound);
        EXPECT_LT(jump, 90.0f);
    }
}

TEST(Retarget, FacingBackwardsStaysContinuous) {
    COME_REQUIRE_SHARED(path, "data/humanml3d-reference/new_joints/012314.npy");
    checkRotatedClips("012314", readJointClip(path), 0.02);
}

// The Bandai turn (a real change of heading while walking), started from other headings too.
TEST(Retarget, TurningTakeStaysContinuousFromAnyHeading) {
    COME_REQUIRE_BANDAI_MOTIONS(motions, kMaxFrames);
    const auto turn = std::find_if(motions.begin(), motions.end(), [](const auto& m) {
        return m.name.find("turn") != std::string::npos;
    });
    ASSERT_NE(turn, motions.end());
    checkRotatedClips(turn->name, jointsFromFeatures(turn->features), 0.025);  // as above
}

// A left arm sweeping from hanging down through forward to straight up while the elbow folds to
// 150 degrees: HumanML3D's own rotations (minimal arcs from "down") are singular overhead.
TEST(Retarget, BendingFarStaysContinuous) {
    COME_REQUIRE_SHARED(path, "data/humanml3d-reference/new_joints/012314.npy");
    const JointClip source = readJointClip(path);
    const int frames = 61;
    JointClip clip(frames);
    const float upper = glm::distance(source.at(0, kLeftShoulder), source.at(0, kLeftElbow));
    const float lower = glm::distance(source.at(0, kLeftElbow), source.at(0, kLeftWrist));
    for (int f = 0; f < frames; ++f) {
        for (int j = 0; j < kNumJoints; ++j) clip.at(f, j) = source.at(0, j);
        const float theta = glm::radians(180.0f * f / (frames - 1));
        const float bend = glm::radians(150.0f * f / (frames - 1));
        const glm::vec3 d1(0, -std::cos(theta), std::sin(theta));
        const glm::vec3 d2(0, -std::cos(theta + bend), std::sin(theta + bend));
        clip.at(f, kLeftElbow) = clip.at(f, kLeftShoulder) + upper * d1;
        clip.at(f, kLeftWrist) = clip.at(f, kLeftElbow) + lower * d2;
    }
    for (const Rig& rig : rigs()) {
        const JointMap map = autoJointMap(rig.skeleton, rig.name);
        RetargetInput input;
        input.joints = clip;
        const RetargetResult r = retarget(rig.skeleton, map, input);
        const Errors e = roundTripErrors(rig.skeleton, map, clip, r);
        const float twist = test::maxTwistJumpDegrees(rig.skeleton, map, r.animation);
        const float step = test::maxFrameToFrameDegrees(r.animation);
        std::printf(
            "[retarget arm sweep] %-13s mean %.2f mm  rotation step %.1f deg  twist step %.1f "
            "deg\n",
            rig.name, e.mean * 1000, step, twist);
        EXPECT_LT(e.mean, 0.02) << rig.name;
        // The sweep moves 3 degrees and the bend 2.5 per frame: anything near a flip is far above.
        EXPECT_LT(step, 15.0f) << rig.name;
        EXPECT_LT(twist, 15.0f) << rig.name;
    }
}

TEST(Retarget, BuiltInBandaiSkeletonFollowsDirections) {
    // Other proportions: positions cannot match exactly; the leg-length scale keeps the root
    // and the bones follow the clip's directions.
    COME_REQUIRE_SHARED(path, "data/humanml3d-reference/new_joints/012314.npy");
    const JointClip clip = readJointClip(path);
    const Skeleton s = bandaiSkeleton();
    const JointMap map = autoJointMap(s, "bandai");
    RetargetInput input;
    input.joints = clip;
    const RetargetResult r = retarget(s, map, input);
    EXPECT_NEAR(r.scale, 100.0f * 0.8226f / 0.826f, 5.0f);  // centimetres, similar legs
    const Errors e = roundTripErrors(s, map, clip, r);
    const float jump = test::maxFrameToFrameDegrees(r.animation);
    std::printf("[retarget builtin bandai] scale %.3f mean %.2f mm max %.2f mm jump %.1f deg\n",
                r.scale, e.mean * 1000, e.max * 1000, jump);
    EXPECT_LT(e.mean, 0.08);
    EXPECT_LT(jump, 90.0f);
}

TEST(Retarget, InPlaceKeepsTheRootTrack) {
    COME_REQUIRE_SHARED(path, "data/humanml3d-reference/new_joints/012314.npy");
    const JointClip clip = readJointClip(path);
    const Skeleton s = test::mixamoNamedSkeleton();
    const JointMap map = autoJointMap(s, "mixamo");
    RetargetInput input;
    input.joints = clip;
    RetargetOptions options;
    options.inPlace = true;
    const RetargetResult r = retarget(s, map, input, options);
    ASSERT_EQ(r.animation.rootTrack.size(), static_cast<size_t>(clip.frames));
    // The pelvis stays over its rest XZ; the track carries the ground motion.
    const auto rest = s.restGlobals();
    const glm::vec3 restPelvis(rest[map.bone[kPelvis]][3]);
    float travelled = 0.0f;
    for (int f = 0; f < clip.frames; ++f) {
        const auto pos = animationGlobalPositions(s, r.animation, f);
        const glm::vec3 p = pos[map.bone[kPelvis]];
        EXPECT_NEAR(p.x, restPelvis.x, 1e-4f);
        EXPECT_NEAR(p.z, restPelvis.z, 1e-4f);
        EXPECT_EQ(r.animation.rootTrack[f].y, 0.0f);
        travelled = std::max(travelled, glm::length(r.animation.rootTrack[f]));
    }
    EXPECT_GT(travelled, 0.1f);
    const Errors e = roundTripErrors(s, map, clip, r);  // the track added back
    EXPECT_LT(e.mean, 0.02);
}

TEST(Retarget, RejectsBadInput) {
    const Skeleton s = makeMannequin().skeleton;
    const JointMap map = autoJointMap(s, "mannequin");
    RetargetInput input;
    EXPECT_THROW(retarget(s, map, input), std::runtime_error);  // no frames
    input.joints = JointClip(3);
    input.joints.at(1, 4) = glm::vec3(NAN, 0, 0);
    EXPECT_THROW(retarget(s, map, input), std::runtime_error);
    input.joints = JointClip(3);
    RetargetOptions options;
    options.twist = TwistSource::kClipRotations;
    EXPECT_THROW(retarget(s, map, input, options), std::runtime_error);  // no rotations
}

}  // namespace
}  // namespace come
