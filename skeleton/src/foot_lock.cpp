#include "come/skeleton/foot_lock.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "come/skeleton/foot_hold.hpp"
#include "come/skeleton/retarget.hpp"

namespace come {
namespace {

// Global rotation of bone b at frame f (products of local rotations; uniform scales assumed).
glm::quat globalRotation(const Skeleton& s, const Animation& a, int f, int b) {
    glm::quat r = a.rotation(f, b);
    for (int p = s.bones[b].parent; p >= 0; p = s.bones[p].parent) r = a.rotation(f, p) * r;
    return r;
}

}  // namespace

FootContacts footContactsFromFeatures(const FeatureClip& features) {
    FootContacts out(features.frames);
    for (int f = 0; f < features.frames; ++f)
        for (int k = 0; k < 4; ++k) out[f][k] = features.frame(f)[columns::kFootContacts + k];
    return out;
}

FootLockReport applyFootLock(const Skeleton& skeleton, const JointMap& map, Animation& anim,
                             const FootContacts& contacts, const FootLockOptions& options) {
    validateJointMap(map, skeleton, "foot lock");
    if (static_cast<int>(contacts.size()) != anim.frames)
        throw std::runtime_error("foot lock: " + std::to_string(contacts.size()) +
                                 " contact frames for an animation of " +
                                 std::to_string(anim.frames));
    FootLockReport report;
    const int n = anim.frames;
    for (int side = 0; side < 2; ++side) {
        const int hip = map.bone[side == 0 ? kLeftHip : kRightHip];
        const int knee = map.bone[side == 0 ? kLeftKnee : kRightKnee];
        const int ankle = map.bone[side == 0 ? kLeftAnkle : kRightAnkle];
        // Contact runs (the ankle's channel: a toe-only contact is a heel lifting off, where
        // the ankle must move) and the hold weight around them.
        std::vector<bool> planted(n);
        for (int f = 0; f < n; ++f) {
            const float c = contacts[f][2 * side];
            planted[f] = std::isfinite(c) && c > options.contactThreshold;
        }
        std::vector<glm::vec3> ankleAt(n);
        for (int f = 0; f < n; ++f)
            ankleAt[f] = glm::vec3(animationGlobals(skeleton, anim, f)[ankle][3]);
        float legLength = 0.0f;
        {
            const auto g = animationGlobals(skeleton, anim, 0);
            legLength = glm::distance(glm::vec3(g[hip][3]), glm::vec3(g[knee][3])) +
                        glm::distance(glm::vec3(g[knee][3]), glm::vec3(g[ankle][3]));
        }
        const FootHold hold = footHold(ankleAt, planted, options.leashFraction * legLength,
                                       options.blendFrames, options.minContactFrames);
        const std::vector<float>& weight = hold.weight;
        const std::vector<glm::vec3>& lock = hold.point;
        for (int f = 0; f < n; ++f) {
            if (weight[f] <= 0.0f) continue;
            ++report.lockedFrames[side];
            const auto g = animationGlobals(skeleton, anim, f);
            const glm::vec3 H(g[hip][3]), K(g[knee][3]), A(g[ankle][3]);
            const glm::vec3 T = glm::mix(A, lock[f], weight[f]);
            const TwoBoneSolution leg = solveTwoBone(H, K, A, T);
            if (!leg.solved) continue;
            const glm::vec3 newK = leg.knee, newA = leg.ankle;
            const glm::quat ankleGlobal = globalRotation(skeleton, anim, f, ankle);
            // Rotate the hip bone so the knee moves to newK, then the knee bone for the ankle.
            const glm::quat hipG = globalRotation(skeleton, anim, f, hip);
            const glm::quat d1 = rotationBetween(glm::normalize(K - H), glm::normalize(newK - H));
            const int hipParent = skeleton.bones[hip].parent;
            const glm::quat hipParentG = hipParent >= 0
                                             ? globalRotation(skeleton, anim, f, hipParent)
                                             : glm::quat(1, 0, 0, 0);
            anim.rotation(f, hip) = glm::normalize(glm::inverse(hipParentG) * (d1 * hipG));
            const glm::quat kneeG = globalRotation(skeleton, anim, f, knee);
            const glm::vec3 kneeToAnkle = d1 * (A - K);
            const glm::quat d2 =
                rotationBetween(glm::normalize(kneeToAnkle), glm::normalize(newA - newK));
            const int kneeParent = skeleton.bones[knee].parent;
            anim.rotation(f, knee) = glm::normalize(
                glm::inverse(globalRotation(skeleton, anim, f, kneeParent)) * (d2 * kneeG));
            const int ankleParent = skeleton.bones[ankle].parent;
            anim.rotation(f, ankle) = glm::normalize(
                glm::inverse(globalRotation(skeleton, anim, f, ankleParent)) * ankleGlobal);
            report.maxCorrection = std::max(report.maxCorrection, glm::distance(A, newA));
        }
    }
    makeRotationsContinuous(anim);
    return report;
}

}  // namespace come
