#pragma once
// Pelvis trajectory files: the path a COME-ControlNet generation must follow, written by the
// viewer's trajectory tool, read by the CLI and the C ABI. Two layouts (exactly one per file):
//
//   {"fps": 20, "keyframes": [{"t": 0.0, "x": 0.0, "y": 0.93, "z": 0.0}, ...]}
//       sparse: keyframe i constrains frame round(t * fps); times in seconds, strictly
//       increasing, >= 0, inside the clip, no two on the same frame; x, y, z all required.
//   {"fps": 20, "frames": [[0.0, 0.93, 0.0], null, ...]}
//       dense: entry f is frame f, null = unconstrained; may be shorter than the clip (the
//       remaining frames are unconstrained), never longer.
//
// Positions are metres in the clip's global frame (Y up), |v| <= kMaxTrajectoryCoordinate.
// "fps" must be 20 (the model's rate: nothing is resampled). Unknown fields, duplicate keys,
// wrong types, nesting deeper than the layout needs and files over kMaxTrajectoryBytes are errors.
// A point at (0, 0, 0) is still a constraint: only `mask` says which frames are constrained.
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace come {

inline constexpr size_t kMaxTrajectoryBytes = size_t(1) << 20;
inline constexpr int kMaxTrajectoryFrames = 1 << 16;
inline constexpr double kMaxTrajectoryCoordinate = 1000.0;  // metres

// Named apart from the runtime's PelvisTrajectory (glm positions, LibTorch side), which is
// filled from this one frame by frame.
struct TrajectoryConstraint {
    int frames = 0;
    std::vector<float> xyz;     // frames * 3: x, y, z of frame f at [3f, 3f + 3)
    std::vector<uint8_t> mask;  // frames: 1 = constrained; values of other frames are 0
};

enum class TrajectoryLayout { kKeyframes, kFrames };

// Parses a trajectory for a clip of `frames` frames at 20 fps (a `frames` outside
// 1..kMaxTrajectoryFrames is the caller's bug: std::invalid_argument).
// Errors are std::runtime_error "NAME: field PATH: what" (e.g. "path.json: field
// keyframes[3].t: 2.5 s is beyond the clip (40 frames, last frame at 1.95 s)").
TrajectoryConstraint parseTrajectory(std::string_view json, int frames,
                                     const std::string& nameForErrors);
TrajectoryConstraint readTrajectory(const std::filesystem::path& path, int frames);

// The file text for a constraint (validated first: sizes, finite and bounded values, at least
// one constrained frame; throws std::runtime_error naming `what` and the frame). Parsing the text
// back gives the same constraint, bit for bit.
std::string formatTrajectory(const TrajectoryConstraint& trajectory,
                             TrajectoryLayout layout = TrajectoryLayout::kKeyframes,
                             const std::string& what = "trajectory");
// formatTrajectory written through writeFileAtomically (never a partial file).
void writeTrajectory(const std::filesystem::path& path, const TrajectoryConstraint& trajectory,
                     TrajectoryLayout layout = TrajectoryLayout::kKeyframes);

}  // namespace come
