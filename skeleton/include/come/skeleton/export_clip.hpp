#pragma once
// The whole export pipeline behind `come export` and the plugin's save: read a clip, choose the
// character, map its joints, retarget, optionally lock the feet, resample, write GLB or BVH.
#include <string>

#include "come/skeleton/character.hpp"
#include "come/skeleton/humanml3d.hpp"
#include "come/skeleton/retarget.hpp"

namespace come {

struct ExportRequest {
    std::string input;      // .npy: features (T, 263) or joints (T, 22, 3)
    std::string output;     // .glb or .bvh
    std::string character;  // file, "builtin:mannequin|smpl|bandai", or "" (mannequin for GLB,
                            // the SMPL skeleton for BVH)
    std::string jointMap;   // optional JSON joint map file
    float fps = 20.0f;      // output frame rate
    bool inPlace = false;
    bool footLock = false;  // needs features (their foot-contact columns)
    TwistSource twist = TwistSource::kMinimal;
};

struct ExportSummary {
    int frames = 0;
    float fps = 0.0f;
    std::string character;
    int bones = 0;
    float scale = 1.0f;
    bool footLocked = false;
};

// A built-in ("builtin:mannequin", "builtin:smpl", "builtin:bandai") or a loaded character.
Character resolveCharacter(const std::string& name);

// From a file (request.input).
ExportSummary exportClip(const ExportRequest& request);
// From clips in memory (request.input unused); `features` may be null when only joints exist.
ExportSummary exportMotion(const JointClip& joints, const FeatureClip* features,
                           const ExportRequest& request);

}  // namespace come
