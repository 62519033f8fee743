// glTF 2.0 character loader: tinygltf parses (gltf_model), this file flattens.
#include "come/skeleton/character_gltf.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "come/skeleton/atomic_file.hpp"
#include "gltf_model.hpp"

namespace come {
namespace gltf {
namespace {

glm::mat4 nodeLocal(const Context& ctx, const tinygltf::Node& node, int index) {
    const std::string where = "node " + std::to_string(index) + " '" + node.name + "'";
    if (node.matrix.size() == 16) {
        glm::mat4 m;
        for (int i = 0; i < 16; ++i) m[i / 4][i % 4] = static_cast<float>(node.matrix[i]);
        return m;
    }
    if (!node.matrix.empty()) ctx.fail(where, "matrix must have 16 numbers");
    glm::vec3 t(0.0f), s(1.0f);
    glm::quat r(1.0f, 0.0f, 0.0f, 0.0f);
    if (!node.translation.empty()) {
        if (node.translation.size() != 3) ctx.fail(where, "translation must have 3 numbers");
        t = glm::vec3(node.translation[0], node.translation[1], node.translation[2]);
    }
    if (!node.rotation.empty()) {
        if (node.rotation.size() != 4) ctx.fail(where, "rotation must have 4 numbers");
        r = glm::quat(static_cast<float>(node.rotation[3]), static_cast<float>(node.rotation[0]),
                      static_cast<float>(node.rotation[1]), static_cast<float>(node.rotation[2]));
        const float n = glm::length(glm::vec4(r.x, r.y, r.z, r.w));
        if (!(n > 0.5f && n < 1.5f)) ctx.fail(where, "rotation is not a unit quaternion");
        r = r / n;
    }
    if (!node.scale.empty()) {
        if (node.scale.size() != 3) ctx.fail(where, "scale must have 3 numbers");
        s = glm::vec3(node.scale[0], node.scale[1], node.scale[2]);
        // A zero scale collapses the bone and everything below it (its matrix has no inverse).
        for (int k = 0; k < 3; ++k)
            if (!(std::isfinite(s[k]) && std::fabs(s[k]) > 1e-12f))
                ctx.fail(where, "scale component " + std::to_string(k) + " is " +
                                    std::to_string(node.scale[size_t(k)]) +
                                    " (must be finite and non-zero)");
    }
    return composeTrs(t, r, s);
}

void readMaterials(const Context& ctx, Character& out) {
    for (size_t i = 0; i < ctx.model.materials.size(); ++i) {
        const auto& m = ctx.model.materials[i];
        Material mat;
        mat.name = m.name;
        const auto& pbr = m.pbrMetallicRoughness;
        if (pbr.baseColorFactor.size() == 4)
            for (int c = 0; c < 4; ++c)
                mat.baseColor[c] = std::clamp(static_cast<float>(pbr.baseColorFactor[c]), 0.f, 1.f);
        mat.metallic = std::clamp(static_cast<float>(pbr.metallicFactor), 0.0f, 1.0f);
        mat.roughness = std::clamp(static_cast<float>(pbr.roughnessFactor), 0.0f, 1.0f);
        out.materials.push_back(mat);
    }
}

void readPrimitive(const Context& ctx, const tinygltf::Primitive& prim, const std::string& where,
                   const std::vector<int>& skinJointToBone, int64_t& vertexBudget,
                   int64_t& indexBudget, SkinnedMesh& mesh) {
    auto attribute = [&](const char* name) {
        auto it = prim.attributes.find(name);
        return it == prim.attributes.end() ? -1 : it->second;
    };
    const int posIndex = attribute("POSITION");
    if (posIndex < 0) ctx.fail(where, "has no POSITION");
    const View pos = viewAccessor(ctx, posIndex, where + " POSITION", 3,
                                  {TINYGLTF_COMPONENT_TYPE_FLOAT}, vertexBudget);
    const int64_t n = pos.count;
    vertexBudget -= n;
    const int jointsIndex = attribute("JOINTS_0"), weightsIndex = attribute("WEIGHTS_0");
    if (jointsIndex < 0 || weightsIndex < 0) ctx.fail(where, "has no JOINTS_0/WEIGHTS_0");
    const View joints = viewAccessor(
        ctx, jointsIndex, where + " JOINTS_0", 4,
        {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT}, n);
    const View weights =
        viewAccessor(ctx, weightsIndex, where + " WEIGHTS_0", 4,
                     {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                      TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT},
                     n);
    if (joints.count != n || weights.count != n)
        ctx.fail(where, "JOINTS_0/WEIGHTS_0 counts differ from POSITION's");
    const int normalIndex = attribute("NORMAL");
    View normals;
    if (normalIndex >= 0) {
        normals = viewAccessor(ctx, normalIndex, where + " NORMAL", 3,
                               {TINYGLTF_COMPONENT_TYPE_FLOAT}, n);
        if (normals.count != n) ctx.fail(where, "NORMAL count differs from POSITION's");
    }
    const uint32_t base = static_cast<uint32_t>(mesh.positions.size());
    for (int64_t i = 0; i < n; ++i) {
        const glm::vec3 p(pos.get(i, 0), pos.get(i, 1), pos.get(i, 2));
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
            ctx.fail(where, "POSITION " + std::to_string(i) + " is not finite");
        mesh.positions.push_back(p);
        glm::vec3 nn(0.0f, 1.0f, 0.0f);
        if (normalIndex >= 0) {
            nn = glm::vec3(normals.get(i, 0), normals.get(i, 1), normals.get(i, 2));
            const float len = glm::length(nn);
            nn = std::isfinite(len) && len > 1e-8f ? nn / len : glm::vec3(0.0f, 1.0f, 0.0f);
        }
        mesh.normals.push_back(nn);
        glm::u16vec4 j(0);
        glm::vec4 w(0.0f);
        for (int k = 0; k < 4; ++k) {
            w[k] = weights.get(i, k);
            if (!(w[k] >= 0.0f && w[k] <= 1.0001f))
                ctx.fail(where, "WEIGHTS_0 " + std::to_string(i) + " outside [0, 1]");
            const float jf = joints.get(i, k);
            const auto ji = static_cast<int64_t>(jf);
            if (ji < 0 || ji >= static_cast<int64_t>(skinJointToBone.size())) {
                if (w[k] > 0.0f)
                    ctx.fail(where, "JOINTS_0 " + std::to_string(i) + " names joint " +
                                        std::to_string(ji) + " outside the skin");
                j[k] = 0;
                w[k] = 0.0f;
            } else {
                j[k] = static_cast<uint16_t>(skinJointToBone[ji]);
            }
        }
        const float sum = w.x + w.y + w.z + w.w;
        if (!(sum > 1e-6f)) ctx.fail(where, "WEIGHTS_0 " + std::to_string(i) + " sum to zero");
        mesh.joints.push_back(j);
        mesh.weights.push_back(w / sum);
    }
    if (prim.indices >= 0) {
        const View idx = viewAccessor(
            ctx, prim.indices, where + " indices", 1,
            {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
             TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT},
            indexBudget);
        if (idx.count % 3 != 0) ctx.fail(where, "index count is not a multiple of 3");
        indexBudget -= idx.count;
        for (int64_t i = 0; i < idx.count; ++i) {
            const uint32_t v = idx.getUint(i);
            if (v >= n)
                ctx.fail(where, "index " + std::to_string(i) + " = " + std::to_string(v) +
                                    " is not below the vertex count " + std::to_string(n));
            mesh.indices.push_back(base + v);
        }
    } else {
        if (n % 3 != 0 || n > indexBudget) ctx.fail(where, "vertex count is not a multiple of 3");
        indexBudget -= n;
        for (int64_t i = 0; i < n; ++i) mesh.indices.push_back(base + static_cast<uint32_t>(i));
    }
}

}  // namespace

Character flatten(const Context& ctx) {
    const auto& model = ctx.model;
    const int nodeCount = static_cast<int>(model.nodes.size());
    if (model.skins.empty()) ctx.fail("skins", "the file has no skin (not a rigged character)");
    // Parent of every node, from the children lists.
    std::vector<int> parent(nodeCount, -1);
    for (int i = 0; i < nodeCount; ++i)
        for (int c : model.nodes[i].children) {
            if (c < 0 || c >= nodeCount || c == i)
                ctx.fail("node " + std::to_string(i), "child " + std::to_string(c) + " invalid");
            if (parent[c] >= 0) ctx.fail("node " + std::to_string(c), "has two parents");
            parent[c] = i;
        }
    for (int i = 0; i < nodeCount; ++i) {
        int depth = 0;
        for (int p = parent[i]; p >= 0; p = parent[p])
            if (++depth > ctx.limits.maxDepth)
                ctx.fail("node " + std::to_string(i), "hierarchy deeper than " +
                                                          std::to_string(ctx.limits.maxDepth) +
                                                          " (or a cycle)");
    }
    int skinIndex = 0;
    for (const auto& node : model.nodes)
        if (node.mesh >= 0 && node.skin >= 0) {
            skinIndex = node.skin;
            break;
        }
    if (skinIndex >= static_cast<int>(model.skins.size()))
        ctx.fail("skins", "skin " + std::to_string(skinIndex) + " out of range");
    const tinygltf::Skin& skin = model.skins[skinIndex];
    const std::string skinWhere = "skin " + std::to_string(skinIndex) + " '" + skin.name + "'";
    if (skin.joints.empty()) ctx.fail(skinWhere, "has no joints");
    if (static_cast<int>(skin.joints.size()) > ctx.limits.maxBones)
        ctx.fail(skinWhere, "more than " + std::to_string(ctx.limits.maxBones) + " joints");

    // Bones: the skin's joints and all their ancestors, so that the root transform (an
    // "Armature" node with a scale, say) is kept.
    std::vector<int> nodeToBone(nodeCount, -1);
    std::vector<int> boneNodes;
    auto addNode = [&](int node) {
        for (int n = node; n >= 0 && nodeToBone[n] < 0; n = parent[n]) {
            nodeToBone[n] = static_cast<int>(boneNodes.size());
            boneNodes.push_back(n);
            if (static_cast<int>(boneNodes.size()) > ctx.limits.maxBones)
                ctx.fail(skinWhere, "more than " + std::to_string(ctx.limits.maxBones) + " bones");
        }
    };
    for (int j : skin.joints) {
        if (j < 0 || j >= nodeCount)
            ctx.fail(skinWhere, "joint node " + std::to_string(j) + " out of range");
        addNode(j);
    }
    Character out;
    out.name = ctx.file;
    for (size_t b = 0; b < boneNodes.size(); ++b) {
        const int n = boneNodes[b];
        const tinygltf::Node& node = model.nodes[n];
        Bone bone;
        bone.name = node.name.empty() ? "node" + std::to_string(n) : node.name;
        bone.parent = parent[n] >= 0 ? nodeToBone[parent[n]] : -1;
        decomposeTrs(nodeLocal(ctx, node, n), bone.translation, bone.rotation, bone.scale,
                     ctx.file + ": node " + std::to_string(n) + " '" + node.name + "'");
        out.skeleton.bones.push_back(bone);
    }
    // Inverse bind matrices: from the skin's accessor, else identity (glTF's default); bones
    // that are not skin joints get the inverse of their rest global transform.
    {
        const auto globals = out.skeleton.restGlobals();
        for (size_t b = 0; b < boneNodes.size(); ++b)
            out.skeleton.bones[b].inverseBind = glm::inverse(globals[b]);
    }
    if (skin.inverseBindMatrices >= 0) {
        const View ibm =
            viewAccessor(ctx, skin.inverseBindMatrices, skinWhere + " inverseBindMatrices", 16,
                         {TINYGLTF_COMPONENT_TYPE_FLOAT}, static_cast<int64_t>(skin.joints.size()));
        if (ibm.count != static_cast<int64_t>(skin.joints.size()))
            ctx.fail(skinWhere, "inverseBindMatrices count differs from the joint count");
        for (size_t j = 0; j < skin.joints.size(); ++j) {
            glm::mat4 m;
            for (int k = 0; k < 16; ++k) m[k / 4][k % 4] = ibm.get(static_cast<int64_t>(j), k);
            out.skeleton.bones[nodeToBone[skin.joints[j]]].inverseBind = m;
        }
    } else {
        for (int j : skin.joints) out.skeleton.bones[nodeToBone[j]].inverseBind = glm::mat4(1.0f);
    }
    std::vector<int> skinJointToBone;
    for (int j : skin.joints) skinJointToBone.push_back(nodeToBone[j]);

    readMaterials(ctx, out);
    int64_t vertexBudget = ctx.limits.maxVertices, indexBudget = ctx.limits.maxIndices;
    for (int n = 0; n < nodeCount; ++n) {
        const tinygltf::Node& node = model.nodes[n];
        if (node.mesh < 0 || node.skin != skinIndex) continue;
        if (node.mesh >= static_cast<int>(model.meshes.size()))
            ctx.fail("node " + std::to_string(n),
                     "mesh " + std::to_string(node.mesh) + " out of range");
        const tinygltf::Mesh& m = model.meshes[node.mesh];
        for (size_t p = 0; p < m.primitives.size(); ++p) {
            const auto& prim = m.primitives[p];
            if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != -1) continue;
            if (static_cast<int>(out.meshes.size()) >= ctx.limits.maxMeshes)
                ctx.fail("meshes",
                         "more than " + std::to_string(ctx.limits.maxMeshes) + " primitives");
            SkinnedMesh mesh;
            mesh.name = m.name.empty() ? "mesh" + std::to_string(node.mesh) : m.name;
            if (m.primitives.size() > 1) mesh.name += "." + std::to_string(p);
            if (prim.material >= static_cast<int>(out.materials.size()))
                ctx.fail("mesh " + std::to_string(node.mesh), "material index out of range");
            mesh.material = prim.material;
            const std::string where = "mesh " + std::to_string(node.mesh) + " '" + m.name +
                                      "' primitive " + std::to_string(p);
            readPrimitive(ctx, prim, where, skinJointToBone, vertexBudget, indexBudget, mesh);
            out.meshes.push_back(std::move(mesh));
        }
    }
    sortBonesParentsFirst(out, ctx.file);
    validateCharacter(out, ctx.file);
    return out;
}

}  // namespace gltf

Character parseCharacterGltf(std::string_view bytes, const std::string& file,
                             const std::string& baseDir, const CharacterLimits& limits) {
    tinygltf::Model model;
    gltf::parseModel(bytes, file, baseDir, limits, model);
    return gltf::flatten(gltf::Context{model, file, limits});
}

Character loadCharacterGltf(const std::string& path, const CharacterLimits& limits) {
    const std::string bytes = readFileLimited(path, limits.maxFileBytes);
    std::string base = std::filesystem::path(path).parent_path().string();
    if (base.empty()) base = ".";
    return parseCharacterGltf(bytes, path, base, limits);
}

}  // namespace come
