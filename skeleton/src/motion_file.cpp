// Motion files as joints: the file's own skeleton animated, its mapped bones sampled at 20 fps.
#include "come/skeleton/motion_file.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "come/skeleton/animation.hpp"
#include "come/skeleton/bandai_import.hpp"
#include "come/skeleton/bvh.hpp"
#include "come/skeleton/character.hpp"
#include "come/skeleton/character_assimp.hpp"
#include "come/skeleton/character_gltf.hpp"
#include "come/skeleton/features.hpp"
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
    // A BVH's zero pose is only as meaningful as its offsets: an exporter that keeps a rig's rest
    // rotations in the channels (ours, for rigs whose bones are not axis-aligned) writes a zero
    // pose that is no pose at all. The first frame is a real pose: the skeleton is mapped on it.
    if (clip.frames > 0) {
        const auto& first = out.positions.front();
        for (size_t b = 0; b < out.skeleton.bones.size(); ++b) {
            const int parent = out.skeleton.bones[b].parent;
            out.skeleton.bones[b].translation =
                parent < 0 ? first[b] : first[b] - first[static_cast<size_t>(parent)];
        }
    }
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
    if (!(legs > 1e-6f) || !std::isfinite(legs))
        throw std::runtime_error(path + ": the rest pose's legs have no length");
    return humanml3dTargetLegLength() / legs;
}

// The rotation that turns the file's up axis (the pelvis-to-head direction of the first frame)
// into +Y, and the axis it found ("+Y" when the file is Y-up already).
// The named up axes, as unit vectors.
const std::pair<const char*, glm::vec3> kUpAxes[] = {{"+X", {1, 0, 0}}, {"-X", {-1, 0, 0}},
                                                     {"+Y", {0, 1, 0}}, {"-Y", {0, -1, 0}},
                                                     {"+Z", {0, 0, 1}}, {"-Z", {0, 0, -1}}};

// `forced` names the axis instead ("" detects it).
std::pair<glm::mat3, std::string> uprightRotation(const SampledSkeleton& s, const JointMap& map,
                                                  const std::string& forced,
                                                  const std::string& path) {
    const int top = map.bone[kHead] >= 0 ? map.bone[kHead] : map.bone[kNeck];
    glm::vec3 up = s.positions.front()[top] - s.positions.front()[map.bone[kPelvis]];
    if (!forced.empty()) {
        bool known = false;
        for (const auto& [name, axis] : kUpAxes)
            if (forced == name) up = axis, known = true;
        if (!known)
            throw std::runtime_error(path + ": up axis '" + forced +
                                     "' is not one of +Y, -Y, +Z, -Z, +X, -X");
    }
    const glm::vec3 a = glm::abs(up);
    // Columns are the images of x, y, z.
    if (a.z >= a.x && a.z >= a.y)
        return up.z > 0 ? std::pair{glm::mat3(1, 0, 0, 0, 0, -1, 0, 1, 0), std::string("+Z")}
                        : std::pair{glm::mat3(1, 0, 0, 0, 0, 1, 0, -1, 0), std::string("-Z")};
    if (a.x >= a.y)
        return up.x > 0 ? std::pair{glm::mat3(0, 1, 0, -1, 0, 0, 0, 0, 1), std::string("+X")}
                        : std::pair{glm::mat3(0, -1, 0, 1, 0, 0, 0, 0, 1), std::string("-X")};
    return up.y > 0 ? std::pair{glm::mat3(1.0f), std::string("+Y")}
                    : std::pair{glm::mat3(1, 0, 0, 0, -1, 0, 0, 0, -1), std::string("-Y")};
}

// Joints a map may leave out (isOptionalJoint) placed where HumanML3D's skeleton has them, so
// that HumanML3D processing sees no zero-length bone: spine and neck joints between their mapped
// neighbours, collars part way from the chest to the shoulders, the head above the neck, the toes
// ahead of the ankles.
void placeUnmappedJoints(const JointMap& map, JointClip& clip) {
    const int chain[] = {kPelvis, kSpine1, kSpine2, kSpine3, kNeck, kHead};
    const glm::vec3 up(0.0f, 1.0f, 0.0f);
    for (int f = 0; f < clip.frames; ++f) {
        auto at = [&](int j) -> glm::vec3& { return clip.at(f, j); };
        for (int i = 1; i < 5; ++i) {
            if (map.bone[chain[i]] >= 0) continue;
            int below = i - 1, above = i + 1;
            while (above < 6 && map.bone[chain[above]] < 0) ++above;
            if (above == 6) continue;  // only the neck can be last here; the head is below
            while (below > 0 && map.bone[chain[below]] < 0) --below;
            const float u = float(i - below) / float(above - below);
            at(chain[i]) = glm::mix(at(chain[below]), at(chain[above]), u);
        }
        if (map.bone[kHead] < 0) at(kHead) = at(kNeck) + 0.6f * (at(kNeck) - at(kSpine3));
        if (map.bone[kLeftCollar] < 0)
            at(kLeftCollar) = glm::mix(at(kSpine3), at(kLeftShoulder), 0.4f);
        if (map.bone[kRightCollar] < 0)
            at(kRightCollar) = glm::mix(at(kSpine3), at(kRightShoulder), 0.4f);
        glm::vec3 forward = glm::cross(at(kLeftHip) - at(kRightHip), up);
        forward.y = 0.0f;
        if (glm::length(forward) < 1e-6f) forward = glm::vec3(0, 0, 1);
        forward = glm::normalize(forward);
        const float leg = glm::distance(at(kLeftHip), at(kLeftKnee));
        for (const auto& [toe, ankle] :
             {std::pair{kLeftFoot, kLeftAnkle}, {kRightFoot, kRightAnkle}})
            if (map.bone[toe] < 0) at(toe) = at(ankle) + leg * (0.32f * forward - 0.15f * up);
    }
}

}  // namespace

bool isUpAxisName(const std::string& name) {
    for (const auto& [axis, direction] : kUpAxes)
        if (name == axis) return true;
    return false;
}

bool isMotionFilePath(const std::string& path) {
    const std::string ext = lowerExtension(path);
    return ext == ".bvh" || ext == ".glb" || ext == ".gltf" || ext == ".fbx" || ext == ".dae";
}

MotionFileJoints readMotionFileJoints(const std::string& path, const std::string& jointMapPath,
                                      const std::string& upAxis) {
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
    const auto [upright, axis] = uprightRotation(sampled, map, upAxis, path);
    out.upAxis = axis;
    // The mapped bones at the file's rate, upright, then resampled to 20 fps as imports are.
    JointClip atSourceRate(sourceFrames);
    for (int f = 0; f < sourceFrames; ++f)
        for (int j = 0; j < kNumJoints; ++j) {
            const int bone = map.bone[j];  // unmapped joints are placed below
            if (bone >= 0)
                atSourceRate.at(f, j) = upright * sampled.positions[f][bone] * out.metresPerUnit;
        }
    placeUnmappedJoints(map, atSourceRate);
    out.joints = resampleJoints(atSourceRate, sampled.fps, kFps);
    return out;
}

MotionFileClip readMotionFileClip(const std::string& path, const std::string& jointMapPath) {
    const MotionFileJoints read = readMotionFileJoints(path, jointMapPath);
    if (read.joints.frames < 2)
        throw std::runtime_error(path + ": " + std::to_string(read.joints.frames) +
                                 " frame at 20 fps; a clip needs at least 2");
    MotionFileClip clip;
    clip.features = featuresFromJoints(read.joints);
    clip.joints = jointsFromFeatures(clip.features);
    return clip;
}

}  // namespace come
