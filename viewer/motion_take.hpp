#pragma once
// One motion shown in the viewer (a dataset clip, a file, or one generated sample) and the
// character it is retargeted onto. Retargeting runs once per take and character, not per frame.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "come/skeleton/animation.hpp"
#include "come/skeleton/character.hpp"
#include "come/skeleton/humanml3d.hpp"
#include "come/skeleton/joint_map.hpp"

namespace come::viewer {

struct CharacterRig {
    std::string source;    // file path or "builtin:mannequin"
    std::string jointMap;  // the JSON map it was loaded with ("": the automatic map)
    Character character;
    JointMap map;
};

// "builtin:mannequin" or a GLB/glTF/FBX file, mapped by `jointMap` (a JSON file) or
// automatically; throws naming the file.
CharacterRig loadCharacterRig(const std::string& source, const std::string& jointMap = {});

struct MotionTake {
    std::string label;
    std::optional<FeatureClip> features;  // when known (foot contacts, foot lock on export)
    JointClip joints;                     // metres, HumanML3D order
    Animation animation;                  // on the current character
    float scale = 1.0f;                   // character units per metre
    std::vector<int> transitions;         // a composed clip's segment starts (frames)
    float heading =
        0.0f;  // radians: `joints` are the features' turned by it (runtime/start_heading)

    int frames() const { return joints.frames; }
    // Foot contact of the 4 channels (left ankle, left toe, right ankle, right toe) at a frame.
    bool contact(int frame, int channel) const;
};

// From 263-dim features (joints recovered) or joints alone; retargeted onto `rig`.
MotionTake makeTake(std::string label, std::optional<FeatureClip> features, JointClip joints,
                    const CharacterRig& rig);
void retargetTake(MotionTake& take, const CharacterRig& rig);

// Reads a .npy of shape (T, 263) or (T, 22, 3), or an exported motion file (BVH, or a glTF /
// GLB / FBX animation; readMotionFileJoints); errors name the file.
MotionTake loadTakeFile(const std::string& path, const CharacterRig& rig);

}  // namespace come::viewer
