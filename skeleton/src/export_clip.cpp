#include "come/skeleton/export_clip.hpp"

#include <filesystem>
#include <stdexcept>

#include "come/skeleton/atomic_file.hpp"
#include "come/skeleton/bvh_export.hpp"
#include "come/skeleton/features.hpp"
#include "come/skeleton/foot_lock.hpp"
#include "come/skeleton/glb_export.hpp"
#include "come/skeleton/heading.hpp"
#include "come/skeleton/joint_map.hpp"
#include "come/skeleton/mannequin.hpp"
#include "come/skeleton/motion_file.hpp"
#include "come/skeleton/npy.hpp"
#include "come/skeleton/resample.hpp"

namespace come {

std::optional<ExportFormat> exportFormatOf(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (ext == ".glb") return ExportFormat::kGlb;
    if (ext == ".bvh") return ExportFormat::kBvh;
    return std::nullopt;
}

namespace {

ExportFormat requireExportFormat(const std::string& path) {
    const auto format = exportFormatOf(path);
    if (!format) throw std::runtime_error(path + ": the output must end in .glb or .bvh");
    return *format;
}

}  // namespace

Character resolveCharacter(const std::string& name) {
    if (name == "builtin:mannequin") return makeMannequin();
    if (name == "builtin:smpl" || name == "builtin:bandai") {
        Character ch;
        ch.name = name;
        ch.skeleton = name == "builtin:smpl" ? smplSkeleton() : bandaiSkeleton();
        return ch;
    }
    if (name.rfind("builtin:", 0) == 0)
        throw std::runtime_error("unknown built-in character '" + name +
                                 "' (builtin:mannequin, builtin:smpl, builtin:bandai)");
    return loadCharacter(name);
}

RetargetResult retargetForExport(const Skeleton& skeleton, const JointMap& map,
                                 const JointClip& joints, const FeatureClip* features,
                                 const ExportRequest& request) {
    RetargetInput input;
    input.joints = turnedBy(joints, request.heading);
    input.fps = kFps;
    RetargetOptions options;
    options.inPlace = request.inPlace;
    options.twist = request.twist;
    if (request.twist == TwistSource::kClipRotations) {
        if (!features) throw std::runtime_error("--twist clip needs 263-dim features as input");
        input.rotations = localRotationsFromFeatures(*features);
    }
    RetargetResult result = retarget(skeleton, map, input, options);
    if (request.footLock) {
        if (!features)
            throw std::runtime_error("foot locking needs 263-dim features (foot contacts)");
        FootContacts contacts = footContactsFromFeatures(*features);
        contacts.resize(result.animation.frames,
                        contacts.empty() ? std::array<float, 4>{} : contacts.back());
        applyFootLock(skeleton, map, result.animation, contacts);
    }
    if (request.fps != result.animation.fps)
        result.animation = resampleAnimation(result.animation, request.fps);
    return result;
}

void writeExportedAnimation(const std::string& path, const Character& character,
                            const Animation& animation) {
    if (requireExportFormat(path) == ExportFormat::kGlb)
        writeGlb(path, character, &animation);
    else
        writeAnimationBvh(path, character.skeleton, animation);
}

ExportSummary exportMotion(const JointClip& joints, const FeatureClip* features,
                           const ExportRequest& request) {
    const ExportFormat format = requireExportFormat(request.output);
    std::string characterName = request.character;
    if (characterName.empty())
        characterName = format == ExportFormat::kGlb ? "builtin:mannequin" : "builtin:smpl";
    const Character character = resolveCharacter(characterName);
    const JointMap map = request.jointMap.empty()
                             ? autoJointMap(character.skeleton, characterName)
                             : readJointMap(request.jointMap, character.skeleton);
    const RetargetResult result =
        retargetForExport(character.skeleton, map, joints, features, request);
    writeExportedAnimation(request.output, character, result.animation);
    ExportSummary summary;
    summary.automaticJointMap = request.jointMap.empty();
    summary.jointMapJson = jointMapToJson(map, character.skeleton);
    if (!request.saveJointMap.empty())
        writeFileAtomically(request.saveJointMap, summary.jointMapJson);
    summary.frames = result.animation.frames;
    summary.fps = result.animation.fps;
    summary.character = characterName;
    summary.bones = static_cast<int>(character.skeleton.bones.size());
    summary.scale = result.scale;
    summary.footLocked = request.footLock;
    return summary;
}

ExportSummary exportClip(const ExportRequest& request) {
    if (isMotionFilePath(request.input)) {  // a BVH, GLB, ... retargeted onto another character
        const MotionFileClip clip = readMotionFileClip(request.input);
        return exportMotion(clip.joints, &clip.features, request);
    }
    const NpyArray array = readNpy(request.input, size_t(512) << 20);
    if (array.shape.size() == 2) {
        const FeatureClip features = featureClipFromNpy(array, request.input);
        const JointClip joints = jointsFromFeatures(features);
        return exportMotion(joints, &features, request);
    }
    const JointClip joints = jointClipFromNpy(array, request.input);
    return exportMotion(joints, nullptr, request);
}

}  // namespace come
