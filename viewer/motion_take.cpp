#include "motion_take.hpp"

#include <filesystem>
#include <stdexcept>

#include "come/skeleton/export_clip.hpp"
#include "come/skeleton/features.hpp"
#include "come/skeleton/motion_file.hpp"
#include "come/skeleton/npy.hpp"
#include "come/skeleton/retarget.hpp"

namespace come::viewer {

CharacterRig loadCharacterRig(const std::string& source, const std::string& jointMap) {
    CharacterRig rig;
    rig.source = source;
    rig.jointMap = jointMap;
    rig.character = resolveCharacter(source);
    rig.map = jointMap.empty() ? autoJointMap(rig.character.skeleton, source)
                               : readJointMap(jointMap, rig.character.skeleton);
    return rig;
}

bool MotionTake::contact(int frame, int channel) const {
    if (!features || frame < 0 || frame >= features->frames || channel < 0 || channel > 3)
        return false;
    return features->frame(frame)[columns::kFootContacts + channel] > 0.5f;
}

void retargetTake(MotionTake& take, const CharacterRig& rig) {
    RetargetInput input;
    input.joints = take.joints;
    RetargetResult result = retarget(rig.character.skeleton, rig.map, input);
    take.animation = std::move(result.animation);
    take.scale = result.scale;
}

MotionTake makeTake(std::string label, std::optional<FeatureClip> features, JointClip joints,
                    const CharacterRig& rig) {
    MotionTake take;
    take.label = std::move(label);
    take.features = std::move(features);
    take.joints = std::move(joints);
    if (take.joints.frames < 1) throw std::runtime_error(take.label + ": clip has no frames");
    retargetTake(take, rig);
    return take;
}

MotionTake loadTakeFile(const std::string& path, const CharacterRig& rig) {
    if (isMotionFilePath(path)) {
        const std::string label = std::filesystem::path(path).filename().string();
        return makeTake(label, std::nullopt, readMotionFileJoints(path).joints, rig);
    }
    const NpyArray array = readNpy(path, size_t(256) << 20);
    const std::string label = std::filesystem::path(path).filename().string();
    if (array.shape.size() == 2) {
        FeatureClip features = featureClipFromNpy(array, path);
        JointClip joints = jointsFromFeatures(features);
        return makeTake(label, std::move(features), std::move(joints), rig);
    }
    if (array.shape.size() == 3)
        return makeTake(label, std::nullopt, jointClipFromNpy(array, path), rig);
    throw std::runtime_error(path + ": expected shape (T, 263) or (T, 22, 3)");
}

}  // namespace come::viewer
