// Constraints the motion itself follows, on the shipped default model: sampling-time guidance
// (runtime/constraint_guidance) brings the pelvis onto a path unlike the training data without
// the root path fit, a wrist onto an end-effector target and the body into a keyframe pose,
// each far closer than the same seed unguided; foot pinning then cuts the skating that fitting
// the root adds (GMD's measure, eval/foot_skating).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "come/skeleton/features.hpp"
#include "come/skeleton/heading.hpp"
#include "eval/foot_skating.hpp"
#include "runtime/generator.hpp"
#include "support/shared_dir.hpp"

namespace fs = std::filesystem;
using namespace come;

namespace {

const char* kWalk = "A person walks forward in a normal way.";

// A quarter arc of 2 m radius turning left from the origin, covered over the clip, every frame
// keyed at the pelvis height of a walk.
PelvisTrajectory quarterArc(int frames) {
    PelvisTrajectory t;
    const float pi = 3.14159265f;
    for (int f = 0; f < frames; ++f) {
        const float a = 0.5f * pi * float(f) / float(frames - 1);
        t.positions.emplace_back(2.0f - 2.0f * std::cos(a), 0.93f, 2.0f * std::sin(a));
        t.mask.push_back(kTrajectoryExact);
    }
    return t;
}

double groundError(const JointClip& j, const PelvisTrajectory& t) {
    double sum = 0.0;
    for (int f = 0; f < j.frames; ++f)
        sum += std::hypot(j.at(f, kPelvis).x - t.positions[size_t(f)].x,
                          j.at(f, kPelvis).z - t.positions[size_t(f)].z);
    return sum / j.frames;
}

int skatingPairs(const JointClip& j) {
    return int(eval::footSkating(j).skating);
}

}  // namespace

class ConstraintGuidance : public ::testing::Test {
  protected:
    void SetUp() override {
        const fs::path model = test::sourceDir() / "assets/models/default";
        if (!fs::exists(model / "model.json"))
            GTEST_SKIP() << model.string() << " not found (no shipped model); skipping";
        if (!generator_) generator_ = Generator::load(model);
    }

    static GeneratedClip one(GenerationRequest request) {
        request.seed = 3;
        return generator_->generate(request).at(0);
    }

    static std::shared_ptr<const Generator> generator_;
};
std::shared_ptr<const Generator> ConstraintGuidance::generator_;

TEST_F(ConstraintGuidance, PelvisFollowsAnArcWithoutTheFit) {
    GenerationRequest request;
    request.prompts = {kWalk};
    request.seconds = 6.0f;
    const int frames = generator_->framesFor(request.seconds);
    request.trajectory = quarterArc(frames);
    request.fitTrajectory = false;
    request.pinFeet = false;
    request.guidance = 0.0f;
    const double alone = groundError(one(request).joints, *request.trajectory);
    request.guidance = 1.0f;
    const double guided = groundError(one(request).joints, *request.trajectory);
    std::printf("[guidance] quarter arc: ControlNet alone %.3f m, guided %.3f m\n", alone, guided);
    // 7 cm on LibTorch 1.13, 11 cm on 2.x (summation orders differ); bench_control_paths
    // measures 12 cm over four seeds.
    EXPECT_LT(guided, 0.15);
    EXPECT_LT(guided, 0.1 * alone);
}

TEST_F(ConstraintGuidance, WristReachesAnEndEffectorTarget) {
    GenerationRequest request;
    request.prompts = {kWalk};
    request.seconds = 4.0f;
    request.pinFeet = false;
    const JointClip free = one(request).joints;
    // The right wrist 40 cm higher and 20 cm to the side of where it was at 2 s.
    JointTarget target;
    target.frame = 40;
    target.joint = kRightWrist;
    target.position = free.at(40, kRightWrist) + glm::vec3(-0.2f, 0.4f, 0.0f);
    request.targets = {target};
    const JointClip reached = one(request).joints;
    const double before = glm::distance(free.at(40, kRightWrist), target.position);
    const double after = glm::distance(reached.at(40, kRightWrist), target.position);
    std::printf("[guidance] wrist target: %.3f m unguided, %.3f m guided\n", before, after);
    EXPECT_LT(after, 0.08);
    // The rest of the clip stays a walk: the pelvis still travels.
    EXPECT_GT(glm::distance(reached.at(reached.frames - 1, kPelvis), reached.at(0, kPelvis)), 1.0f);
}

TEST_F(ConstraintGuidance, BodyStrikesAKeyframePoseWhereverItIs) {
    GenerationRequest source;
    source.prompts = {"A thug raises the right hand above the head with a swagger."};
    source.seconds = 4.0f;
    const GeneratedClip raise = one(source);
    int top = 0;
    for (int f = 0; f < raise.joints.frames; ++f)
        if (raise.joints.at(f, kRightWrist).y > raise.joints.at(top, kRightWrist).y) top = f;
    GenerationRequest request;
    request.prompts = {kWalk};
    request.seconds = 6.0f;
    request.pinFeet = false;
    const GeneratedClip walk = one(request);
    request.targets = poseTargets(raise.features, top, 60, 1.0f, TargetSpace::kBody);
    const GeneratedClip posed = one(request);
    // Pose error in the body's own frame (the targets' space).
    const auto poseError = [&](const GeneratedClip& clip) {
        double sum = 0.0;
        const float* row = clip.features.frame(60);
        for (const JointTarget& t : request.targets) {
            const glm::vec3 p =
                t.joint == 0 ? glm::vec3(0.0f, row[columns::kRootHeight], 0.0f)
                             : glm::vec3(row[columns::kJointPositions + 3 * (t.joint - 1)],
                                         row[columns::kJointPositions + 3 * (t.joint - 1) + 1],
                                         row[columns::kJointPositions + 3 * (t.joint - 1) + 2]);
            sum += glm::distance(p, t.position);
        }
        return sum / double(request.targets.size());
    };
    const double before = poseError(walk), after = poseError(posed);
    std::printf(
        "[guidance] keyframe pose (frame %d of the raise at 3 s of a walk): mean joint "
        "error %.3f m unguided, %.3f m guided\n",
        top, before, after);
    EXPECT_LT(after, 0.06);
    EXPECT_LT(after, 0.4 * before);
    EXPECT_GT(posed.joints.at(60, kRightWrist).y, posed.joints.at(60, kHead).y)
        << "the raised hand is above the head at the keyframe";
}

TEST_F(ConstraintGuidance, FootPinningCutsTheSkatingTheFitAdds) {
    GenerationRequest request;
    request.prompts = {kWalk};
    request.seconds = 6.0f;
    request.trajectory = quarterArc(generator_->framesFor(request.seconds));
    request.guidance = 0.0f;  // the ControlNet alone: the fit then moves the root the most
    request.pinFeet = false;
    const GeneratedClip sliding = one(request);
    request.pinFeet = true;
    const GeneratedClip pinned = one(request);
    const int before = skatingPairs(sliding.joints), after = skatingPairs(pinned.joints);
    std::printf(
        "[guidance] skating frame pairs (of %d) on the fitted arc: %d unpinned, %d "
        "pinned\n",
        sliding.joints.frames - 1, before, after);
    EXPECT_GT(before, 0);
    // On a path this unlike the data a third of it at least (the bench's table has the rates).
    EXPECT_LE(after * 3, before * 2);
    // The fit still holds: pinning moves feet, not the pelvis.
    EXPECT_LT(groundError(pinned.joints, *request.trajectory), 0.01);
}

TEST_F(ConstraintGuidance, OffIsExactlyTheUnguidedClip) {
    GenerationRequest request;
    request.prompts = {kWalk};
    request.seconds = 3.0f;
    request.pinFeet = false;
    const GeneratedClip plain = one(request);
    JointTarget target;
    target.joint = kLeftWrist;
    target.frame = 20;
    target.position = glm::vec3(1.0f);
    request.targets = {target};
    request.guidance = 0.0f;
    EXPECT_EQ(one(request).features.values, plain.features.values);
}

namespace {

// A straight path from the origin at `heading` (come/skeleton/heading), 5 m over the clip.
PelvisTrajectory straightPath(int frames, float heading) {
    PelvisTrajectory t;
    for (int f = 0; f < frames; ++f) {
        const float s = 5.0f * float(f) / float(frames - 1);
        t.positions.emplace_back(s * std::sin(heading), 0.93f, s * std::cos(heading));
        t.mask.push_back(kTrajectoryExact);
    }
    return t;
}

// Where the body faces over the ground at frame f: +Z rotated by the result, from the hips
// (HumanML3D's +X is the body's left).
float bodyHeading(const JointClip& j, int f) {
    const glm::vec3 across = j.at(f, kLeftHip) - j.at(f, kRightHip);
    return headingOf(-across.z, across.x);
}

// The body's mean facing over frames [0, 20), as a heading.
float firstSecondHeading(const JointClip& j) {
    float x = 0.0f, z = 0.0f;
    for (int f = 0; f < 20; ++f) {
        x += std::sin(bodyHeading(j, f));
        z += std::cos(bodyHeading(j, f));
    }
    return headingOf(x, z);
}

}  // namespace

// The start heading (runtime/start_heading): a walk asked along a diagonal starts facing it,
// its joints the features' turned by the reported heading, the path still met exactly; a
// backwards walk turns its back to its path; a fixed heading of 0 starts facing +Z as clips did
// before; starting along the path, the feet slide less than starting towards +Z.
TEST_F(ConstraintGuidance, WalksStartAlongTheirPath) {
    const float pi = 3.14159265f;
    GenerationRequest request;
    request.prompts = {kWalk};
    request.seconds = 6.0f;
    const int frames = generator_->framesFor(request.seconds);
    request.trajectory = straightPath(frames, 0.25f * pi);
    const GeneratedClip along = one(request);
    // 45 degrees less the drift of this seed's own walk.
    EXPECT_LT(std::abs(wrapHeading(along.heading - 0.25f * pi)), 20.0f * pi / 180.0f);
    EXPECT_EQ(along.joints.positions,
              turnedBy(jointsFromFeatures(along.features), along.heading).positions);
    EXPECT_LT(groundError(along.joints, *request.trajectory), 0.01);
    const float facing = firstSecondHeading(along.joints);
    std::printf("[heading] diagonal: start heading %.1f deg, body over the first second %.1f deg\n",
                along.heading * 180.0f / pi, facing * 180.0f / pi);
    EXPECT_LT(std::abs(wrapHeading(facing - 0.25f * pi)), 25.0f * pi / 180.0f);

    request.headingChoice = HeadingChoice::kFixed;
    request.heading = 0.0f;
    const GeneratedClip forward = one(request);
    EXPECT_EQ(forward.heading, 0.0f);
    EXPECT_EQ(forward.joints.positions, jointsFromFeatures(forward.features).positions);
    EXPECT_LT(std::abs(bodyHeading(forward.joints, 0)), 25.0f * pi / 180.0f);
    const int slidAlong = skatingPairs(along.joints), slidForward = skatingPairs(forward.joints);
    std::printf("[heading] diagonal: skating frame pairs %d starting along it, %d towards +Z\n",
                slidAlong, slidForward);
    EXPECT_LT(slidAlong, slidForward);

    GenerationRequest back;
    back.prompts = {"A person walks backwards."};
    back.seconds = 6.0f;
    back.trajectory = straightPath(frames, 0.0f);  // +Z: behind a body facing -Z
    const GeneratedClip backwards = one(back);
    std::printf("[heading] backwards walk along +Z: start heading %.1f deg\n",
                backwards.heading * 180.0f / pi);
    EXPECT_LT(std::abs(wrapHeading(backwards.heading - pi)), 30.0f * pi / 180.0f);
    EXPECT_LT(groundError(backwards.joints, *back.trajectory), 0.01);
}
