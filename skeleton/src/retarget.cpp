// Position-driven retargeting with minimal (or clip-given, rate-limited) twist.
#include "come/skeleton/retarget.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <glm/gtc/matrix_transform.hpp>

namespace come {
namespace {

constexpr float kPi = 3.14159265358979f;

glm::vec3 safeNormalize(const glm::vec3& v, const glm::vec3& fallback) {
    const float len = glm::length(v);
    return len > 1e-9f ? v / len : fallback;
}

// Orthonormal frame: Y along `up`, X along `across` made perpendicular; Z = X x Y.
bool makeFrame(const glm::vec3& up, const glm::vec3& across, glm::mat3& out) {
    const float ul = glm::length(up);
    if (!(ul > 1e-9f)) return false;
    const glm::vec3 y = up / ul;
    const glm::vec3 xp = across - glm::dot(across, y) * y;
    const float xl = glm::length(xp);
    if (!(xl > 1e-6f * std::max(1.0f, glm::length(across)))) return false;
    const glm::vec3 x = xp / xl;
    out = glm::mat3(x, y, glm::cross(x, y));
    return true;
}

enum class Kind { kFrame, kSwing, kLeaf };

struct Solve {
    int joint = -1, bone = -1;
    Kind kind = Kind::kLeaf;
    int centre = -1, left = -1, right = -1;  // kFrame: child joints
    int child = -1;                          // kSwing: child joint
    glm::mat3 restFrameT{1.0f};              // kFrame: transposed rest frame
    glm::vec3 localAxis{0.0f};               // kSwing: rest child direction in bone space
    bool aim = false;
    glm::quat restCorrection{1, 0, 0, 0};  // kSwing: clip rest frame -> character rest frame
    float twist = 0.0f;                    // kClipRotations: twist applied last frame
};

// The HumanML3D joint a bone of joint `j` points at, through unmapped joints.
std::vector<int> mappedChildren(const JointMap& map, int j) {
    std::vector<int> out;
    for (int c = 0; c < kNumJoints; ++c)
        if (map.bone[c] >= 0 && c != j && mappedParentJoint(map, c) == j) out.push_back(c);
    return out;
}

// The first joint below `j` on the way to `c` (to find HumanML3D's raw direction of the bone).
int firstStep(int j, int c) {
    int step = c;
    while (kJointParents[step] != j && kJointParents[step] >= 0) step = kJointParents[step];
    return step;
}

}  // namespace

glm::quat rotationBetween(const glm::vec3& a, const glm::vec3& b) {
    const float d = glm::dot(a, b);
    if (d < -0.999999f) {
        glm::vec3 axis = glm::cross(glm::vec3(1, 0, 0), a);
        if (glm::length(axis) < 1e-3f) axis = glm::cross(glm::vec3(0, 1, 0), a);
        return glm::angleAxis(kPi, glm::normalize(axis));
    }
    const glm::vec3 c = glm::cross(a, b);
    return glm::normalize(glm::quat(1.0f + d, c.x, c.y, c.z));
}

float restLegLength(const Skeleton& skeleton, const JointMap& map) {
    const auto g = skeleton.restGlobals();
    auto pos = [&](int joint) { return glm::vec3(g[map.bone[joint]][3]); };
    return 0.5f * (glm::distance(pos(kLeftHip), pos(kLeftKnee)) +
                   glm::distance(pos(kLeftKnee), pos(kLeftAnkle)) +
                   glm::distance(pos(kRightHip), pos(kRightKnee)) +
                   glm::distance(pos(kRightKnee), pos(kRightAnkle)));
}

double meanLegLength(const JointClip& joints) {
    double sum = 0.0;
    for (int f = 0; f < joints.frames; ++f)
        sum += 0.5 * (glm::distance(joints.at(f, kLeftHip), joints.at(f, kLeftKnee)) +
                      glm::distance(joints.at(f, kLeftKnee), joints.at(f, kLeftAnkle)) +
                      glm::distance(joints.at(f, kRightHip), joints.at(f, kRightKnee)) +
                      glm::distance(joints.at(f, kRightKnee), joints.at(f, kRightAnkle)));
    return sum / std::max(1, joints.frames);
}

float legLengthScale(const Skeleton& skeleton, const JointMap& map, const JointClip& joints) {
    const float character = restLegLength(skeleton, map);
    const double clip = meanLegLength(joints);
    if (!(character > 1e-9f) || !(clip > 1e-6) || !std::isfinite(character))
        throw std::runtime_error("retarget: degenerate leg length (character " +
                                 std::to_string(character) + ", clip " + std::to_string(clip) +
                                 ")");
    return static_cast<float>(character / clip);
}

RetargetResult retarget(const Skeleton& skeleton, const JointMap& map, const RetargetInput& input,
                        const RetargetOptions& options) {
    validateJointMap(map, skeleton, "retarget");
    const JointClip& src = input.joints;
    if (src.frames < 1 || src.positions.size() != static_cast<size_t>(src.frames) * kNumJoints)
        throw std::runtime_error("retarget: the clip has no frames or a wrong size");
    for (size_t i = 0; i < src.positions.size(); ++i) {
        const glm::vec3& p = src.positions[i];
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
            throw std::runtime_error(
                "retarget: frame " + std::to_string(i / kNumJoints) + " joint " +
                std::string(jointName(static_cast<int>(i % kNumJoints))) + " is not finite");
    }
    if (!(input.fps > 0.0f && input.fps <= 1000.0f))
        throw std::runtime_error("retarget: fps must be in (0, 1000]");
    const bool clipTwist = options.twist == TwistSource::kClipRotations;
    if (clipTwist && input.rotations.size() != static_cast<size_t>(src.frames))
        throw std::runtime_error(
            "retarget: twist from clip rotations needs one rotation set per frame (" +
            std::to_string(input.rotations.size()) + " for " + std::to_string(src.frames) +
            " frames)");

    const int nb = static_cast<int>(skeleton.bones.size());
    const float scale = legLengthScale(skeleton, map, src);
    const auto restG = skeleton.restGlobals();
    std::vector<glm::quat> restRot(nb);
    std::vector<glm::vec3> restPos(nb);
    for (int b = 0; b < nb; ++b) {
        const Bone& bone = skeleton.bones[b];
        restRot[b] = bone.parent >= 0 ? restRot[bone.parent] * bone.rotation : bone.rotation;
        restPos[b] = glm::vec3(restG[b][3]);
    }
    auto restAt = [&](int joint) { return restPos[map.bone[joint]]; };

    // Facing of the character's rest pose relative to HumanML3D's (+Z forward, +X left), for
    // the clip-twist correspondence.
    glm::quat facing(1, 0, 0, 0);
    {
        glm::mat3 m;
        const int up =
            map.bone[kSpine1] >= 0 ? kSpine1 : (map.bone[kSpine2] >= 0 ? kSpine2 : kSpine3);
        if (makeFrame(restAt(up) - restAt(kPelvis), restAt(kLeftHip) - restAt(kRightHip), m))
            facing = glm::quat_cast(m);
    }

    // Per mapped joint: how its bone is solved.
    std::vector<Solve> solveOfBone(nb);
    std::vector<bool> solved(nb, false);
    for (int j = 0; j < kNumJoints; ++j) {
        if (map.bone[j] < 0) continue;
        Solve s;
        s.joint = j;
        s.bone = map.bone[j];
        const auto children = mappedChildren(map, j);
        for (int c : children) {
            if (kMirrorJoint[c] == c)
                s.centre = c;
            else if (std::find(children.begin(), children.end(), kMirrorJoint[c]) != children.end())
                (jointName(c)[0] == 'l' ? s.left : s.right) = c;
        }
        glm::mat3 rest;
        if (s.centre >= 0 && s.left >= 0 && s.right >= 0 &&
            makeFrame(restAt(s.centre) - restAt(j), restAt(s.left) - restAt(s.right), rest)) {
            s.kind = Kind::kFrame;
            s.restFrameT = glm::transpose(rest);
        } else if (!children.empty()) {
            s.kind = Kind::kSwing;
            s.child = s.centre >= 0 ? s.centre : children.front();
            const glm::vec3 restDir = restAt(s.child) - restAt(j);
            if (!(glm::length(restDir) > 1e-9f))
                throw std::runtime_error("retarget: bones '" + skeleton.bones[s.bone].name +
                                         "' and '" + skeleton.bones[map.bone[s.child]].name +
                                         "' coincide at rest");
            const glm::vec3 a = glm::normalize(restDir);
            s.localAxis = glm::inverse(restRot[s.bone]) * a;
            double clipLength = 0.0;
            for (int f = 0; f < src.frames; ++f)
                clipLength += glm::distance(src.at(f, s.child), src.at(f, j));
            clipLength = clipLength / src.frames * scale;
            s.aim =
                std::fabs(glm::length(restDir) - clipLength) < options.aimTolerance * clipLength;
            const glm::vec3 raw = glm::normalize(kRawOffsets[firstStep(j, s.child)]);
            s.restCorrection = facing * rotationBetween(raw, glm::inverse(facing) * a);
        }
        solveOfBone[s.bone] = s;
        solved[s.bone] = true;
    }

    RetargetResult result;
    result.scale = scale;
    Animation& anim = result.animation;
    anim = restAnimation(skeleton, src.frames, input.fps);
    if (options.inPlace) anim.rootTrack.assign(src.frames, glm::vec3(0.0f));
    const int pelvisBone = map.bone[kPelvis];
    const float maxTwist = options.maxTwistDegreesPerSecond * kPi / 180.0f / input.fps;

    std::vector<glm::mat4> G(nb);
    std::vector<glm::quat> R(nb);
    std::vector<glm::vec3> target(kNumJoints);
    std::vector<glm::quat> lastFrameRotation(nb, glm::quat(1, 0, 0, 0));
    std::array<glm::quat, kNumJoints> clipGlobal;
    for (int f = 0; f < src.frames; ++f) {
        glm::vec3 removed(0.0f);
        if (options.inPlace) {
            const glm::vec3 root = src.at(f, kPelvis) * scale;
            removed =
                glm::vec3(root.x - restPos[pelvisBone].x, 0.0f, root.z - restPos[pelvisBone].z);
            anim.rootTrack[f] = removed;
        }
        for (int j = 0; j < kNumJoints; ++j) target[j] = src.at(f, j) * scale - removed;
        if (clipTwist) {
            // Global rotation of the clip's bone ending at each joint (HumanML3D's FK chains).
            const auto& q = input.rotations[f];
            clipGlobal.fill(q[0]);
            for (const auto& chain : kKinematicChains) {
                glm::quat acc = q[0];
                for (size_t i = 1; i < chain.size(); ++i) {
                    acc = acc * q[chain[i]];
                    clipGlobal[chain[i]] = glm::normalize(acc);
                }
            }
        }
        for (int b = 0; b < nb; ++b) {
            const Bone& bone = skeleton.bones[b];
            const int p = bone.parent;
            const glm::mat4 parentG = p >= 0 ? G[p] : glm::mat4(1.0f);
            const glm::quat parentR = p >= 0 ? R[p] : glm::quat(1, 0, 0, 0);
            glm::vec3 t = bone.translation;
            if (b == pelvisBone)
                t = glm::vec3(glm::inverse(parentG) * glm::vec4(target[kPelvis], 1.0f));
            glm::quat local = bone.rotation;
            if (solved[b]) {
                Solve& s = solveOfBone[b];
                const glm::quat r0 = parentR * bone.rotation;
                const glm::vec3 here = glm::vec3(parentG * glm::vec4(t, 1.0f));
                glm::quat rg = r0;
                if (s.kind == Kind::kFrame) {
                    glm::mat3 now;
                    if (makeFrame(target[s.centre] - here, target[s.left] - target[s.right], now))
                        rg = glm::normalize(glm::quat_cast(now * s.restFrameT) * restRot[b]);
                    else
                        rg = parentR * lastFrameRotation[b];  // degenerate: keep last frame's
                } else if (s.kind == Kind::kSwing) {
                    const glm::vec3 dir0 = r0 * s.localAxis;
                    const glm::vec3 copy = src.at(f, s.child) - src.at(f, s.joint);
                    const glm::vec3 d = safeNormalize(s.aim ? target[s.child] - here : copy, dir0);
                    rg = glm::normalize(rotationBetween(safeNormalize(dir0, d), d) * r0);
                    if (clipTwist) {
                        glm::quat ref = clipGlobal[firstStep(s.joint, s.child)] *
                                        glm::inverse(s.restCorrection) * restRot[b];
                        ref = rotationBetween(safeNormalize(ref * s.localAxis, d), d) * ref;
                        glm::quat diff = ref * glm::inverse(rg);  // a rotation about d
                        float phi =
                            2.0f *
                            std::atan2(glm::dot(glm::vec3(diff.x, diff.y, diff.z), d), diff.w);
                        if (f > 0) {
                            while (phi - s.twist > kPi) phi -= 2 * kPi;
                            while (phi - s.twist < -kPi) phi += 2 * kPi;
                            phi = s.twist + std::clamp(phi - s.twist, -maxTwist, maxTwist);
                        }
                        s.twist = phi;
                        rg = glm::normalize(glm::angleAxis(phi, d) * rg);
                    }
                }
                local = glm::normalize(glm::inverse(parentR) * rg);
                lastFrameRotation[b] = local;
            }
            anim.rotation(f, b) = local;
            anim.translation(f, b) = t;
            R[b] = parentR * local;
            G[b] = parentG * composeTrs(t, local, bone.scale);
        }
    }
    makeRotationsContinuous(anim);
    return result;
}

JointClip characterJointPositions(const Skeleton& skeleton, const JointMap& map,
                                  const Animation& animation, float scale) {
    JointClip out(animation.frames);
    for (int f = 0; f < animation.frames; ++f) {
        const auto pos = animationGlobalPositions(skeleton, animation, f);
        for (int j = 0; j < kNumJoints; ++j) {
            int k = j;
            while (k >= 0 && map.bone[k] < 0) k = kJointParents[k];
            glm::vec3 p = k >= 0 ? pos[map.bone[k]] : glm::vec3(0.0f);
            if (!animation.rootTrack.empty()) p += animation.rootTrack[f];
            out.at(f, j) = p / scale;
        }
    }
    return out;
}

}  // namespace come
