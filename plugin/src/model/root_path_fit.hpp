#pragma once
// Root path fit: moves a generated clip's root over the ground so its pelvis passes exactly
// through the constrained frames of a trajectory (x and z), after decoding. The ControlNet
// steers the motion itself (speed, turns, gait) but its pelvis still misses by the drift of
// integrating the decoded per-frame velocities; this closes that gap the way animators warp a
// clip onto a path (motion warping, Witkin & Popovic 1995): a horizontal per-frame offset, exact
// on constrained frames, linear between them (from zero at the first frame), held after the
// last. It is added to the features it moves (the root and joint velocities), so the clip stays
// one consistent motion: the skeleton moves rigidly over the ground; heights (and so floor
// contact), facing, rotations and foot contacts are the motion's own. A trajectory's heights
// only steer the ControlNet: a path drawn at one pelvis height does not flatten a walk's bob.
//
// Frame 0 is at the origin in this representation and stays there.
#include <torch/torch.h>

namespace come::model {

// features (B, T, 263) in real units; frameMask (B, T) bool (each clip a prefix); target
// (B, T, 3) metres in the clip's global frame; constrained (B, T) bool, only valid frames
// count. Returns the fitted features (frames past a clip's length untouched); a clip without
// constrained frames is returned as it was.
torch::Tensor fitRootPath(const torch::Tensor& features, const torch::Tensor& frameMask,
                          const torch::Tensor& target, const torch::Tensor& constrained);

// The per-frame offsets (B, T, 3; Y is zero) the fit adds to the pelvis path, from the path
// before the fit (`pelvis`, as rootPositionsFromFeatures gives it).
torch::Tensor rootPathOffsets(const torch::Tensor& pelvis, const torch::Tensor& frameMask,
                              const torch::Tensor& target, const torch::Tensor& constrained);

}  // namespace come::model
