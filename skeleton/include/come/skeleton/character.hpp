#pragma once
// A character: skeleton, skinned meshes and materials in the project's own flat structs, so that
// loader types (tinygltf, Assimp) never leak into retargeting, export or the viewer. Indices are
// plain ints; bones are ordered parents first. Units are the file's (glTF: metres, Y up).
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_precision.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

namespace come {

struct Bone {
    std::string name;
    int parent = -1;  // index into Skeleton::bones (always < this bone's index), -1 for a root
    // Rest (bind) pose local transform: translate * rotate * scale.
    glm::vec3 translation{0.0f};
    glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f};
    glm::vec3 scale{1.0f};
    // Model space -> bone space at bind time. For bones that no mesh uses it is the inverse of
    // the rest global transform.
    glm::mat4 inverseBind{1.0f};
};

struct Skeleton {
    std::vector<Bone> bones;

    int find(std::string_view name) const;          // exact name, -1 when absent
    int depth(int bone) const;                      // 0 for a root
    bool isAncestor(int ancestor, int bone) const;  // true when equal, too
    // Rest pose: local and global transforms of every bone.
    std::vector<glm::mat4> restLocals() const;
    std::vector<glm::mat4> restGlobals() const;
};

struct SkinnedMesh {
    std::string name;
    std::vector<glm::vec3> positions;  // model (bind) space
    std::vector<glm::vec3> normals;    // same count as positions
    std::vector<glm::u16vec4> joints;  // bone indices into Skeleton::bones
    std::vector<glm::vec4> weights;    // sum to 1
    std::vector<uint32_t> indices;     // triangles
    int material = -1;                 // index into Character::materials, -1 for none
};

struct Material {
    std::string name;
    glm::vec4 baseColor{0.8f, 0.8f, 0.8f, 1.0f};
    float metallic = 0.0f;
    float roughness = 0.8f;
};

struct Character {
    std::string name;
    Skeleton skeleton;
    std::vector<SkinnedMesh> meshes;
    std::vector<Material> materials;
};

// Bounds that keep hostile files from exhausting memory.
struct CharacterLimits {
    size_t maxFileBytes = size_t(512) << 20;
    int maxBones = 1024;
    int maxMeshes = 256;
    int64_t maxVertices = 4'000'000;  // all meshes together
    int64_t maxIndices = 24'000'000;
    int maxDepth = 256;
    // Frames x bones of an animation sampled by loadAnimatedGltf (28 bytes each, about 1 GB): an
    // hour-long key on a 1024-bone skeleton would need 6 GB from a file of a few KB.
    int64_t maxAnimationSamples = int64_t{1} << 25;
};

// Checks internal consistency (parents before children, unique non-empty names, finite numbers,
// unit rotations, mesh arrays of equal length, joint indices and triangle indices in range,
// weights non-negative). Throws std::runtime_error starting with `what`.
void validateCharacter(const Character& character, const std::string& what);

// Reorders bones so that parents come first (stable otherwise); `order[i]` = old index of new
// bone i. Throws on cycles. Mesh joint indices are remapped.
void sortBonesParentsFirst(Character& character, const std::string& what);

// Loads .glb/.gltf with the glTF loader, everything else with Assimp (FBX, DAE, BVH, ...).
Character loadCharacter(const std::string& path, const CharacterLimits& limits = {});

// Translate * rotate * scale.
glm::mat4 composeTrs(const glm::vec3& t, const glm::quat& r, const glm::vec3& s);
// Inverse of composeTrs for matrices without shear; throws when the matrix is singular or not
// finite (`what` names the source of the matrix).
void decomposeTrs(const glm::mat4& m, glm::vec3& t, glm::quat& r, glm::vec3& s,
                  const std::string& what);

}  // namespace come
