#pragma once
// Classifier-free guidance (Ho & Salimans 2022) with one batched forward per step: the model sees
// cat([x, x]) and cat([t, t]); rows [0, B) must be conditioned, rows [B, 2B) unconditioned (the
// batched model pairs them with cat([cond, uncond])). Result: v_u + scale * (v_c - v_u).
#include <torch/torch.h>

#include <functional>

#include "diffusion/sampler.hpp"

namespace come::diffusion {

using BatchedModel =
    std::function<torch::Tensor(const torch::Tensor& x2B, const torch::Tensor& t2B)>;

Denoiser guided(BatchedModel model, double scale);

// The guidance combination alone, for callers that batch differently.
torch::Tensor combineGuidance(const torch::Tensor& conditional, const torch::Tensor& unconditional,
                              double scale);

}  // namespace come::diffusion
