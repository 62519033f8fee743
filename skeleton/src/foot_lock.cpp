#include "come/skeleton/foot_lock.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "come/skeleton/retarget.hpp"

namespace come {
namespace {

// Global rotation of bone b at frame f (products of local rotations; uniform scales assumed).
glm::quat globalRotation(const Skeleton& s, const Animation& a, int f, int b) {
    glm::quat r = a.rotation(f, b);
    for (int p = s.bones[b].parent; p >= 0; p = s.bones[p].parent) r = a.rotation(f, p) * r;
    return r;
}

float smooth(float x) {
    x = std::clamp(x, 0.0f, 1.0f);
    return x * x * (3.0f - 2.0f * x);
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
        std::vector<float> weight(n, 0.0f);
        std::vector<glm::vec3> lock(n);
        std::vector<glm::vec3> ankleAt(n);
        for (int f = 0; f < n; ++f)
            ankleAt[f] = glm::vec3(animationGlobals(skeleton, anim, f)[ankle][3]);
        float legLength = 0.0f;
        {
            const auto g = animationGlobals(skeleton, anim, 0);
            legLength = glm::distance(glm::vec3(g[hip][3]), glm::vec3(g[knee][3])) +
                        glm::distance(glm::vec3(g[knee][3]), glm::vec3(g[ankle][3]));
        }
        const float leash = options.leashFraction * legLength;
        for (int f = 0; f < n;) {
            if (!planted[f]) {
                ++f;
                continue;
            }
            int end = f;
            while (end < n && planted[end]) ++end;
            if (end - f >= options.minContactFrames) {
                // The hold point starts where the contact starts and is dragged along only when
                // the clip's ankle gets further than the leash from it, so that long or drifting
                // contacts neither pop nor over-stretch the leg.
                std::vector<glm::vec3> hold(end - f);
                glm::vec3 at = ankleAt[f];
                for (int k = f; k < end; ++k) {
                    const glm::vec3 d = ankleAt[k] - at;
                    const float len = glm::length(d);
                    if (len > leash) at += d * (1.0f - leash / len);
                    hold[k - f] = at;
                }
                const int b = std::max(0, options.blendFrames);
                for (int k = std::max(0, f - b); k < std::min(n, end + b); ++k) {
                    float w = 1.0f;
                    glm::vec3 target =
                        k < f ? hold.front() : (k >= end ? hold.back() : hold[k - f]);
                    if (k < f) w = smooth(1.0f - static_cast<float>(f - k) / (b + 1));
                    if (k >= end) w = smooth(1.0f - static_cast<float>(k - end + 1) / (b + 1));
                    if (w > weight[k]) {
                        weight[k] = w;
                        lock[k] = target;
                    }
                }
            }
            f = end;
        }
        for (int f = 0; f < n; ++f) {
            if (weight[f] <= 0.0f) continue;
            ++report.lockedFrames[side];
            const auto g = animationGlobals(skeleton, anim, f);
            const glm::vec3 H(g[hip][3]), K(g[knee][3]), A(g[ankle][3]);
            const glm::vec3 T = glm::mix(A, lock[f], weight[f]);
            const float l1 = glm::distance(H, K), l2 = glm::distance(K, A);
            if (!(l1 > 1e-9f && l2 > 1e-9f)) continue;
            const glm::quat ankleGlobal = globalRotation(skeleton, anim, f, ankle);
            // Two-bone IK: the knee stays in the plane of hip, target and the current knee.
            glm::vec3 toT = T - H;
            float dist = glm::length(toT);
            if (!(dist > 1e-9f)) continue;
            const float reach =
                std::clamp(dist, std::fabs(l1 - l2) + 1e-4f * (l1 + l2), (l1 + l2) * 0.9999f);
            const glm::vec3 dir = toT / dist;
            glm::vec3 bend = (K - H) - glm::dot(K - H, dir) * dir;
            if (glm::length(bend) < 1e-6f * l1) bend = glm::cross(dir, glm::vec3(1, 0, 0));
            bend = glm::normalize(bend);
            const float cosA =
                std::clamp((l1 * l1 + reach * reach - l2 * l2) / (2 * l1 * reach), -1.0f, 1.0f);
            const glm::vec3 newK = H + l1 * (cosA * dir + std::sqrt(1 - cosA * cosA) * bend);
            const glm::vec3 newA = H + dir * reach;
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
