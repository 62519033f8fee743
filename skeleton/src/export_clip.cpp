#include "come/skeleton/export_clip.hpp"

#include <filesystem>
#include <stdexcept>

#include "come/skeleton/bvh_export.hpp"
#include "come/skeleton/features.hpp"
#include "come/skeleton/foot_lock.hpp"
#include "come/skeleton/glb_export.hpp"
#include "come/skeleton/joint_map.hpp"
#include "come/skeleton/mannequin.hpp"
#include "come/skeleton/npy.hpp"
#include "come/skeleton/resample.hpp"

namespace come {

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

ExportSummary exportMotion(const JointClip& joints, const FeatureClip* features,
                           const ExportRequest& request) {
    std::string ext = std::filesystem::path(request.output).extension().string();
    for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (ext != ".glb" && ext != ".bvh")
        throw std::runtime_error(request.output + ": the output must end in .glb or .bvh");
    const bool glb = ext == ".glb";
    const std::string characterName = request.character.empty()
                                          ? (glb ? "builtin:mannequin" : "builtin:smpl")
                                          : request.character;
    const Character character = resolveCharacter(characterName);
    const JointMap map = request.jointMap.empty()
                             ? autoJointMap(character.skeleton, characterName)
                             : readJointMap(request.jointMap, character.skeleton);
    RetargetInput input;
    input.joints = joints;
    input.fps = kFps;
    RetargetOptions options;
    options.inPlace = request.inPlace;
    options.twist = request.twist;
    if (request.twist == TwistSource::kClipRotations) {
        if (!features) throw std::runtime_error("--twist clip needs 263-dim features as input");
        input.rotations = localRotationsFromFeatures(*features);
    }
    RetargetResult result = retarget(character.skeleton, map, input, options);
    ExportSummary summary;
    if (request.footLock) {
        if (!features)
            throw std::runtime_error("foot locking needs 263-dim features (foot contacts)");
        FootContacts contacts = footContactsFromFeatures(*features);
        contacts.resize(result.animation.frames,
                        contacts.empty() ? std::array<float, 4>{} : contacts.back());
        applyFootLock(character.skeleton, map, result.animation, contacts);
        summary.footLocked = true;
    }
    Animation animation = request.fps == result.animation.fps
                              ? std::move(result.animation)
                              : resampleAnimation(result.animation, request.fps);
    if (glb)
        writeGlb(request.output, character, &animation);
    else
        writeAnimationBvh(request.output, character.skeleton, animation);
    summary.frames = animation.frames;
    summary.fps = animation.fps;
    summary.character = characterName;
    summary.bones = static_cast<int>(character.skeleton.bones.size());
    summary.scale = result.scale;
    return summary;
}

ExportSummary exportClip(const ExportRequest& request) {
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
