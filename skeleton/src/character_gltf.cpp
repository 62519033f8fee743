// glTF 2.0 character loader: tinygltf parses, this file validates and flattens.
#include "come/skeleton/character_gltf.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <stdexcept>

#include <tiny_gltf.h>

#include "come/skeleton/atomic_file.hpp"
#include "come/skeleton/json_depth.hpp"

namespace come {
namespace {

constexpr int kMaxJsonDepth = 64;

struct Context {
    const tinygltf::Model& model;
    std::string file;
    const CharacterLimits& limits;

    [[noreturn]] void fail(const std::string& where, const std::string& message) const {
        throw std::runtime_error(file + ": " + where + ": " + message);
    }
};

// Images are never needed for a character's skeleton and colours; not decoding them keeps
// stb_image away from hostile bytes.
bool skipImage(tinygltf::Image*, const int, std::string*, std::string*, int, int,
               const unsigned char*, int, void*) {
    return true;
}

struct FsData {
    std::string baseDir;
    size_t maxBytes;
};

bool fsExists(const std::string& path, void* user) {
    auto* fs = static_cast<FsData*>(user);
    if (fs->baseDir.empty()) return false;
    std::error_code ec;
    return std::filesystem::is_regular_file(path, ec);
}
std::string fsExpand(const std::string& path, void*) {
    return path;
}
bool fsRead(std::vector<unsigned char>* out, std::string* err, const std::string& path,
            void* user) {
    auto* fs = static_cast<FsData*>(user);
    if (fs->baseDir.empty()) {
        if (err) *err += "external file '" + path + "' refused (no base folder)\n";
        return false;
    }
    try {
        const std::string bytes = readFileLimited(path, fs->maxBytes);
        out->assign(bytes.begin(), bytes.end());
        return true;
    } catch (const std::exception& e) {
        if (err) *err += std::string(e.what()) + "\n";
        return false;
    }
}
bool fsWrite(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
    if (err) *err += "writing refused\n";
    return false;
}

uint32_t readU32(std::string_view bytes, size_t at) {
    uint32_t v;
    std::memcpy(&v, bytes.data() + at, 4);
    return v;  // GLB is little-endian, as every supported host
}

// Checks the GLB container (header and chunk lengths) and returns the JSON chunk so that its
// nesting can be bounded before tinygltf parses it.
std::string_view glbJsonChunk(std::string_view bytes, const std::string& file) {
    auto fail = [&](const std::string& m) { throw std::runtime_error(file + ": GLB " + m); };
    if (bytes.size() < 20) fail("file shorter than its 12-byte header and a chunk header");
    if (readU32(bytes, 4) != 2) fail("version " + std::to_string(readU32(bytes, 4)) + " (need 2)");
    const uint64_t total = readU32(bytes, 8);
    if (total > bytes.size())
        fail("header length " + std::to_string(total) + " exceeds the file size " +
             std::to_string(bytes.size()));
    const uint64_t jsonLength = readU32(bytes, 12);
    if (readU32(bytes, 16) != 0x4E4F534Au) fail("first chunk is not JSON");
    if (20 + jsonLength > total) fail("JSON chunk length runs past the end of the file");
    uint64_t at = 20 + jsonLength;
    if (at + 8 <= total) {
        const uint64_t binLength = readU32(bytes, at);
        if (at + 8 + binLength > total) fail("BIN chunk length runs past the end of the file");
    } else if (at != total && at + 8 > total) {
        fail("trailing bytes after the JSON chunk are not a chunk");
    }
    return bytes.substr(20, jsonLength);
}

// A validated view of one accessor's elements.
struct View {
    const unsigned char* base = nullptr;
    size_t stride = 0;
    int64_t count = 0;
    int components = 0;
    int componentType = 0;
    bool normalized = false;

    float get(int64_t i, int c) const {
        const unsigned char* p = base + static_cast<size_t>(i) * stride;
        switch (componentType) {
            case TINYGLTF_COMPONENT_TYPE_FLOAT: {
                float v;
                std::memcpy(&v, p + 4 * c, 4);
                return v;
            }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: {
                const float v = p[c];
                return normalized ? v / 255.0f : v;
            }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
                uint16_t v;
                std::memcpy(&v, p + 2 * c, 2);
                return normalized ? v / 65535.0f : static_cast<float>(v);
            }
            case TINYGLTF_COMPONENT_TYPE_BYTE: {
                int8_t v;
                std::memcpy(&v, p + c, 1);
                return normalized ? std::max(v / 127.0f, -1.0f) : static_cast<float>(v);
            }
            case TINYGLTF_COMPONENT_TYPE_SHORT: {
                int16_t v;
                std::memcpy(&v, p + 2 * c, 2);
                return normalized ? std::max(v / 32767.0f, -1.0f) : static_cast<float>(v);
            }
            default:
                return 0.0f;
        }
    }
    uint32_t getUint(int64_t i) const {
        const unsigned char* p = base + static_cast<size_t>(i) * stride;
        if (componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE) return p[0];
        if (componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) {
            uint16_t v;
            std::memcpy(&v, p, 2);
            return v;
        }
        uint32_t v;
        std::memcpy(&v, p, 4);
        return v;
    }
};

int componentSize(int type) {
    switch (type) {
        case TINYGLTF_COMPONENT_TYPE_BYTE:
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
            return 1;
        case TINYGLTF_COMPONENT_TYPE_SHORT:
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
            return 2;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
        case TINYGLTF_COMPONENT_TYPE_FLOAT:
            return 4;
        default:
            return 0;
    }
}

int componentCount(int type) {
    switch (type) {
        case TINYGLTF_TYPE_SCALAR:
            return 1;
        case TINYGLTF_TYPE_VEC2:
            return 2;
        case TINYGLTF_TYPE_VEC3:
            return 3;
        case TINYGLTF_TYPE_VEC4:
            return 4;
        case TINYGLTF_TYPE_MAT2:
            return 4;
        case TINYGLTF_TYPE_MAT3:
            return 9;
        case TINYGLTF_TYPE_MAT4:
            return 16;
        default:
            return 0;
    }
}

// Validates accessor `index` against its bufferView and buffer, then returns a view. `what`
// says what the accessor is for; `types` the accepted (components, componentType) pairs.
View viewAccessor(const Context& ctx, int index, const std::string& what, int components,
                  std::initializer_list<int> componentTypes, int64_t maxCount) {
    const auto& model = ctx.model;
    const std::string where = "accessor " + std::to_string(index) + " (" + what + ")";
    if (index < 0 || index >= static_cast<int>(model.accessors.size()))
        ctx.fail(where, "index out of range");
    const tinygltf::Accessor& a = model.accessors[index];
    if (a.sparse.isSparse) ctx.fail(where, "sparse accessors are not supported");
    if (componentCount(a.type) != components)
        ctx.fail(where, "has " + std::to_string(componentCount(a.type)) + " components, expected " +
                            std::to_string(components));
    if (std::find(componentTypes.begin(), componentTypes.end(), a.componentType) ==
        componentTypes.end())
        ctx.fail(where, "component type " + std::to_string(a.componentType) + " not accepted");
    if (a.count == 0 || a.count > static_cast<size_t>(maxCount))
        ctx.fail(where, "count " + std::to_string(a.count) + " outside [1, " +
                            std::to_string(maxCount) + "]");
    if (a.bufferView < 0 || a.bufferView >= static_cast<int>(model.bufferViews.size()))
        ctx.fail(where, "bufferView " + std::to_string(a.bufferView) + " out of range");
    const tinygltf::BufferView& bv = model.bufferViews[a.bufferView];
    if (bv.buffer < 0 || bv.buffer >= static_cast<int>(model.buffers.size()))
        ctx.fail(where, "bufferView " + std::to_string(a.bufferView) + " names buffer " +
                            std::to_string(bv.buffer) + " out of range");
    const auto& data = model.buffers[bv.buffer].data;
    const uint64_t element = static_cast<uint64_t>(componentSize(a.componentType)) * components;
    const uint64_t stride = bv.byteStride ? bv.byteStride : element;
    if (stride < element || stride > 252)
        ctx.fail(where, "byteStride " + std::to_string(bv.byteStride) + " invalid");
    // All terms are bounded (offsets by size_t, count by maxCount <= 2^32, stride <= 252), so the
    // 64-bit sums cannot overflow once the offsets are below 2^40.
    const uint64_t viewOffset = bv.byteOffset, viewLength = bv.byteLength, accOffset = a.byteOffset;
    if (viewOffset > (uint64_t(1) << 40) || viewLength > (uint64_t(1) << 40) ||
        accOffset > (uint64_t(1) << 40))
        ctx.fail(where, "offsets too large");
    if (viewOffset + viewLength > data.size())
        ctx.fail(where, "bufferView " + std::to_string(a.bufferView) +
                            " runs past the end of its buffer (" +
                            std::to_string(viewOffset + viewLength) + " > " +
                            std::to_string(data.size()) + " bytes)");
    const uint64_t end = accOffset + (static_cast<uint64_t>(a.count) - 1) * stride + element;
    if (end > viewLength)
        ctx.fail(where, "runs past the end of bufferView " + std::to_string(a.bufferView) + " (" +
                            std::to_string(end) + " > " + std::to_string(viewLength) + " bytes)");
    if (componentSize(a.componentType) > 1 &&
        ((viewOffset + accOffset) % componentSize(a.componentType) != 0 ||
         stride % componentSize(a.componentType) != 0))
        ctx.fail(where, "is not aligned to its component size");
    View v;
    v.base = data.data() + viewOffset + accOffset;
    v.stride = stride;
    v.count = static_cast<int64_t>(a.count);
    v.components = components;
    v.componentType = a.componentType;
    v.normalized = a.normalized;
    return v;
}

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

void parseModel(std::string_view bytes, const std::string& file, const std::string& baseDir,
                const CharacterLimits& limits, tinygltf::Model& model) {
    if (bytes.size() > limits.maxFileBytes)
        throw std::runtime_error(file + ": larger than " + std::to_string(limits.maxFileBytes) +
                                 " bytes");
    const bool binary = bytes.size() >= 4 && bytes.substr(0, 4) == "glTF";
    checkJsonNesting(binary ? glbJsonChunk(bytes, file) : bytes, kMaxJsonDepth, file);
    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(skipImage, nullptr);
    FsData fs{baseDir, limits.maxFileBytes};
    loader.SetFsCallbacks({fsExists, fsExpand, fsRead, fsWrite, &fs});
    std::string err, warn;
    bool ok = false;
    try {
        if (binary)
            ok = loader.LoadBinaryFromMemory(&model, &err, &warn,
                                             reinterpret_cast<const unsigned char*>(bytes.data()),
                                             static_cast<unsigned int>(bytes.size()), baseDir);
        else
            ok = loader.LoadASCIIFromString(&model, &err, &warn, bytes.data(),
                                            static_cast<unsigned int>(bytes.size()), baseDir);
    } catch (const std::exception& e) {
        throw std::runtime_error(file + ": glTF parse error: " + e.what());
    }
    if (!ok) {
        while (!err.empty() && (err.back() == '\n' || err.back() == '\r')) err.pop_back();
        throw std::runtime_error(file +
                                 ": not a valid glTF: " + (err.empty() ? "unknown error" : err));
    }
}

std::string nodeName(const tinygltf::Model& model, int n) {
    return model.nodes[n].name.empty() ? "node" + std::to_string(n) : model.nodes[n].name;
}

void readAnimation(const Context& ctx, float fps, GltfAnimated& out) {
    const auto& model = ctx.model;
    if (model.animations.empty()) ctx.fail("animations", "the file has no animation");
    const tinygltf::Animation& anim = model.animations[0];
    const Skeleton& sk = out.character.skeleton;
    struct Track {
        int bone;
        bool rotation;
        bool step;
        View times, values;
    };
    std::vector<Track> tracks;
    float duration = 0.0f;
    const int64_t maxKeys = 10'000'000;
    for (size_t c = 0; c < anim.channels.size(); ++c) {
        const auto& ch = anim.channels[c];
        const std::string where = "animation 0 channel " + std::to_string(c);
        if (ch.target_node < 0 || ch.target_node >= static_cast<int>(model.nodes.size()))
            ctx.fail(where, "target node out of range");
        const int bone = sk.find(nodeName(model, ch.target_node));
        if (bone < 0) continue;
        if (ch.target_path != "rotation" && ch.target_path != "translation") continue;
        if (ch.sampler < 0 || ch.sampler >= static_cast<int>(anim.samplers.size()))
            ctx.fail(where, "sampler out of range");
        const auto& sampler = anim.samplers[ch.sampler];
        if (sampler.interpolation == "CUBICSPLINE") ctx.fail(where, "CUBICSPLINE is not supported");
        Track t;
        t.bone = bone;
        t.rotation = ch.target_path == "rotation";
        t.step = sampler.interpolation == "STEP";
        t.times = viewAccessor(ctx, sampler.input, where + " input", 1,
                               {TINYGLTF_COMPONENT_TYPE_FLOAT}, maxKeys);
        t.values = viewAccessor(ctx, sampler.output, where + " output", t.rotation ? 4 : 3,
                                {TINYGLTF_COMPONENT_TYPE_FLOAT}, maxKeys);
        if (t.values.count != t.times.count) ctx.fail(where, "input and output counts differ");
        for (int64_t k = 0; k < t.times.count; ++k) {
            const float time = t.times.get(k, 0);
            if (!std::isfinite(time) || time < 0.0f || (k > 0 && !(time > t.times.get(k - 1, 0))))
                ctx.fail(where, "key times must be finite, non-negative and increasing");
        }
        duration = std::max(duration, t.times.get(t.times.count - 1, 0));
        tracks.push_back(t);
    }
    if (duration > 3600.0f) ctx.fail("animation 0", "longer than an hour");
    const int frames = static_cast<int>(std::floor(duration * fps + 1e-3f)) + 1;
    out.animation = restAnimation(sk, frames, fps);
    for (const Track& t : tracks)
        for (int f = 0; f < frames; ++f) {
            const float time = f / fps;
            int64_t lo = 0, hi = t.times.count;  // last key <= time
            while (hi - lo > 1) {
                const int64_t mid = (lo + hi) / 2;
                if (t.times.get(mid, 0) <= time)
                    lo = mid;
                else
                    hi = mid;
            }
            int64_t k1 = std::min(lo + 1, t.times.count - 1);
            float u = 0.0f;
            const float t0 = t.times.get(lo, 0), t1 = t.times.get(k1, 0);
            if (!t.step && k1 != lo && time > t0)
                u = std::clamp((time - t0) / (t1 - t0), 0.0f, 1.0f);
            if (time <= t0) k1 = lo;
            if (t.rotation) {
                auto q = [&](int64_t k) {
                    glm::quat r(t.values.get(k, 3), t.values.get(k, 0), t.values.get(k, 1),
                                t.values.get(k, 2));
                    const float n = std::sqrt(r.x * r.x + r.y * r.y + r.z * r.z + r.w * r.w);
                    if (!(n > 0.5f && n < 1.5f))
                        ctx.fail("animation 0", "a rotation key is not a unit quaternion");
                    return r / n;
                };
                out.animation.rotation(f, t.bone) = glm::normalize(glm::slerp(q(lo), q(k1), u));
            } else {
                auto v = [&](int64_t k) {
                    return glm::vec3(t.values.get(k, 0), t.values.get(k, 1), t.values.get(k, 2));
                };
                out.animation.translation(f, t.bone) = glm::mix(v(lo), v(k1), u);
            }
        }
    validateAnimation(sk, out.animation, ctx.file);
}

}  // namespace

Character parseCharacterGltf(std::string_view bytes, const std::string& file,
                             const std::string& baseDir, const CharacterLimits& limits) {
    tinygltf::Model model;
    parseModel(bytes, file, baseDir, limits, model);
    return flatten(Context{model, file, limits});
}

GltfAnimated loadAnimatedGltf(const std::string& path, float fps, const CharacterLimits& limits) {
    if (!(fps > 0.0f && fps <= 1000.0f))
        throw std::runtime_error(path + ": fps must be in (0, 1000]");
    const std::string bytes = readFileLimited(path, limits.maxFileBytes);
    std::string base = std::filesystem::path(path).parent_path().string();
    if (base.empty()) base = ".";
    tinygltf::Model model;
    parseModel(bytes, path, base, limits, model);
    const Context ctx{model, path, limits};
    GltfAnimated out;
    out.character = flatten(ctx);
    readAnimation(ctx, fps, out);
    return out;
}

Character loadCharacterGltf(const std::string& path, const CharacterLimits& limits) {
    const std::string bytes = readFileLimited(path, limits.maxFileBytes);
    std::string base = std::filesystem::path(path).parent_path().string();
    if (base.empty()) base = ".";
    return parseCharacterGltf(bytes, path, base, limits);
}

}  // namespace come
