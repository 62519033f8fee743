// GLB writer: one binary buffer, one bufferView per accessor (4-byte aligned), JSON by
// nlohmann::json. Written by hand (not tinygltf) to control every validator-relevant detail.
#include "come/skeleton/glb_export.hpp"

#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "come/skeleton/atomic_file.hpp"

namespace come {
namespace {

using nlohmann::json;

constexpr int kFloat = 5126, kUnsignedShort = 5123, kUnsignedInt = 5125;
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;

class Builder {
  public:
    json gltf;
    std::string bin;

    Builder() {
        gltf["asset"] = {{"version", "2.0"}, {"generator", "COME motion exporter"}};
        gltf["buffers"] = json::array();
        gltf["bufferViews"] = json::array();
        gltf["accessors"] = json::array();
    }

    // Appends raw bytes as a new bufferView and returns its index.
    int view(const void* data, size_t bytes, int target) {
        while (bin.size() % 4) bin.push_back('\0');
        json v = {{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", bytes}};
        if (target) v["target"] = target;
        bin.append(static_cast<const char*>(data), bytes);
        gltf["bufferViews"].push_back(v);
        return static_cast<int>(gltf["bufferViews"].size()) - 1;
    }

    int accessor(int view, int componentType, size_t count, const char* type,
                 const json& min = nullptr, const json& max = nullptr) {
        json a = {{"bufferView", view},
                  {"componentType", componentType},
                  {"count", count},
                  {"type", type}};
        if (!min.is_null()) a["min"] = min;
        if (!max.is_null()) a["max"] = max;
        gltf["accessors"].push_back(a);
        return static_cast<int>(gltf["accessors"].size()) - 1;
    }

    int floats(const std::vector<float>& values, int components, const char* type, int target,
               bool bounds) {
        const size_t count = values.size() / components;
        json min = nullptr, max = nullptr;
        if (bounds) {
            std::vector<float> lo(components, std::numeric_limits<float>::max()),
                hi(components, std::numeric_limits<float>::lowest());
            for (size_t i = 0; i < count; ++i)
                for (int c = 0; c < components; ++c) {
                    lo[c] = std::min(lo[c], values[i * components + c]);
                    hi[c] = std::max(hi[c], values[i * components + c]);
                }
            min = lo;
            max = hi;
        }
        const int v = view(values.data(), values.size() * sizeof(float), target);
        return accessor(v, kFloat, count, type, min, max);
    }
};

glm::quat unit(glm::quat q) {
    const float n = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
    return q / n;
}

// The validator wants float weights whose sum is 1 within a few ulps and unused slots at 0.
glm::vec4 normalisedWeights(glm::vec4 w) {
    const float sum = w.x + w.y + w.z + w.w;
    w /= sum;
    int largest = 0;
    for (int k = 1; k < 4; ++k)
        if (w[k] > w[largest]) largest = k;
    float rest = 0.0f;
    for (int k = 0; k < 4; ++k)
        if (k != largest) rest += w[k];
    w[largest] = 1.0f - rest;
    return w;
}

void addMeshes(Builder& b, const Character& ch, json& nodes, json& sceneNodes) {
    json meshes = json::array();
    for (size_t m = 0; m < ch.meshes.size(); ++m) {
        const SkinnedMesh& mesh = ch.meshes[m];
        if (mesh.positions.empty() || mesh.indices.empty()) continue;
        std::vector<float> pos, nrm, wts;
        std::vector<uint16_t> jts;
        for (size_t v = 0; v < mesh.positions.size(); ++v) {
            for (int c = 0; c < 3; ++c) pos.push_back(mesh.positions[v][c]);
            glm::vec3 n = mesh.normals[v];
            const float len = glm::length(n);
            n = len > 1e-8f ? n / len : glm::vec3(0.0f, 1.0f, 0.0f);
            for (int c = 0; c < 3; ++c) nrm.push_back(n[c]);
            glm::vec4 w = normalisedWeights(mesh.weights[v]);
            glm::u16vec4 j = mesh.joints[v];
            // A joint may appear once with a non-zero weight; zero-weight slots point at 0.
            for (int k = 0; k < 4; ++k) {
                if (w[k] == 0.0f) j[k] = 0;
                for (int l = 0; l < k; ++l)
                    if (w[k] > 0.0f && w[l] > 0.0f && j[l] == j[k]) {
                        w[l] += w[k];
                        w[k] = 0.0f;
                        j[k] = 0;
                    }
            }
            w = normalisedWeights(w);
            for (int k = 0; k < 4; ++k) {
                wts.push_back(w[k]);
                jts.push_back(j[k]);
            }
        }
        json attributes;
        attributes["POSITION"] = b.floats(pos, 3, "VEC3", kArrayBuffer, true);
        attributes["NORMAL"] = b.floats(nrm, 3, "VEC3", kArrayBuffer, false);
        attributes["JOINTS_0"] = b.accessor(b.view(jts.data(), jts.size() * 2, kArrayBuffer),
                                            kUnsignedShort, mesh.positions.size(), "VEC4");
        attributes["WEIGHTS_0"] = b.floats(wts, 4, "VEC4", kArrayBuffer, false);
        const int indices =
            b.accessor(b.view(mesh.indices.data(), mesh.indices.size() * 4, kElementArrayBuffer),
                       kUnsignedInt, mesh.indices.size(), "SCALAR");
        json prim = {{"attributes", attributes}, {"indices", indices}, {"mode", 4}};
        if (mesh.material >= 0) prim["material"] = mesh.material;
        meshes.push_back({{"name", mesh.name}, {"primitives", json::array({prim})}});
        sceneNodes.push_back(nodes.size());
        nodes.push_back({{"name", mesh.name}, {"mesh", meshes.size() - 1}, {"skin", 0}});
    }
    if (!meshes.empty()) b.gltf["meshes"] = meshes;
    json materials = json::array();
    for (const Material& mat : ch.materials)
        materials.push_back(
            {{"name", mat.name},
             {"pbrMetallicRoughness",
              {{"baseColorFactor",
                {mat.baseColor.x, mat.baseColor.y, mat.baseColor.z, mat.baseColor.w}},
               {"metallicFactor", mat.metallic},
               {"roughnessFactor", mat.roughness}}}});
    if (!materials.empty()) b.gltf["materials"] = materials;
}

bool trackVaries(const Animation& a, int bone, bool rotation) {
    for (int f = 1; f < a.frames; ++f) {
        if (rotation) {
            if (std::fabs(glm::dot(a.rotation(f, bone), a.rotation(0, bone))) < 1.0f - 1e-7f)
                return true;
        } else if (glm::length(a.translation(f, bone) - a.translation(0, bone)) > 1e-7f) {
            return true;
        }
    }
    return false;
}

void addAnimation(Builder& b, const Character& ch, const Animation& a, const GlbExportOptions& opt,
                  int rootMotionNode) {
    std::vector<float> times(a.frames);
    for (int f = 0; f < a.frames; ++f)
        times[f] = static_cast<float>(f / static_cast<double>(a.fps));
    const int input = b.floats(times, 1, "SCALAR", 0, true);
    json samplers = json::array(), channels = json::array();
    auto channel = [&](int node, const char* path, const std::vector<float>& values, int comps,
                       const char* type) {
        const int output = b.floats(values, comps, type, 0, false);
        samplers.push_back({{"input", input}, {"output", output}, {"interpolation", "LINEAR"}});
        channels.push_back(
            {{"sampler", samplers.size() - 1}, {"target", {{"node", node}, {"path", path}}}});
    };
    for (int bone = 0; bone < a.bones; ++bone) {
        // Every bone gets a rotation track (a clip defines the whole pose); translations only
        // where they move, which keeps files small.
        std::vector<float> values;
        glm::quat previous = unit(a.rotation(0, bone));
        for (int f = 0; f < a.frames; ++f) {
            glm::quat q = unit(a.rotation(f, bone));
            if (glm::dot(q, previous) < 0.0f) q = -q;
            previous = q;
            values.insert(values.end(), {q.x, q.y, q.z, q.w});
        }
        channel(bone, "rotation", values, 4, "VEC4");
        if (a.frames > 1 && trackVaries(a, bone, false)) {
            values.clear();
            for (int f = 0; f < a.frames; ++f) {
                const glm::vec3& t = a.translation(f, bone);
                values.insert(values.end(), {t.x, t.y, t.z});
            }
            channel(bone, "translation", values, 3, "VEC3");
        }
    }
    if (rootMotionNode >= 0) {
        std::vector<float> values;
        for (const glm::vec3& t : a.rootTrack) values.insert(values.end(), {t.x, t.y, t.z});
        channel(rootMotionNode, "translation", values, 3, "VEC3");
    }
    (void)ch;
    b.gltf["animations"] = json::array(
        {{{"name", opt.animationName}, {"samplers", samplers}, {"channels", channels}}});
}

}  // namespace

std::string encodeGlb(const Character& ch, const Animation* animation,
                      const GlbExportOptions& opt) {
    validateCharacter(ch, "GLB export");
    if (animation) validateAnimation(ch.skeleton, *animation, "GLB export");
    const auto& bones = ch.skeleton.bones;
    int roots = 0;
    for (const Bone& bone : bones) roots += bone.parent < 0;
    if (roots != 1)
        throw std::runtime_error("GLB export: the skeleton must have exactly one root bone");
    Builder b;
    json nodes = json::array(), sceneNodes = json::array();
    for (size_t i = 0; i < bones.size(); ++i) {
        const Bone& bone = bones[i];
        const glm::quat q = unit(bone.rotation);
        json node = {{"name", bone.name},
                     {"translation", {bone.translation.x, bone.translation.y, bone.translation.z}},
                     {"rotation", {q.x, q.y, q.z, q.w}},
                     {"scale", {bone.scale.x, bone.scale.y, bone.scale.z}}};
        json children = json::array();
        for (size_t c = i + 1; c < bones.size(); ++c)
            if (bones[c].parent == static_cast<int>(i)) children.push_back(c);
        if (!children.empty()) node["children"] = children;
        nodes.push_back(node);
        if (bone.parent < 0) sceneNodes.push_back(i);
    }
    // Skin: every bone is a joint, so JOINTS_0 indices equal bone indices.
    std::vector<float> ibm;
    for (const Bone& bone : bones) {
        glm::mat4 m = bone.inverseBind;
        m[0][3] = m[1][3] = m[2][3] = 0.0f;  // exactly affine, as the validator requires
        m[3][3] = 1.0f;
        for (int c = 0; c < 4; ++c)
            for (int r = 0; r < 4; ++r) ibm.push_back(m[c][r]);
    }
    json joints = json::array();
    for (size_t i = 0; i < bones.size(); ++i) joints.push_back(i);
    int root = 0;
    for (size_t i = 0; i < bones.size(); ++i)
        if (bones[i].parent < 0) root = static_cast<int>(i);
    b.gltf["skins"] = json::array({{{"name", ch.name.empty() ? "skin" : "skin"},
                                    {"joints", joints},
                                    {"skeleton", root},
                                    {"inverseBindMatrices", b.floats(ibm, 16, "MAT4", 0, false)}}});
    if (opt.includeMeshes) addMeshes(b, ch, nodes, sceneNodes);
    int rootMotionNode = -1;
    if (animation && opt.rootMotionNode && !animation->rootTrack.empty()) {
        rootMotionNode = static_cast<int>(nodes.size());
        sceneNodes.push_back(rootMotionNode);
        nodes.push_back({{"name", "root_motion"}});
    }
    b.gltf["nodes"] = nodes;
    b.gltf["scenes"] = json::array({{{"name", "scene"}, {"nodes", sceneNodes}}});
    b.gltf["scene"] = 0;
    if (animation) addAnimation(b, ch, *animation, opt, rootMotionNode);
    while (b.bin.size() % 4) b.bin.push_back('\0');
    b.gltf["buffers"].push_back({{"byteLength", b.bin.size()}});

    std::string text = b.gltf.dump();
    while (text.size() % 4) text.push_back(' ');
    const uint64_t total = 12 + 8 + text.size() + 8 + b.bin.size();
    if (total > std::numeric_limits<uint32_t>::max())
        throw std::runtime_error("GLB export: the file would exceed 4 GiB");
    std::string out;
    out.reserve(total);
    auto u32 = [&](uint32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); };
    u32(0x46546C67u);  // "glTF"
    u32(2);
    u32(static_cast<uint32_t>(total));
    u32(static_cast<uint32_t>(text.size()));
    u32(0x4E4F534Au);  // "JSON"
    out += text;
    u32(static_cast<uint32_t>(b.bin.size()));
    u32(0x004E4942u);  // "BIN\0"
    out += b.bin;
    return out;
}

void writeGlb(const std::filesystem::path& path, const Character& ch, const Animation* animation,
              const GlbExportOptions& opt) {
    const std::string bytes = encodeGlb(ch, animation, opt);
    writeFileAtomically(path, bytes);
}

}  // namespace come
