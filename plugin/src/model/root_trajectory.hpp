#pragma once
// The pelvis path of HumanML3D features as a differentiable tensor function: HumanML3D's
// recover_root_rot_pos (integrate the yaw velocity, rotate each step's local XZ velocity into
// the world, integrate; height from column 3). ControlNet training penalises the pelvis error
// of decoded predictions through it; the CPU reference is come::recoverRoot (skeleton).
#include <torch/torch.h>

namespace come::model {

// features (B, T, 263) in real (denormalised) units -> pelvis (B, T, 3) in metres, the clip's
// global frame (first frame at the origin, facing +Z).
torch::Tensor rootPositionsFromFeatures(const torch::Tensor& features);

// The root's yaw (B, T) in radians, as rootPositionsFromFeatures integrates it: frame t's step
// is the previous frame's local velocity rotated by -yaw[t] about +Y.
torch::Tensor rootYawFromFeatures(const torch::Tensor& features);

}  // namespace come::model
