#pragma once
// The whole export pipeline behind `come export` and the plugin's save: read a clip, choose the
// character, map its joints, retarget, optionally lock the feet, resample, write GLB or BVH.
#include <optional>
#include <string>

#include "come/skeleton/animation.hpp"
#include "come/skeleton/character.hpp"
#include "come/skeleton/humanml3d.hpp"
#include "come/skeleton/joint_map.hpp"
#include "come/skeleton/retarget.hpp"

namespace come {

struct ExportRequest {
    std::string input;         // .npy: features (T, 263) or joints (T, 22, 3); or a motion file
                               // (.bvh, .glb, .gltf, .fbx, .dae: readMotionFileClip)
    std::string output;        // .glb or .bvh
    std::string character;     // file, "builtin:mannequin|smpl|bandai", or "" (mannequin for GLB,
                               // the SMPL skeleton for BVH)
    std::string jointMap;      // optional JSON joint map file
    std::string saveJointMap;  // optional: where to write the map used, as JSON (atomically)
    float fps = 20.0f;         // output frame rate
    bool inPlace = false;
    bool footLock = false;  // needs features (their foot-contact columns)
    TwistSource twist = TwistSource::kMinimal;
    // The clip turned about +Y through the origin first (radians; come/skeleton/heading): a
    // feature file holds a clip in its own frame, facing +Z, whatever heading it was made with.
    float heading = 0.0f;
};

struct ExportSummary {
    int frames = 0;
    float fps = 0.0f;
    std::string character;
    int bones = 0;
    float scale = 1.0f;
    bool footLocked = false;
    bool automaticJointMap = false;  // no --joint-map: the map was proposed (proposedJointMap)
    std::string jointMapJson;        // the map used (jointMapToJson)
};

enum class ExportFormat { kGlb, kBvh };

// By the extension of `path` (.glb or .bvh, any case); nullopt for any other.
std::optional<ExportFormat> exportFormatOf(const std::string& path);

// A built-in ("builtin:mannequin", "builtin:smpl", "builtin:bandai") or a loaded character.
Character resolveCharacter(const std::string& name);

// The motion half of an export: the 20 fps clip retargeted onto `skeleton` (in place when asked),
// its feet locked on the features' contacts and resampled to the requested rate. Only the
// request's fps, inPlace, footLock and twist are used; `features` may be null unless footLock
// or TwistSource::kClipRotations need them.
RetargetResult retargetForExport(const Skeleton& skeleton, const JointMap& map,
                                 const JointClip& joints, const FeatureClip* features,
                                 const ExportRequest& request);

// The writing half: GLB (skin, meshes, animation) or BVH by the extension of `path`, written
// atomically. Throws std::runtime_error for any other extension.
void writeExportedAnimation(const std::string& path, const Character& character,
                            const Animation& animation);

// From a file (request.input).
ExportSummary exportClip(const ExportRequest& request);
// From clips in memory (request.input unused); `features` may be null when only joints exist.
// Resolves the character and its joint map, then retargetForExport and writeExportedAnimation.
ExportSummary exportMotion(const JointClip& joints, const FeatureClip* features,
                           const ExportRequest& request);

}  // namespace come
