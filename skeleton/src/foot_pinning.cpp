#include "come/skeleton/foot_pinning.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "come/skeleton/foot_hold.hpp"
#include "come/skeleton/quaternion.hpp"

namespace come {
namespace {

using Vec3f = Vec3<float>;
using Quatf = Quat<float>;

glm::vec3 ground(const glm::vec3& v) {
    return {v.x, 0.0f, v.z};
}

}  // namespace

void setJointPositions(FeatureClip& clip, const JointClip& world, const std::vector<int>& joints) {
    if (world.frames != clip.frames)
        throw std::invalid_argument("setJointPositions: joint and feature frames differ");
    std::vector<glm::quat> rotation;
    std::vector<glm::vec3> root;
    recoverRoot(clip, rotation, root);
    for (int t = 0; t < clip.frames; ++t) {
        float* row = clip.frame(t);
        const Quatf toBody = rotation[t];  // world -> the root's heading (jointsFromFeatures'
                                           // inverse)
        for (int j : joints) {
            if (j < 1 || j >= kNumJoints)
                throw std::invalid_argument("setJointPositions: joint out of range");
            glm::vec3 p = world.at(t, j);
            p.x -= root[t].x;
            p.z -= root[t].z;
            const Vec3f local = qrot(toBody, Vec3f(p.x, p.y, p.z));
            float* ric = row + columns::kJointPositions + 3 * (j - 1);
            ric[0] = local.x;
            ric[1] = local.y;
            ric[2] = local.z;
            if (t + 1 < clip.frames) {
                const glm::vec3 step = world.at(t + 1, j) - world.at(t, j);
                const Vec3f v = qrot(toBody, Vec3f(step.x, step.y, step.z));
                float* vel = row + columns::kJointVelocities + 3 * j;
                vel[0] = v.x;
                vel[1] = v.y;
                vel[2] = v.z;
            }
        }
    }
}

FeatureClip pinPlantedFeet(const FeatureClip& clip, const FootPinOptions& options,
                           FootPinReport* report) {
    FootPinReport local;
    JointClip joints = jointsFromFeatures(clip);
    const int n = clip.frames;
    for (int side = 0; side < 2; ++side) {
        const int hip = side == 0 ? kLeftHip : kRightHip;
        const int knee = side == 0 ? kLeftKnee : kRightKnee;
        const int ankle = side == 0 ? kLeftAnkle : kRightAnkle;
        const int toe = side == 0 ? kLeftFoot : kRightFoot;
        const float leg = glm::distance(joints.at(0, hip), joints.at(0, knee)) +
                          glm::distance(joints.at(0, knee), joints.at(0, ankle));
        // The ankle's and the toe's contacts are held apart: a heel strike plants the ankle
        // first, a heel lifting off leaves only the toe down.
        FootHold holds[2];
        for (int end = 0; end < 2; ++end) {
            const int joint = end == 0 ? ankle : toe;
            std::vector<glm::vec3> at(n);
            std::vector<bool> planted(n);
            for (int f = 0; f < n; ++f) at[f] = ground(joints.at(f, joint));
            for (int f = 0; f < n; ++f) {
                const float c = clip.frame(f)[columns::kFootContacts + 2 * side + end];
                // A generated contact channel can say "planted" on the frame a foot lands or
                // lifts while it still travels a decimetre: only frames slow on both sides
                // count, or the hold would yank the foot there.
                const float before = f > 0 ? glm::distance(at[f], at[f - 1]) : 0.0f;
                const float after = f + 1 < n ? glm::distance(at[f + 1], at[f]) : 0.0f;
                planted[f] = std::isfinite(c) && c > options.contactThreshold &&
                             std::max(before, after) < options.maxPlantedSpeed;
            }
            holds[end] = footHold(at, planted, options.leashFraction * leg, options.blendFrames,
                                  options.minContactFrames, HoldPoint::kCentre);
        }
        for (int f = 0; f < n; ++f) {
            const float wa = holds[0].weight[f], wt = holds[1].weight[f];
            if (wa <= 0.0f && wt <= 0.0f) continue;
            ++local.pinnedFrames[side];
            const glm::vec3 A = joints.at(f, ankle), T = joints.at(f, toe);
            // The foot moves as one over the ground, by its held ends' corrections mixed by
            // their weights (so a heel strike rolling onto the toe never switches abruptly).
            const glm::vec3 shift =
                (wa * (holds[0].point[f] - ground(A)) + wt * (holds[1].point[f] - ground(T))) *
                (std::max(wa, wt) / (wa + wt));
            // Out of the leg's reach the shift is shortened (bisection) rather than the ankle
            // pulled off its height: heights stay the motion's own.
            const glm::vec3 H = joints.at(f, hip);
            const float reach = 0.999f * (glm::distance(H, joints.at(f, knee)) +
                                          glm::distance(joints.at(f, knee), A));
            float scale = 1.0f;
            if (glm::distance(A + shift, H) > reach) {
                float lo = 0.0f, hi = 1.0f;
                for (int i = 0; i < 24; ++i) {
                    const float mid = 0.5f * (lo + hi);
                    (glm::distance(A + mid * shift, H) > reach ? hi : lo) = mid;
                }
                scale = lo;
            }
            const glm::vec3 reached = scale * shift;
            const TwoBoneSolution solved = solveTwoBone(H, joints.at(f, knee), A, A + reached);
            if (!solved.solved) continue;
            joints.at(f, knee) = solved.knee;
            joints.at(f, ankle) = A + reached;
            joints.at(f, toe) = T + reached;
            local.maxCorrection = std::max(local.maxCorrection, glm::length(reached));
        }
    }
    FeatureClip out = clip;
    setJointPositions(out, joints,
                      {kLeftKnee, kRightKnee, kLeftAnkle, kRightAnkle, kLeftFoot, kRightFoot});
    if (report) *report = local;
    return out;
}

}  // namespace come
