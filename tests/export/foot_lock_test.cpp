// Foot locking on real features: planted ankles stop sliding, other frames are untouched, legs
// keep their lengths and motion stays smooth.
#include <gtest/gtest.h>

#include <cstdio>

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

TEST(FootLock, PlantedFeetStayPut) {
    COME_REQUIRE_SHARED(path, "data/humanml3d-reference/new_joint_vecs/012314.npy");
    const FeatureClip features = readFeatureClip(path);
    const FootContacts contacts = footContactsFromFeatures(features);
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
                "[foot lock] side %d: ankle travel while planted %.1f mm -> %.1f mm, worst step "
                "%.1f -> %.1f mm\n",
                side, a.total * 1000, b.total * 1000, a.worst * 1000, b.worst * 1000);
            // HumanML3D flags contact below ~4.5 cm per frame, so the clip's planted feet
            // slide; the hold follows them only beyond a 3% leash.
            EXPECT_LT(b.total, 0.5f * a.total);
            EXPECT_LE(b.worst, a.worst + 1e-4f);
        }
        // Frames far from any contact are untouched; leg bones keep their lengths everywhere.
        int untouched = 0;
        for (int f = 0; f < before.frames; ++f) {
            bool near = false;
            for (int k = std::max(0, f - 4); k < std::min(before.frames, f + 5); ++k)
                near = near || contacts[k][0] > 0.5f || contacts[k][2] > 0.5f;
            if (near) continue;
            ++untouched;
            for (int b = 0; b < before.bones; ++b)
                EXPECT_GT(std::fabs(glm::dot(before.rotation(f, b), after.rotation(f, b))),
                          1.0f - 1e-6f);
        }
        std::printf("[foot lock] %d frames away from contacts unchanged\n", untouched);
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

TEST(FootLock, RejectsMismatchedContacts) {
    const Skeleton s = makeMannequin().skeleton;
    const JointMap map = autoJointMap(s, "mannequin");
    Animation a = restAnimation(s, 10, 20.0f);
    EXPECT_THROW(applyFootLock(s, map, a, FootContacts(9)), std::runtime_error);
}

}  // namespace
}  // namespace come
