// Character structs: validation, parent-first ordering, rest-pose transforms, TRS helpers.
#include "come/skeleton/character.hpp"

#include <cmath>
#include <filesystem>
#include <set>
#include <stdexcept>

#include <glm/gtc/matrix_transform.hpp>

#include "come/skeleton/character_assimp.hpp"
#include "come/skeleton/character_gltf.hpp"

namespace come {
namespace {

bool finite(const glm::vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
bool finite(const glm::mat4& m) {
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r)
            if (!std::isfinite(m[c][r])) return false;
    return true;
}

[[noreturn]] void fail(const std::string& what, const std::string& message) {
    throw std::runtime_error(what + ": " + message);
}

}  // namespace

int Skeleton::find(std::string_view name) const {
    for (size_t i = 0; i < bones.size(); ++i)
        if (bones[i].name == name) return static_cast<int>(i);
    return -1;
}

int Skeleton::depth(int bone) const {
    int d = 0;
    for (int b = bones.at(bone).parent; b >= 0; b = bones[b].parent) ++d;
    return d;
}

bool Skeleton::isAncestor(int ancestor, int bone) const {
    for (int b = bone; b >= 0; b = bones[b].parent)
        if (b == ancestor) return true;
    return false;
}

std::vector<glm::mat4> Skeleton::restLocals() const {
    std::vector<glm::mat4> out(bones.size());
    for (size_t i = 0; i < bones.size(); ++i)
        out[i] = composeTrs(bones[i].translation, bones[i].rotation, bones[i].scale);
    return out;
}

std::vector<glm::mat4> Skeleton::restGlobals() const {
    std::vector<glm::mat4> out = restLocals();
    for (size_t i = 0; i < bones.size(); ++i)
        if (bones[i].parent >= 0) out[i] = out[bones[i].parent] * out[i];
    return out;
}

glm::mat4 composeTrs(const glm::vec3& t, const glm::quat& r, const glm::vec3& s) {
    glm::mat4 m = glm::mat4_cast(r);
    m[0] *= s.x;
    m[1] *= s.y;
    m[2] *= s.z;
    m[3] = glm::vec4(t, 1.0f);
    return m;
}

void decomposeTrs(const glm::mat4& m, glm::vec3& t, glm::quat& r, glm::vec3& s,
                  const std::string& what) {
    if (!finite(m)) fail(what, "matrix has non-finite values");
    t = glm::vec3(m[3]);
    glm::vec3 c0(m[0]), c1(m[1]), c2(m[2]);
    s = glm::vec3(glm::length(c0), glm::length(c1), glm::length(c2));
    if (!(s.x > 1e-12f && s.y > 1e-12f && s.z > 1e-12f)) fail(what, "matrix is singular");
    if (glm::dot(glm::cross(c0, c1), c2) < 0.0f) s.x = -s.x;  // a mirror goes into X
    glm::mat3 rot(c0 / s.x, c1 / s.y, c2 / s.z);
    r = glm::normalize(glm::quat_cast(rot));
}

void sortBonesParentsFirst(Character& character, const std::string& what) {
    auto& bones = character.skeleton.bones;
    const int n = static_cast<int>(bones.size());
    for (int i = 0; i < n; ++i)
        if (bones[i].parent < -1 || bones[i].parent >= n || bones[i].parent == i)
            fail(what, "bone '" + bones[i].name + "' has an invalid parent index");
    std::vector<int> order;
    std::vector<int> newIndex(n, -1);
    order.reserve(n);
    // Repeated passes place a bone once its parent is placed; a pass that places nothing
    // means a cycle.
    while (static_cast<int>(order.size()) < n) {
        bool progressed = false;
        for (int i = 0; i < n; ++i) {
            if (newIndex[i] >= 0) continue;
            const int p = bones[i].parent;
            if (p >= 0 && newIndex[p] < 0) continue;
            newIndex[i] = static_cast<int>(order.size());
            order.push_back(i);
            progressed = true;
        }
        if (!progressed) fail(what, "the bone hierarchy has a cycle");
    }
    std::vector<Bone> sorted(n);
    for (int i = 0; i < n; ++i) {
        sorted[i] = bones[order[i]];
        if (sorted[i].parent >= 0) sorted[i].parent = newIndex[sorted[i].parent];
    }
    bones = std::move(sorted);
    for (auto& mesh : character.meshes)
        for (auto& j : mesh.joints)
            for (int k = 0; k < 4; ++k)
                if (j[k] < n) j[k] = static_cast<uint16_t>(newIndex[j[k]]);
}

void validateCharacter(const Character& character, const std::string& what) {
    const auto& bones = character.skeleton.bones;
    if (bones.empty()) fail(what, "the character has no bones");
    if (bones.size() > 65535) fail(what, "too many bones");
    std::set<std::string> names;
    for (size_t i = 0; i < bones.size(); ++i) {
        const Bone& b = bones[i];
        const std::string at = "bone " + std::to_string(i) + " '" + b.name + "'";
        if (b.name.empty()) fail(what, "bone " + std::to_string(i) + " has no name");
        if (!names.insert(b.name).second) fail(what, at + ": duplicate bone name");
        if (b.parent >= static_cast<int>(i) || b.parent < -1)
            fail(what, at + ": parent must come before the bone");
        if (!finite(b.translation) || !finite(b.scale) || !finite(b.inverseBind))
            fail(what, at + ": non-finite rest transform");
        const float qn =
            glm::length(glm::vec4(b.rotation.x, b.rotation.y, b.rotation.z, b.rotation.w));
        if (!(std::fabs(qn - 1.0f) < 1e-3f)) fail(what, at + ": rotation is not a unit quaternion");
        if (!(std::fabs(b.scale.x) > 1e-12f && std::fabs(b.scale.y) > 1e-12f &&
              std::fabs(b.scale.z) > 1e-12f))
            fail(what, at + ": zero scale");
    }
    for (size_t m = 0; m < character.meshes.size(); ++m) {
        const SkinnedMesh& mesh = character.meshes[m];
        const std::string at = "mesh " + std::to_string(m) + " '" + mesh.name + "'";
        const size_t n = mesh.positions.size();
        if (mesh.normals.size() != n || mesh.joints.size() != n || mesh.weights.size() != n)
            fail(what, at + ": vertex arrays differ in length");
        if (mesh.indices.size() % 3 != 0) fail(what, at + ": index count is not a multiple of 3");
        for (uint32_t idx : mesh.indices)
            if (idx >= n)
                fail(what, at + ": triangle index " + std::to_string(idx) + " out of range");
        for (size_t v = 0; v < n; ++v) {
            if (!finite(mesh.positions[v]) || !finite(mesh.normals[v]))
                fail(what, at + ": vertex " + std::to_string(v) + " is not finite");
            for (int k = 0; k < 4; ++k) {
                if (mesh.joints[v][k] >= bones.size())
                    fail(what, at + ": vertex " + std::to_string(v) + " joint index out of range");
                if (!(mesh.weights[v][k] >= 0.0f && mesh.weights[v][k] <= 1.0001f))
                    fail(what, at + ": vertex " + std::to_string(v) + " weight out of [0, 1]");
            }
        }
        if (mesh.material >= static_cast<int>(character.materials.size()))
            fail(what, at + ": material index out of range");
    }
}

Character loadCharacter(const std::string& path, const CharacterLimits& limits) {
    std::string ext = std::filesystem::path(path).extension().string();
    for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (ext == ".glb" || ext == ".gltf") return loadCharacterGltf(path, limits);
    return loadCharacterAssimp(path, limits);
}

}  // namespace come
