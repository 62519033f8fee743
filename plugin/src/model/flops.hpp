#pragma once
// Analytic cost of one forward pass, for the benchmark report: FLOPs counted as 2 x the
// multiply-accumulates of every matrix product and convolution (linear layers, attention scores
// and weighted sums); norms, activations and additions are left out (a few percent).
#include "model/config.hpp"

#include <torch/torch.h>

#include <cstdint>

namespace come::model {

// One clip (batch 1) of `frames` frames (a multiple of the temporal factor).
double mocmaeEncoderFlops(const MoCmaeConfig& config, int64_t frames);
double mocmaeDecoderFlops(const MoCmaeConfig& config, int64_t frames);
// One denoiser evaluation on `tokens` latent tokens with `words` word features (batch 1; CFG
// doubles it).
double ccditFlops(const CcditConfig& config, int64_t tokens, int64_t words);
// The ControlNet branch alone (its trunk, control encoder and zero linears).
double controlNetFlops(const CcditConfig& ccdit, const ControlNetConfig& config, int64_t tokens,
                       int64_t words);

// Trainable parameter count of a module (all parameters, shared ones once).
int64_t parameterCount(const torch::nn::Module& module);

}  // namespace come::model
