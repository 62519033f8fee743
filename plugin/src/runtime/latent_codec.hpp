#pragma once
// Between real (denormalised) 263-dim features and the standardised latents the diffusion model
// works in: MoCMAE encoder or decoder, the feature Mean/Std and the latent statistics of the
// model's manifest. Tensors on the model's device, float32.
#include <torch/torch.h>

#include "runtime/model_directory.hpp"

namespace come {

// z (B, N, C) standardised, latentMask (B, N), frameMask (B, N * factor) -> real features
// (B, N * factor, 263), zero on padded frames.
torch::Tensor decodeLatents(const LoadedModel& model, const torch::Tensor& z,
                            const torch::Tensor& latentMask, const torch::Tensor& frameMask);

// features (B, T, 263) real, frameMask (B, T) with T a multiple of the latent rate -> the
// standardised latent (B, T / factor, C) the decoder would turn back into them (the encoder's
// mean), zero on padded tokens.
torch::Tensor encodeFeatures(const LoadedModel& model, const torch::Tensor& features,
                             const torch::Tensor& frameMask);

}  // namespace come
