// Built-in skeletons and the generated mannequin.
#include "come/skeleton/mannequin.hpp"

#include <array>
#include <cmath>

#include "come/skeleton/humanml3d.hpp"
#include "come/skeleton/target_skeleton.hpp"

namespace come {
namespace {

// T-pose directions (Y up, facing +Z, the character's left at +X as in HumanML3D). The pelvis
// (hips, spine1) and the chest (neck, collars) are rigid in HumanML3D's joints; their directions
// here are measured on humanml3d-reference/new_joints/012314.npy (constant to 1e-5 over the clip)
// in the frame whose Y is the spine1 (neck) direction and whose X points from right to left.
// HumanML3D's own raw directions hang the arms down; a T-pose keeps the mesh's arms clear of
// the body and is what engines expect of a bind pose.
const std::array<glm::vec3, kNumJoints> kTPoseDirections = {
    {{0, 0, 0},
     {0.54664f, -0.80146f, -0.24259f},   // l_hip
     {-0.58408f, -0.77915f, -0.22756f},  // r_hip
     {0, 1, 0},
     {0, -1, 0},
     {0, -1, 0},
     {0, 1, 0},
     {0, -1, 0},
     {0, -1, 0},
     {0, 1, 0},
     {0, -0.42f, 0.91f},  // l_foot: the toes sit lower than the ankle
     {0, -0.42f, 0.91f},
     {0, 1, 0},                         // neck
     {0.50725f, 0.85474f, -0.11008f},   // l_collar
     {-0.51601f, 0.85006f, -0.10555f},  // r_collar
     {0, 1, 0},                         // head
     {1, 0, 0},
     {-1, 0, 0},
     {1, 0, 0},
     {-1, 0, 0},
     {1, 0, 0},
     {-1, 0, 0}}};

Bone makeBone(std::string name, int parent, glm::vec3 translation) {
    Bone b;
    b.name = std::move(name);
    b.parent = parent;
    b.translation = translation;
    return b;
}

void setInverseBinds(Skeleton& s) {
    const auto g = s.restGlobals();
    for (size_t i = 0; i < s.bones.size(); ++i) s.bones[i].inverseBind = glm::inverse(g[i]);
}

// A box from `from` to `to` (model space) with the given width (along `widthHint` made
// perpendicular to the axis) and depth, rigidly bound to `bone`. Flat normals: 24 vertices.
void addBox(SkinnedMesh& mesh, int bone, glm::vec3 from, glm::vec3 to, float width, float depth,
            glm::vec3 widthHint) {
    const glm::vec3 axis = to - from;
    const float length = glm::length(axis);
    const glm::vec3 a = axis / length;
    glm::vec3 u = widthHint - glm::dot(widthHint, a) * a;
    if (glm::length(u) < 1e-4f) u = glm::abs(a.y) < 0.9f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0);
    u = glm::normalize(u - glm::dot(u, a) * a);
    const glm::vec3 v = glm::cross(a, u);
    const glm::vec3 centre = (from + to) * 0.5f;
    const glm::vec3 half[3] = {u * (width / 2), v * (depth / 2), a * (length / 2)};
    // Each face: normal axis k with sign s; its four corners counter-clockwise seen from outside.
    for (int k = 0; k < 3; ++k)
        for (int s = -1; s <= 1; s += 2) {
            const glm::vec3 n = glm::normalize(half[k]) * static_cast<float>(s);
            const glm::vec3 p = half[(k + 1) % 3], q = half[(k + 2) % 3];
            const glm::vec3 c = centre + half[k] * static_cast<float>(s);
            glm::vec3 corners[4] = {c - p - q, c + p - q, c + p + q, c - p + q};
            const uint32_t base = static_cast<uint32_t>(mesh.positions.size());
            for (const glm::vec3& corner : corners) {
                mesh.positions.push_back(corner);
                mesh.normals.push_back(n);
                mesh.joints.push_back(glm::u16vec4(static_cast<uint16_t>(bone), 0, 0, 0));
                mesh.weights.push_back(glm::vec4(1, 0, 0, 0));
            }
            const bool flip =
                glm::dot(glm::cross(corners[1] - corners[0], corners[2] - corners[0]), n) < 0;
            const uint32_t tri[6] = {0, 1, 2, 0, 2, 3};
            for (int t = 0; t < 6; t += 3) {
                mesh.indices.push_back(base + tri[t]);
                mesh.indices.push_back(base + tri[flip ? t + 2 : t + 1]);
                mesh.indices.push_back(base + tri[flip ? t + 1 : t + 2]);
            }
        }
}

}  // namespace

std::string_view smplBoneName(int joint) {
    static constexpr std::string_view names[kNumJoints] = {
        "Pelvis",  "L_Hip",    "R_Hip",    "Spine1", "L_Knee",     "R_Knee",
        "Spine2",  "L_Ankle",  "R_Ankle",  "Spine3", "L_Foot",     "R_Foot",
        "Neck",    "L_Collar", "R_Collar", "Head",   "L_Shoulder", "R_Shoulder",
        "L_Elbow", "R_Elbow",  "L_Wrist",  "R_Wrist"};
    if (joint < 0 || joint >= kNumJoints) return "invalid";
    return names[joint];
}

Skeleton smplSkeleton() {
    const SkeletonOffsets& target = humanml3dTargetOffsets();
    Skeleton s;
    for (int j = 0; j < kNumJoints; ++j) {
        const glm::vec3 offset =
            glm::normalize(kTPoseDirections[j] + glm::vec3(j == 0 ? 1e-9f : 0.0f)) *
            glm::length(target[j]);
        s.bones.push_back(makeBone(std::string(smplBoneName(j)), kJointParents[j],
                                   j == 0 ? glm::vec3(0.0f) : offset));
    }
    // Pelvis height so that the ankles sit at the feet's drop above the floor.
    const float legs = 0.80146f * glm::length(target[kLeftHip]) + glm::length(target[kLeftKnee]) +
                       glm::length(target[kLeftAnkle]) + 0.42f * glm::length(target[kLeftFoot]);
    s.bones[kPelvis].translation = glm::vec3(0.0f, legs, 0.0f);
    setInverseBinds(s);
    return s;
}

Skeleton bandaiSkeleton() {
    // Bone lengths (cm) measured from the OFFSET lines of the dataset's BVH header (the rig is
    // the same in every clip); the header's axes put every bone along its local X, so the
    // T-pose directions come from the body plan instead.
    struct Def {
        const char* name;
        const char* parent;
        glm::vec3 offset;
    };
    const float toes = 11.7543f;
    const Def defs[] = {
        {"joint_Root", nullptr, {0, 0, 0}},
        {"Hips", "joint_Root", {0, 2.19248f + 39.0811f + 40.9854f + 0.42f * toes, 0}},
        {"Spine", "Hips", {0, 15.7357f, 0}},
        {"Chest", "Spine", {0, 8.98455f, 0}},
        {"Neck", "Chest", {0, 16.3773f, 0}},
        {"Head", "Neck", {0, 6.45672f, 0}},
        {"Shoulder_L", "Chest", {4.98039f, 12.9942f, 0}},
        {"UpperArm_L", "Shoulder_L", {5.34809f, 0, 0}},
        {"LowerArm_L", "UpperArm_L", {24.3286f, 0, 0}},
        {"Hand_L", "LowerArm_L", {22.2916f, 0, 0}},
        {"Shoulder_R", "Chest", {-4.98039f, 12.9945f, 0}},
        {"UpperArm_R", "Shoulder_R", {-5.34813f, 0, 0}},
        {"LowerArm_R", "UpperArm_R", {-24.3289f, 0, 0}},
        {"Hand_R", "LowerArm_R", {-22.2915f, 0, 0}},
        {"UpperLeg_L", "Hips", {6.46944f, -2.19248f, 0}},
        {"LowerLeg_L", "UpperLeg_L", {0, -39.0811f, 0}},
        {"Foot_L", "LowerLeg_L", {0, -40.9854f, 0}},
        {"Toes_L", "Foot_L", {0, -0.42f * toes, 0.91f * toes}},
        {"UpperLeg_R", "Hips", {-6.46944f, -2.19251f, 0}},
        {"LowerLeg_R", "UpperLeg_R", {0, -39.0811f, 0}},
        {"Foot_R", "LowerLeg_R", {0, -40.9854f, 0}},
        {"Toes_R", "Foot_R", {0, -0.42f * toes, 0.91f * toes}},
    };
    Skeleton s;
    for (const Def& d : defs)
        s.bones.push_back(makeBone(d.name, d.parent ? s.find(d.parent) : -1, d.offset));
    setInverseBinds(s);
    return s;
}

Character makeMannequin() {
    Character ch;
    ch.name = "COME mannequin";
    ch.skeleton = smplSkeleton();
    const auto g = ch.skeleton.restGlobals();
    auto at = [&](int j) { return glm::vec3(g[j][3]); };
    SkinnedMesh body;
    body.name = "mannequin";
    body.material = 0;
    const glm::vec3 X(1, 0, 0), Z(0, 0, 1);
    // Pelvis: a block spanning the hips.
    addBox(body, kPelvis, at(kPelvis) + glm::vec3(0, -0.09f, 0),
           at(kPelvis) + glm::vec3(0, 0.06f, 0), glm::distance(at(kLeftHip), at(kRightHip)) + 0.12f,
           0.19f, X);
    const struct {
        int joint, child;
        float width, depth;
        glm::vec3 hint;
    } segments[] = {
        {kLeftHip, kLeftKnee, 0.14f, 0.14f, X},
        {kRightHip, kRightKnee, 0.14f, 0.14f, X},
        {kLeftKnee, kLeftAnkle, 0.11f, 0.11f, X},
        {kRightKnee, kRightAnkle, 0.11f, 0.11f, X},
        {kLeftAnkle, kLeftFoot, 0.09f, 0.06f, X},
        {kRightAnkle, kRightFoot, 0.09f, 0.06f, X},
        {kSpine1, kSpine2, 0.28f, 0.17f, X},
        {kSpine2, kSpine3, 0.30f, 0.18f, X},
        {kSpine3, kNeck, 0.34f, 0.19f, X},
        {kNeck, kHead, 0.09f, 0.09f, X},
        {kLeftCollar, kLeftShoulder, 0.10f, 0.10f, Z},
        {kRightCollar, kRightShoulder, 0.10f, 0.10f, Z},
        {kLeftShoulder, kLeftElbow, 0.09f, 0.09f, Z},
        {kRightShoulder, kRightElbow, 0.09f, 0.09f, Z},
        {kLeftElbow, kLeftWrist, 0.075f, 0.075f, Z},
        {kRightElbow, kRightWrist, 0.075f, 0.075f, Z},
    };
    for (const auto& s : segments)
        addBox(body, s.joint, at(s.joint), at(s.child), s.width, s.depth, s.hint);
    // Leaves: toes, head and hands extend past their joints.
    addBox(body, kLeftFoot, at(kLeftFoot), at(kLeftFoot) + glm::vec3(0, 0, 0.05f), 0.09f, 0.04f, X);
    addBox(body, kRightFoot, at(kRightFoot), at(kRightFoot) + glm::vec3(0, 0, 0.05f), 0.09f, 0.04f,
           X);
    addBox(body, kHead, at(kHead) - glm::vec3(0, 0.04f, 0), at(kHead) + glm::vec3(0, 0.20f, 0),
           0.17f, 0.20f, X);
    addBox(body, kLeftWrist, at(kLeftWrist), at(kLeftWrist) + glm::vec3(0.17f, 0, 0), 0.09f, 0.03f,
           Z);
    addBox(body, kRightWrist, at(kRightWrist), at(kRightWrist) - glm::vec3(0.17f, 0, 0), 0.09f,
           0.03f, Z);
    ch.meshes.push_back(std::move(body));
    Material mat;
    mat.name = "neutral";
    mat.baseColor = glm::vec4(0.62f, 0.64f, 0.68f, 1.0f);
    mat.metallic = 0.0f;
    mat.roughness = 0.7f;
    ch.materials.push_back(mat);
    validateCharacter(ch, "mannequin");
    return ch;
}

}  // namespace come
