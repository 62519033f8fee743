#pragma once
// Feature clips to and from LibTorch tensors of HumanML3D features (..., T, 263).
#include <torch/torch.h>

#include <cstdint>

#include "come/skeleton/humanml3d.hpp"

namespace come {

// The first `frames` frames of row `row` of a (B, T, 263) tensor on any device and of any
// floating type, copied into a clip (float32, CPU).
FeatureClip featureClipOf(const torch::Tensor& features, int64_t row, int frames);
// A clip as a (1, T, 263) float32 CPU tensor (a copy).
torch::Tensor featureTensorOf(const FeatureClip& clip);

}  // namespace come
