// Assimp-backed loader: FBX, DAE and the other formats Assimp reads.
#include "come/skeleton/character_assimp.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <stdexcept>

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/Importer.hpp>

namespace come {
namespace {

glm::mat4 toGlm(const aiMatrix4x4& m) {
    // aiMatrix4x4 is row-major (a1..a4 the first row); glm is column-major.
    glm::mat4 out;
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) out[c][r] = m[r][c];
    return out;
}

struct Loaded {
    Assimp::Importer importer;
    const aiScene* scene = nullptr;
};

void import(Loaded& loaded, const std::string& path, const CharacterLimits& limits) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec))
        throw std::runtime_error(path + ": not a readable file");
    const auto size = std::filesystem::file_size(path, ec);
    if (ec || size > limits.maxFileBytes)
        throw std::runtime_error(path + ": larger than " + std::to_string(limits.maxFileBytes) +
                                 " bytes");
    loaded.importer.SetPropertyBool(AI_CONFIG_IMPORT_FBX_PRESERVE_PIVOTS, false);
    loaded.importer.SetPropertyInteger(AI_CONFIG_PP_LBW_MAX_WEIGHTS, 4);
    loaded.scene = loaded.importer.ReadFile(
        path, aiProcess_Triangulate | aiProcess_LimitBoneWeights | aiProcess_GenSmoothNormals |
                  aiProcess_ValidateDataStructure);
    if (!loaded.scene || !loaded.scene->mRootNode)
        throw std::runtime_error(path +
                                 ": Assimp cannot read it: " + loaded.importer.GetErrorString());
}

// Flattens the node tree (depth-first, parents first) with a depth bound.
void collectNodes(const aiNode* node, int parent, int depth, const std::string& path,
                  const CharacterLimits& limits, std::vector<const aiNode*>& nodes,
                  std::vector<int>& parents) {
    if (depth > limits.maxDepth)
        throw std::runtime_error(path + ": node hierarchy deeper than " +
                                 std::to_string(limits.maxDepth));
    if (static_cast<int>(nodes.size()) >= 65535)
        throw std::runtime_error(path + ": too many nodes");
    const int self = static_cast<int>(nodes.size());
    nodes.push_back(node);
    parents.push_back(parent);
    for (unsigned c = 0; c < node->mNumChildren; ++c)
        collectNodes(node->mChildren[c], self, depth + 1, path, limits, nodes, parents);
}

Character flatten(const aiScene* scene, const std::string& path, const CharacterLimits& limits) {
    std::vector<const aiNode*> nodes;
    std::vector<int> parents;
    collectNodes(scene->mRootNode, -1, 0, path, limits, nodes, parents);
    std::map<std::string, int> nodeByName;
    for (size_t i = 0; i < nodes.size(); ++i)
        nodeByName.emplace(nodes[i]->mName.C_Str(), static_cast<int>(i));

    std::vector<glm::mat4> nodeGlobal(nodes.size());
    for (size_t i = 0; i < nodes.size(); ++i) {
        const glm::mat4 local = toGlm(nodes[i]->mTransformation);
        nodeGlobal[i] = parents[i] >= 0 ? nodeGlobal[parents[i]] * local : local;
    }
    // Which nodes are bones.
    std::vector<bool> isBone(nodes.size(), false);
    bool anySkin = false;
    for (unsigned m = 0; m < scene->mNumMeshes; ++m)
        for (unsigned b = 0; b < scene->mMeshes[m]->mNumBones; ++b) {
            const auto it = nodeByName.find(scene->mMeshes[m]->mBones[b]->mName.C_Str());
            if (it == nodeByName.end())
                throw std::runtime_error(path + ": mesh bone '" +
                                         std::string(scene->mMeshes[m]->mBones[b]->mName.C_Str()) +
                                         "' names no node");
            for (int n = it->second; n >= 0 && !isBone[n]; n = parents[n]) isBone[n] = true;
            anySkin = true;
        }
    if (!anySkin) std::fill(isBone.begin(), isBone.end(), true);
    std::vector<int> nodeToBone(nodes.size(), -1);
    Character out;
    out.name = path;
    for (size_t i = 0; i < nodes.size(); ++i) {
        if (!isBone[i]) continue;
        if (static_cast<int>(out.skeleton.bones.size()) >= limits.maxBones)
            throw std::runtime_error(path + ": more than " + std::to_string(limits.maxBones) +
                                     " bones");
        Bone bone;
        bone.name = nodes[i]->mName.length ? nodes[i]->mName.C_Str() : "node" + std::to_string(i);
        // Parents precede children in depth-first order, and a bone's ancestors are bones.
        bone.parent = parents[i] >= 0 ? nodeToBone[parents[i]] : -1;
        decomposeTrs(toGlm(nodes[i]->mTransformation), bone.translation, bone.rotation, bone.scale,
                     path + ": node '" + bone.name + "'");
        bone.inverseBind = glm::inverse(nodeGlobal[i]);
        nodeToBone[i] = static_cast<int>(out.skeleton.bones.size());
        out.skeleton.bones.push_back(bone);
    }
    // Names must be unique for joint maps; Assimp may repeat them (e.g. several "Armature").
    {
        std::set<std::string> seen;
        for (auto& b : out.skeleton.bones) {
            std::string name = b.name;
            for (int k = 2; !seen.insert(name).second; ++k) name = b.name + "." + std::to_string(k);
            b.name = name;
        }
    }
    for (unsigned i = 0; i < scene->mNumMaterials; ++i) {
        Material mat;
        aiString name;
        if (scene->mMaterials[i]->Get(AI_MATKEY_NAME, name) == AI_SUCCESS) mat.name = name.C_Str();
        aiColor4D colour;
        if (scene->mMaterials[i]->Get(AI_MATKEY_BASE_COLOR, colour) == AI_SUCCESS ||
            scene->mMaterials[i]->Get(AI_MATKEY_COLOR_DIFFUSE, colour) == AI_SUCCESS)
            mat.baseColor =
                glm::clamp(glm::vec4(colour.r, colour.g, colour.b, colour.a), 0.0f, 1.0f);
        out.materials.push_back(mat);
    }
    // Meshes: placed in model space by their node's rest transform; each bone's inverse bind is
    // its offset matrix composed with the inverse of that node transform.
    std::vector<std::pair<int, unsigned>> meshNodes;
    for (size_t i = 0; i < nodes.size(); ++i)
        for (unsigned k = 0; k < nodes[i]->mNumMeshes; ++k)
            meshNodes.emplace_back(static_cast<int>(i), nodes[i]->mMeshes[k]);
    int64_t vertices = 0, indices = 0;
    std::vector<bool> bindSet(out.skeleton.bones.size(), false);
    for (const auto& [node, meshIndex] : meshNodes) {
        if (meshIndex >= scene->mNumMeshes)
            throw std::runtime_error(path + ": mesh index out of range");
        const aiMesh* m = scene->mMeshes[meshIndex];
        if (m->mNumBones == 0 || !(m->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
        if (static_cast<int>(out.meshes.size()) >= limits.maxMeshes)
            throw std::runtime_error(path + ": more than " + std::to_string(limits.maxMeshes) +
                                     " meshes");
        vertices += m->mNumVertices;
        if (vertices > limits.maxVertices) throw std::runtime_error(path + ": too many vertices");
        const glm::mat4 meshToModel = nodeGlobal[node];
        const glm::mat3 normalMatrix = glm::transpose(glm::inverse(glm::mat3(meshToModel)));
        SkinnedMesh mesh;
        mesh.name = m->mName.length ? m->mName.C_Str() : "mesh" + std::to_string(meshIndex);
        mesh.material =
            m->mMaterialIndex < out.materials.size() ? static_cast<int>(m->mMaterialIndex) : -1;
        std::vector<std::vector<std::pair<float, int>>> influences(m->mNumVertices);
        for (unsigned b = 0; b < m->mNumBones; ++b) {
            const aiBone* bone = m->mBones[b];
            const int boneIndex = nodeToBone[nodeByName.at(bone->mName.C_Str())];
            if (!bindSet[boneIndex]) {
                out.skeleton.bones[boneIndex].inverseBind =
                    toGlm(bone->mOffsetMatrix) * glm::inverse(meshToModel);
                bindSet[boneIndex] = true;
            }
            for (unsigned w = 0; w < bone->mNumWeights; ++w) {
                const aiVertexWeight& vw = bone->mWeights[w];
                if (vw.mVertexId >= m->mNumVertices)
                    throw std::runtime_error(path + ": mesh '" + mesh.name + "' bone '" +
                                             bone->mName.C_Str() + "' weights a missing vertex");
                if (vw.mWeight > 0.0f) influences[vw.mVertexId].emplace_back(vw.mWeight, boneIndex);
            }
        }
        for (unsigned v = 0; v < m->mNumVertices; ++v) {
            const aiVector3D& p = m->mVertices[v];
            mesh.positions.push_back(glm::vec3(meshToModel * glm::vec4(p.x, p.y, p.z, 1.0f)));
            glm::vec3 n(0.0f, 1.0f, 0.0f);
            if (m->mNormals) {
                n = normalMatrix * glm::vec3(m->mNormals[v].x, m->mNormals[v].y, m->mNormals[v].z);
                const float len = glm::length(n);
                n = std::isfinite(len) && len > 1e-8f ? n / len : glm::vec3(0.0f, 1.0f, 0.0f);
            }
            mesh.normals.push_back(n);
            auto& inf = influences[v];
            std::sort(inf.begin(), inf.end(), [](auto& a, auto& b) { return a.first > b.first; });
            glm::u16vec4 j(0);
            glm::vec4 w(0.0f);
            float sum = 0.0f;
            for (size_t k = 0; k < inf.size() && k < 4; ++k) {
                j[k] = static_cast<uint16_t>(inf[k].second);
                w[k] = inf[k].first;
                sum += w[k];
            }
            if (sum > 0.0f) {
                w /= sum;
            } else {  // an unweighted vertex follows the mesh's node (or its nearest bone)
                int n2 = node;
                while (n2 >= 0 && nodeToBone[n2] < 0) n2 = parents[n2];
                j[0] = static_cast<uint16_t>(n2 >= 0 ? nodeToBone[n2] : 0);
                w = glm::vec4(1.0f, 0.0f, 0.0f, 0.0f);
            }
            mesh.joints.push_back(j);
            mesh.weights.push_back(w);
        }
        for (unsigned f = 0; f < m->mNumFaces; ++f) {
            const aiFace& face = m->mFaces[f];
            if (face.mNumIndices != 3) continue;
            indices += 3;
            if (indices > limits.maxIndices)
                throw std::runtime_error(path + ": too many triangles");
            for (int k = 0; k < 3; ++k) {
                if (face.mIndices[k] >= m->mNumVertices)
                    throw std::runtime_error(path + ": mesh '" + mesh.name +
                                             "' face index out of range");
                mesh.indices.push_back(face.mIndices[k]);
            }
        }
        out.meshes.push_back(std::move(mesh));
    }
    validateCharacter(out, path);
    return out;
}

template <typename Key>
size_t keyBefore(const Key* keys, unsigned count, double t) {
    // Last key with time <= t (keys are sorted by time).
    size_t lo = 0, hi = count;
    while (hi - lo > 1) {
        const size_t mid = (lo + hi) / 2;
        if (keys[mid].mTime <= t)
            lo = mid;
        else
            hi = mid;
    }
    return lo;
}

glm::vec3 sampleVec(const aiVectorKey* keys, unsigned count, double t) {
    const size_t i = keyBefore(keys, count, t);
    const aiVector3D& a = keys[i].mValue;
    if (i + 1 >= count || t <= keys[i].mTime) return glm::vec3(a.x, a.y, a.z);
    const aiVector3D& b = keys[i + 1].mValue;
    const double span = keys[i + 1].mTime - keys[i].mTime;
    const float u = span > 0 ? static_cast<float>((t - keys[i].mTime) / span) : 0.0f;
    return glm::mix(glm::vec3(a.x, a.y, a.z), glm::vec3(b.x, b.y, b.z), u);
}

glm::quat sampleQuat(const aiQuatKey* keys, unsigned count, double t) {
    const size_t i = keyBefore(keys, count, t);
    const aiQuaternion& a = keys[i].mValue;
    const glm::quat qa(a.w, a.x, a.y, a.z);
    if (i + 1 >= count || t <= keys[i].mTime) return glm::normalize(qa);
    const aiQuaternion& b = keys[i + 1].mValue;
    const double span = keys[i + 1].mTime - keys[i].mTime;
    const float u = span > 0 ? static_cast<float>((t - keys[i].mTime) / span) : 0.0f;
    return glm::normalize(
        glm::slerp(glm::normalize(qa), glm::normalize(glm::quat(b.w, b.x, b.y, b.z)), u));
}

}  // namespace

Character loadCharacterAssimp(const std::string& path, const CharacterLimits& limits) {
    Loaded loaded;
    import(loaded, path, limits);
    return flatten(loaded.scene, path, limits);
}

AssimpAnimated loadAnimatedAssimp(const std::string& path, float fps,
                                  const CharacterLimits& limits) {
    if (!(fps > 0.0f && fps <= 1000.0f))
        throw std::runtime_error(path + ": fps must be in (0, 1000]");
    Loaded loaded;
    import(loaded, path, limits);
    AssimpAnimated out;
    out.character = flatten(loaded.scene, path, limits);
    const Skeleton& sk = out.character.skeleton;
    if (loaded.scene->mNumAnimations == 0) throw std::runtime_error(path + ": has no animation");
    const aiAnimation* anim = loaded.scene->mAnimations[0];
    const double tps = anim->mTicksPerSecond > 0 ? anim->mTicksPerSecond : 25.0;
    const double seconds = anim->mDuration / tps;
    if (!(seconds >= 0.0 && seconds < 3600.0))
        throw std::runtime_error(path + ": animation duration invalid");
    const int frames = static_cast<int>(std::floor(seconds * fps + 1e-3)) + 1;
    out.animation = restAnimation(sk, frames, fps);
    out.animation.fps = fps;
    for (unsigned c = 0; c < anim->mNumChannels; ++c) {
        const aiNodeAnim* ch = anim->mChannels[c];
        const int b = sk.find(ch->mNodeName.C_Str());
        if (b < 0) continue;
        for (int f = 0; f < frames; ++f) {
            const double t = f / static_cast<double>(fps) * tps;
            if (ch->mNumPositionKeys)
                out.animation.translation(f, b) =
                    sampleVec(ch->mPositionKeys, ch->mNumPositionKeys, t);
            if (ch->mNumRotationKeys)
                out.animation.rotation(f, b) =
                    sampleQuat(ch->mRotationKeys, ch->mNumRotationKeys, t);
        }
    }
    return out;
}

}  // namespace come
