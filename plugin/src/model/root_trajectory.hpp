#pragma once
// The pelvis path and the joint positions of HumanML3D features as differentiable tensor
// functions: HumanML3D's recover_root_rot_pos (integrate the yaw velocity, rotate each step's
// local XZ velocity into the world, integrate; height from column 3) and recover_from_ric (each
// joint's rotation-invariant position turned by the root's yaw and moved by its XZ). ControlNet
// training penalises the pelvis error of decoded predictions through them, and sampling-time
// constraint guidance every joint's; the CPU references are come::recoverRoot and
// come::jointsFromFeatures (skeleton).
#include <torch/torch.h>

namespace come::model {

// features (B, T, 263) in real (denormalised) units -> pelvis (B, T, 3) in metres, the clip's
// global frame (first frame at the origin, facing +Z).
torch::Tensor rootPositionsFromFeatures(const torch::Tensor& features);

// The root's yaw (B, T) in radians, as rootPositionsFromFeatures integrates it: frame t's step
// is the previous frame's local velocity rotated by -yaw[t] about +Y.
torch::Tensor rootYawFromFeatures(const torch::Tensor& features);

// features (B, T, 263) in real units -> the 22 joints (B, T, 22, 3) in metres, the clip's global
// frame (joint 0 is the pelvis, as rootPositionsFromFeatures gives it).
torch::Tensor jointPositionsFromFeatures(const torch::Tensor& features);

}  // namespace come::model
