#pragma once
// Joint targets: a joint of the clip at a position at a frame, each with a weight: an
// end-effector target (a wrist or a foot), a pelvis waypoint, or, all 22 joints at one frame, a
// full-body keyframe pose taken from a clip's frame. Generation meets them by sampling-time
// guidance (runtime/constraint_guidance). The file the CLI reads (`come generate --targets`):
//
//   {"fps": 20,
//    "targets": [{"t": 2.0, "joint": "r_wrist", "position": [0.3, 1.6, 0.4],
//                 "weight": 1.0, "space": "world", "horizontal": false}, ...],
//    "poses":   [{"t": 4.0, "clip": "pose.npy", "frame": 12, "weight": 1.0,
//                 "space": "body"}, ...]}
//
// Times in seconds at 20 fps (frame round(t * 20), inside the clip); joints by HumanML3D name
// (jointName: "pelvis", "l_foot", "r_wrist", ...); positions in metres. "space": "world" (the
// clip's global frame, the default for targets) or "body" (the body's own frame at that frame:
// x and z from the pelvis over the ground in its heading, +Z forward, y the height; the default
// for poses, so that a pose is struck wherever the body is). "horizontal": only x and z count.
// A pose's "clip" is a feature .npy (T, 263), as `come generate --out` writes, relative to the
// file's folder. "weight" in (0, 100], default 1 (a trajectory frame weighs 1). Unknown
// fields, duplicate keys, wrong types and files over kMaxJointTargetsBytes are errors naming
// the field.
#include <glm/glm.hpp>

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "come/skeleton/features.hpp"

namespace come {

enum class TargetSpace {
    kWorld,  // the clip's global frame (frame 0's pelvis over the origin, facing +Z)
    kBody,   // the body's own frame at the target's frame (see above)
};

struct JointTarget {
    int frame = 0;
    int joint = 0;             // HumanML3D's order (0 pelvis .. 21 r_wrist)
    glm::vec3 position{0.0f};  // metres
    float weight = 1.0f;       // (0, kMaxTargetWeight]
    bool horizontal = false;   // only x and z count: the height stays the motion's own
    TargetSpace space = TargetSpace::kWorld;
};

inline constexpr float kMaxTargetWeight = 100.0f;
inline constexpr size_t kMaxJointTargets = 8192;
inline constexpr size_t kMaxJointTargetsBytes = size_t(1) << 20;
inline constexpr int kMaxTargetPoses = 64;

// The joint named `name` ("pelvis" .. "r_wrist"), or -1.
int jointIndex(std::string_view name);

// The 22 targets of a full-body pose: frame `sourceFrame` of `source` struck at `frame`, in
// `space` (body: its rotation-invariant joints and the pelvis height; world: its global joints).
std::vector<JointTarget> poseTargets(const FeatureClip& source, int sourceFrame, int frame,
                                     float weight, TargetSpace space);

// Parses a targets file for a clip of `frames` frames; pose clips are read from `baseDir`.
// Errors are std::runtime_error "NAME: field PATH: what".
std::vector<JointTarget> parseJointTargets(std::string_view json, int frames,
                                           const std::string& nameForErrors,
                                           const std::filesystem::path& baseDir);
std::vector<JointTarget> readJointTargets(const std::filesystem::path& path, int frames);

}  // namespace come
