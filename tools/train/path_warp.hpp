#pragma once
// Path warping for ControlNet training: a real clip's root is made to turn where it did not
// (an arc, a turn onto a new heading, a weave) by adding a yaw rate to the root's angular
// velocity. The root's step in its own frame is kept, so the path bends with the heading, and
// the pose in the root's frame is kept, so the body turns with it; the joints' local velocities
// take the turn's change exactly. A rotating frame slides a planted foot by its distance from
// the pelvis times the added rate (about 1 cm per frame at the largest rate), so warped clips
// stay near real motion while their paths become ones the data lacks: the arcs, diagonal lines
// and zig-zags users draw.
// Configuration (a ControlNet stage file's "path_warp" field):
//   {"probability": 0.5, "max_rate": 0.8, "max_turn": 1.6}
// max_rate in radians per second (arcs and weaves), max_turn in radians (one turn's angle).
#include <torch/torch.h>

#include <string>

#include <nlohmann/json.hpp>

namespace come::train {

struct PathWarpConfig {
    double probability = 0.0;  // of warping a training clip; 0: off
    double maxRate = 0.8;      // rad/s
    double maxTurn = 1.6;      // rad

    bool enabled() const { return probability > 0.0; }
    nlohmann::json toJson() const;
    // Strict: unknown keys, wrong types and out-of-range values are errors naming `source`.
    static PathWarpConfig fromJson(const nlohmann::json& json, const std::string& source);
};

// The yaw rate (radians per frame at `fps`) to add to each of a clip's `maxFrames` frames, zero
// from `length` on and everywhere when the draw does not warp; every number drawn from `g`.
torch::Tensor drawYawRates(const PathWarpConfig& config, int length, int64_t maxFrames, double fps,
                           torch::Generator& g);

// `features` (B, T, 263, real units) with `yawRates` (B, T) added to the root's turning: frame
// t + 1 faces yawRates[0..t] more than frame t + 1 did (so frame 0 keeps facing +Z), the local
// velocities changed by exactly what the turn changes them by.
torch::Tensor warpRootYaw(const torch::Tensor& features, const torch::Tensor& yawRates);

}  // namespace come::train
