#include "test_rigs.hpp"

#include <cmath>
#include <string>

#include <glm/gtc/matrix_transform.hpp>

#include "come/skeleton/animation.hpp"
#include "come/skeleton/mannequin.hpp"
#include "come/skeleton/retarget.hpp"

namespace come::test {
namespace {

struct Spec {
    std::string name;
    std::string parent;  // "" for the root
    glm::vec3 position;  // global rest position, metres
};

// Builds a skeleton from global rest positions, each bone's local `axis` (0 = X, 1 = Y) pointing
// at its first child (an arbitrary but fixed twist), scaled to `unitsPerMetre`.
Skeleton build(const std::vector<Spec>& specs, int axis, float unitsPerMetre, float rootScale) {
    Skeleton s;
    std::vector<glm::quat> global;
    for (size_t i = 0; i < specs.size(); ++i) {
        glm::vec3 dir(0, 1, 0);
        for (size_t c = i + 1; c < specs.size(); ++c)
            if (specs[c].parent == specs[i].name &&
                glm::distance(specs[c].position, specs[i].position) > 1e-6f) {
                dir = glm::normalize(specs[c].position - specs[i].position);
                break;
            }
        const glm::vec3 from = axis == 0 ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
        // A fixed extra twist about the bone makes local frames unlike the world's.
        const glm::quat q = glm::angleAxis(0.7f, dir) * rotationBetween(from, dir);
        Bone b;
        b.name = specs[i].name;
        b.parent = specs[i].parent.empty() ? -1 : s.find(specs[i].parent);
        const glm::quat parentQ = b.parent >= 0 ? global[b.parent] : glm::quat(1, 0, 0, 0);
        const glm::vec3 parentP = b.parent >= 0 ? specs[b.parent].position : glm::vec3(0.0f);
        b.rotation = glm::normalize(glm::inverse(parentQ) * q);
        b.translation = glm::inverse(parentQ) * (specs[i].position - parentP) * unitsPerMetre;
        if (b.parent < 0) {
            b.scale = glm::vec3(rootScale);
            b.translation = specs[i].position * unitsPerMetre * rootScale;
        }
        global.push_back(q);
        s.bones.push_back(b);
    }
    // A root scale multiplies everything below: compensate the children's units.
    const auto g = s.restGlobals();
    for (size_t i = 0; i < s.bones.size(); ++i) s.bones[i].inverseBind = glm::inverse(g[i]);
    return s;
}

std::vector<glm::vec3> smplPositions() {
    const Skeleton smpl = smplSkeleton();
    const auto g = smpl.restGlobals();
    std::vector<glm::vec3> p;
    for (const auto& m : g) p.push_back(glm::vec3(m[3]));
    return p;
}

}  // namespace

Skeleton mixamoNamedSkeleton() {
    const auto p = smplPositions();
    const char* names[kNumJoints] = {
        "mixamorig:Hips",        "mixamorig:LeftUpLeg",    "mixamorig:RightUpLeg",
        "mixamorig:Spine",       "mixamorig:LeftLeg",      "mixamorig:RightLeg",
        "mixamorig:Spine1",      "mixamorig:LeftFoot",     "mixamorig:RightFoot",
        "mixamorig:Spine2",      "mixamorig:LeftToeBase",  "mixamorig:RightToeBase",
        "mixamorig:Neck",        "mixamorig:LeftShoulder", "mixamorig:RightShoulder",
        "mixamorig:Head",        "mixamorig:LeftArm",      "mixamorig:RightArm",
        "mixamorig:LeftForeArm", "mixamorig:RightForeArm", "mixamorig:LeftHand",
        "mixamorig:RightHand"};
    std::vector<Spec> specs;
    specs.push_back({"Armature", "", glm::vec3(0.0f)});
    for (int j = 0; j < kNumJoints; ++j)
        specs.push_back(
            {names[j], kJointParents[j] < 0 ? "Armature" : names[kJointParents[j]], p[j]});
    const glm::vec3 x(1, 0, 0);
    specs.push_back({"mixamorig:HeadTop_End", names[kHead], p[kHead] + glm::vec3(0, 0.18f, 0)});
    specs.push_back({"mixamorig:LeftHandIndex1", names[kLeftWrist], p[kLeftWrist] + 0.08f * x});
    specs.push_back(
        {"mixamorig:LeftHandIndex2", "mixamorig:LeftHandIndex1", p[kLeftWrist] + 0.11f * x});
    specs.push_back({"mixamorig:RightHandIndex1", names[kRightWrist], p[kRightWrist] - 0.08f * x});
    specs.push_back(
        {"mixamorig:LeftToe_End", names[kLeftFoot], p[kLeftFoot] + glm::vec3(0, 0, 0.05f)});
    // Bones in centimetres under an Armature scaled by 0.01, as Mixamo exports come.
    Skeleton s = build(specs, 1, 100.0f, 1.0f);
    s.bones[0].scale = glm::vec3(0.01f);
    const auto g = s.restGlobals();
    for (size_t i = 0; i < s.bones.size(); ++i) s.bones[i].inverseBind = glm::inverse(g[i]);
    return s;
}

Skeleton bandaiNamedSkeleton() {
    const auto p = smplPositions();
    // The Bandai rig has two spine bones (Spine, Chest): spine2 stays unmapped.
    std::vector<Spec> specs = {
        {"joint_Root", "", glm::vec3(0.0f)},
        {"Hips", "joint_Root", p[kPelvis]},
        {"Spine", "Hips", p[kSpine1]},
        {"Chest", "Spine", p[kSpine3]},
        {"Neck", "Chest", p[kNeck]},
        {"Head", "Neck", p[kHead]},
        {"Shoulder_L", "Chest", p[kLeftCollar]},
        {"UpperArm_L", "Shoulder_L", p[kLeftShoulder]},
        {"LowerArm_L", "UpperArm_L", p[kLeftElbow]},
        {"Hand_L", "LowerArm_L", p[kLeftWrist]},
        {"Shoulder_R", "Chest", p[kRightCollar]},
        {"UpperArm_R", "Shoulder_R", p[kRightShoulder]},
        {"LowerArm_R", "UpperArm_R", p[kRightElbow]},
        {"Hand_R", "LowerArm_R", p[kRightWrist]},
        {"UpperLeg_L", "Hips", p[kLeftHip]},
        {"LowerLeg_L", "UpperLeg_L", p[kLeftKnee]},
        {"Foot_L", "LowerLeg_L", p[kLeftAnkle]},
        {"Toes_L", "Foot_L", p[kLeftFoot]},
        {"UpperLeg_R", "Hips", p[kRightHip]},
        {"LowerLeg_R", "UpperLeg_R", p[kRightKnee]},
        {"Foot_R", "LowerLeg_R", p[kRightAnkle]},
        {"Toes_R", "Foot_R", p[kRightFoot]},
    };
    return build(specs, 0, 100.0f, 1.0f);
}

JointClip rotateClip(const JointClip& clip, float degrees) {
    const glm::quat q = glm::angleAxis(glm::radians(degrees), glm::vec3(0, 1, 0));
    JointClip out = clip;
    for (auto& p : out.positions) p = q * p;
    return out;
}

float maxFrameToFrameDegrees(const Animation& a, int* bone, int* frame) {
    float worst = 0.0f;
    for (int f = 1; f < a.frames; ++f)
        for (int b = 0; b < a.bones; ++b) {
            const float d = std::fabs(glm::dot(a.rotation(f, b), a.rotation(f - 1, b)));
            const float deg = glm::degrees(2.0f * std::acos(std::min(1.0f, d)));
            if (deg > worst) {
                worst = deg;
                if (bone) *bone = b;
                if (frame) *frame = f;
            }
        }
    return worst;
}

float maxTwistJumpDegrees(const Skeleton& s, const JointMap& map, const Animation& a, int* joint,
                          int* frame) {
    float worst = 0.0f;
    std::vector<glm::quat> prevR;
    std::vector<glm::vec3> prevP;
    for (int f = 0; f < a.frames; ++f) {
        std::vector<glm::quat> R(s.bones.size());
        for (size_t b = 0; b < s.bones.size(); ++b)
            R[b] = s.bones[b].parent >= 0
                       ? R[s.bones[b].parent] * a.rotation(f, static_cast<int>(b))
                       : a.rotation(f, static_cast<int>(b));
        const auto P = animationGlobalPositions(s, a, f);
        if (f > 0)
            for (int j = 0; j < kNumJoints; ++j) {
                if (map.bone[j] < 0) continue;
                int child = -1;
                for (int c = 0; c < kNumJoints; ++c)
                    if (map.bone[c] >= 0 && mappedParentJoint(map, c) == j && child < 0) child = c;
                if (child < 0) continue;
                const int b = map.bone[j], cb = map.bone[child];
                const glm::vec3 d0 = glm::normalize(prevP[cb] - prevP[b]),
                                d1 = glm::normalize(P[cb] - P[b]);
                const glm::quat delta = R[b] * glm::inverse(prevR[b]);
                const glm::quat twist = glm::inverse(rotationBetween(d0, d1)) * delta;  // about d0
                const float deg =
                    glm::degrees(2.0f * std::acos(std::min(1.0f, std::fabs(twist.w))));
                if (deg > worst) {
                    worst = deg;
                    if (joint) *joint = j;
                    if (frame) *frame = f;
                }
            }
        prevR = R;
        prevP = P;
    }
    return worst;
}

}  // namespace come::test
