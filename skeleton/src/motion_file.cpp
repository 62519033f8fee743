// Motion files as joints: the file's own skeleton animated, its mapped bones sampled at 20 fps.
#include "come/skeleton/motion_file.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include <glm/geometric.hpp>

#include "come/skeleton/animation.hpp"
#include "come/skeleton/bandai_import.hpp"
#include "come/skeleton/bvh.hpp"
#include "come/skeleton/character.hpp"
#include "come/skeleton/character_assimp.hpp"
#include "come/skeleton/character_gltf.hpp"
#include "come/skeleton/joint_map.hpp"
#include "come/skeleton/retarget.hpp"
#include "come/skeleton/target_skeleton.hpp"

namespace come {
namespace {

constexpr double kMaxPreviewSeconds = 3600.0;  // an hour: 72,000 frames, about 19 MB of joints

std::string lowerExtension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return ext;
}

// One animated skeleton: per source frame, every bone's global position.
struct SampledSkeleton {
    Skeleton skeleton;
    float fps = 0.0f;
    std::vector<std::vector<glm::vec3>> positions;
};

SampledSkeleton sampleBvh(const std::string& path) {
    const BvhClip clip = readBvh(path);
    SampledSkeleton out;
    for (const BvhJoint& joint : clip.joints) {
        Bone bone;
        bone.name = joint.name;
        bone.parent = joint.parent;
        bone.translation = joint.offset;
        out.skeleton.bones.push_back(std::move(bone));
    }
    if (!(clip.frameTime > 0.0)) throw std::runtime_error(path + ": frame time is not positive");
    if ((clip.frames - 1) * clip.frameTime > kMaxPreviewSeconds)  // before any FK
        throw std::runtime_error(path + ": longer than an hour; previews are limited to that");
    out.fps = static_cast<float>(1.0 / clip.frameTime);
    for (int f = 0; f < clip.frames; ++f) out.positions.push_back(bvhGlobalPositions(clip, f));
    return out;
}

SampledSkeleton sampleAnimated(const Skeleton& skeleton, const Animation& animation) {
    SampledSkeleton out;
    out.skeleton = skeleton;
    out.fps = animation.fps;
    for (int f = 0; f < animation.frames; ++f)
        out.positions.push_back(animationGlobalPositions(skeleton, animation, f));
    return out;
}

// Metres per file unit: the rest pose's legs (hip to ankle) as long as HumanML3D's.
float metresPerUnit(const Skeleton& skeleton, const JointMap& map, const std::string& path) {
    const float legs = restLegLength(skeleton, map);
    const auto& target = humanml3dTargetOffsets();
    const float reference =
        0.5f * (glm::length(target[kLeftKnee]) + glm::length(target[kLeftAnkle]) +
                glm::length(target[kRightKnee]) + glm::length(target[kRightAnkle]));
    if (!(legs > 1e-6f) || !std::isfinite(legs))
        throw std::runtime_error(path + ": the rest pose's legs have no length");
    return reference / legs;
}

}  // namespace

bool isMotionFilePath(const std::string& path) {
    const std::string ext = lowerExtension(path);
    return ext == ".bvh" || ext == ".glb" || ext == ".gltf" || ext == ".fbx" || ext == ".dae";
}

MotionFileJoints readMotionFileJoints(const std::string& path, const std::string& jointMapPath) {
    const std::string ext = lowerExtension(path);
    SampledSkeleton sampled;
    if (ext == ".bvh") {
        sampled = sampleBvh(path);
    } else if (ext == ".glb" || ext == ".gltf") {
        const GltfAnimated file = loadAnimatedGltf(path, kFps);
        sampled = sampleAnimated(file.character.skeleton, file.animation);
    } else if (ext == ".fbx" || ext == ".dae") {
        const AssimpAnimated file = loadAnimatedAssimp(path, kFps);
        sampled = sampleAnimated(file.character.skeleton, file.animation);
    } else {
        throw std::runtime_error(path + ": not a motion file (.bvh, .glb, .gltf, .fbx, .dae)");
    }
    const int sourceFrames = static_cast<int>(sampled.positions.size());
    if (sourceFrames < 1) throw std::runtime_error(path + ": the animation has no frames");
    if ((sourceFrames - 1) / static_cast<double>(sampled.fps) > kMaxPreviewSeconds)
        throw std::runtime_error(path + ": longer than an hour; previews are limited to that");
    const JointMap map = jointMapPath.empty() ? autoJointMap(sampled.skeleton, path)
                                              : readJointMap(jointMapPath, sampled.skeleton);
    MotionFileJoints out;
    out.sourceFps = sampled.fps;
    out.sourceFrames = sourceFrames;
    out.metresPerUnit = metresPerUnit(sampled.skeleton, map, path);
    // The mapped bones at the file's rate, then resampled to 20 fps as imports are.
    JointClip atSourceRate(sourceFrames);
    for (int f = 0; f < sourceFrames; ++f)
        for (int j = 0; j < kNumJoints; ++j) {
            const int bone = map.bone[j];  // an unmapped optional joint sits on its parent
            atSourceRate.at(f, j) = bone >= 0 ? sampled.positions[f][bone] * out.metresPerUnit
                                              : atSourceRate.at(f, kJointParents[j]);
        }
    out.joints = resampleJoints(atSourceRate, sampled.fps, kFps);
    return out;
}

}  // namespace come
