// Foot locking on real features (the HumanML3D reference walk and Bandai takes of a run, a turn
// and a kick): planted ankles stop sliding, legs away from contacts and all other bones are
// untouched, legs keep their lengths and motion stays smooth.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <string>

#include "bvh/bandai_files.hpp"
#include "come/skeleton/features.hpp"
#include "come/skeleton/foot_lock.hpp"
#include "come/skeleton/mannequin.hpp"
#include "come/skeleton/npy.hpp"
#include "come/skeleton/retarget.hpp"
#include "support/shared_dir.hpp"
#include "test_rigs.hpp"

namespace come {
namespace {

// Ground-plane distance an ankle travels over planted frames (contact at f: f -> f+1): the sum
// and the largest step.
struct Slide {
    float total = 0.0f, worst = 0.0f;
};
Slide slide(const Skeleton& s, const JointMap& map, const Animation& a, const FootContacts& c,
            int side) {
    const int ankle = map.bone[side == 0 ? kLeftAnkle : kRightAnkle];
    Slide out;
    for (int f = 1; f < a.frames; ++f) {
        if (!(c[f - 1][2 * side] > 0.5f)) continue;
        glm::vec3 p = animationGlobalPositions(s, a, f)[ankle],
                  q = animationGlobalPositions(s, a, f - 1)[ankle];
        p.y = q.y = 0.0f;
        out.total += glm::distance(p, q);
        out.worst = std::max(out.worst, glm::distance(p, q));
    }
    return out;
}

// The bones the lock may change on one side: that leg's hip, knee and ankle.
std::array<int, 3> legBones(const JointMap& map, int side) {
    return side == 0
               ? std::array<int, 3>{map.bone[kLeftHip], map.bone[kLeftKnee], map.bone[kLeftAnkle]}
               : std::array<int, 3>{map.bone[kRightHip], map.bone[kRightKnee],
                                    map.bone[kRightAnkle]};
}

bool sameRotation(const Animation& a, const Animation& b, int f, int bone) {
    return std::fabs(glm::dot(a.rotation(f, bone), b.rotation(f, bone))) > 1.0f - 1e-6f;
}

struct NamedClip {
    std::string name;
    FeatureClip features;
};

// The reference walk and the real Bandai takes (run, turn, kick), whose contacts the lock was
// not tuned on.
void checkPlantedFeetStayPut(const NamedClip& clip) {
    SCOPED_TRACE(clip.name);
    const FeatureClip& features = clip.features;
    const FootContacts contacts = footContactsFromFeatures(features);
    int plantedFrames[2] = {0, 0};
    for (int f = 0; f + 1 < features.frames; ++f)
        for (int side = 0; side < 2; ++side) plantedFrames[side] += contacts[f][2 * side] > 0.5f;
    // Every clip here stands on each foot for a while: the slide comparison below has cases.
    EXPECT_GE(plantedFrames[0], 10);
    EXPECT_GE(plantedFrames[1], 10);
    for (const Skeleton& s : {makeMannequin().skeleton, test::mixamoNamedSkeleton()}) {
        const JointMap map = autoJointMap(s, "rig");
        RetargetInput input;
        input.joints = jointsFromFeatures(features);
        const Animation before = retarget(s, map, input).animation;
        Animation after = before;
        const FootLockReport report = applyFootLock(s, map, after, contacts);
        EXPECT_GT(report.lockedFrames[0] + report.lockedFrames[1], 20);
        for (int side = 0; side < 2; ++side) {
            const Slide a = slide(s, map, before, contacts, side),
                        b = slide(s, map, after, contacts, side);
            std::printf(
                "[foot lock] %s side %d: %d planted frames, ankle travel while planted %.1f mm "
                "-> %.1f mm, worst step %.1f -> %.1f mm\n",
                clip.name.c_str(), side, plantedFrames[side], a.total * 1000, b.total * 1000,
                a.worst * 1000, b.worst * 1000);
            // HumanML3D flags contact below ~4.5 cm per frame, so the clip's planted feet
            // slide; the hold follows them only beyond a 3% leash. Measured: the travel falls to
            // 50% and 46% of the clip's on 012314, 8% and 11% on the run, 6% and 23% on the
            // turn, 52% and 42% on the kick (whose standing foot pivots through long contacts).
            EXPECT_LT(b.total, 0.6f * a.total);
            EXPECT_LE(b.worst, a.worst + 1e-4f);
        }
        // A leg far (5 frames or more) from any contact of its own foot is untouched, and so
        // is every bone that is not a leg's hip, knee or ankle, at every frame.
        int untouched[2] = {0, 0};
        for (int side = 0; side < 2; ++side)
            for (int f = 0; f < before.frames; ++f) {
                bool near = false;
                for (int k = std::max(0, f - 4); k < std::min(before.frames, f + 5); ++k)
                    near = near || contacts[k][2 * side] > 0.5f;
                if (near) continue;
                ++untouched[side];
                for (int bone : legBones(map, side))
                    EXPECT_TRUE(sameRotation(before, after, f, bone))
                        << "side " << side << " frame " << f << " bone " << bone;
            }
        std::printf("[foot lock] %s: %d left and %d right leg frames away from contacts\n",
                    clip.name.c_str(), untouched[0], untouched[1]);
        // Cases for the check above: legs swing free in every clip (measured: 3 + 5 frames on
        // 012314, 23 + 23 on the run, 7 + 9 on the turn, 0 + 22 on the kick).
        EXPECT_GE(untouched[0] + untouched[1], 8);
        int others = 0;
        for (int b = 0; b < before.bones; ++b) {
            const auto left = legBones(map, 0), right = legBones(map, 1);
            if (std::count(left.begin(), left.end(), b) ||
                std::count(right.begin(), right.end(), b))
                continue;
            for (int f = 0; f < before.frames; ++f, ++others)
                EXPECT_TRUE(sameRotation(before, after, f, b)) << "frame " << f << " bone " << b;
        }
        EXPECT_GE(others, 10 * before.frames);
        // Leg bones keep their lengths everywhere; motion stays smooth.
        for (int f = 0; f < after.frames; ++f) {
            const auto p = animationGlobalPositions(s, after, f),
                       q = animationGlobalPositions(s, before, f);
            EXPECT_NEAR(glm::distance(p[map.bone[kLeftKnee]], p[map.bone[kLeftAnkle]]),
                        glm::distance(q[map.bone[kLeftKnee]], q[map.bone[kLeftAnkle]]), 1e-4f);
        }
        EXPECT_LT(test::maxFrameToFrameDegrees(after),
                  test::maxFrameToFrameDegrees(before) + 20.0f);
    }
}

TEST(FootLock, PlantedFeetStayPutOnTheReferenceWalk) {
    COME_REQUIRE_SHARED(path, "data/humanml3d-reference/new_joint_vecs/012314.npy");
    checkPlantedFeetStayPut({"012314", readFeatureClip(path)});
}

TEST(FootLock, PlantedFeetStayPutOnBandaiTakes) {
    COME_REQUIRE_BANDAI_MOTIONS(motions, kMaxFrames);
    ASSERT_EQ(motions.size(), 3u);
    for (const auto& m : motions) checkPlantedFeetStayPut({m.name, m.features});
}

TEST(FootLock, RejectsMismatchedContacts) {
    const Skeleton s = makeMannequin().skeleton;
    const JointMap map = autoJointMap(s, "mannequin");
    Animation a = restAnimation(s, 10, 20.0f);
    EXPECT_THROW(applyFootLock(s, map, a, FootContacts(9)), std::runtime_error);
}

}  // namespace
}  // namespace come
