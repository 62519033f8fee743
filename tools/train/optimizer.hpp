#pragma once
// AdamW for a module's trainable parameters, and gradient clipping by the global norm.
#include <torch/torch.h>

#include <memory>
#include <vector>

#include "tensor/safetensors_torch.hpp"

namespace come::train {

struct AdamWConfig {
    double lr = 1e-4;
    double beta1 = 0.9;
    double beta2 = 0.999;
    double eps = 1e-8;
    double weightDecay = 0.01;
    // Decay biases and normalisation gains (1-D tensors) too; off by default as is usual for
    // transformers, where decaying LayerNorm gains only hurts.
    bool decayVectors = false;

    void validate() const;  // throws std::runtime_error naming the field
};

// The module's parameters that require gradients, in named_parameters order (the order every
// rank and every run agrees on).
NamedTensors trainableParameters(const torch::nn::Module& module);

// AdamW over `params` in two groups: matrices (weight decay) and vectors (no decay unless
// decayVectors). Group membership depends only on the shapes, so a rebuilt optimizer matches.
std::unique_ptr<torch::optim::AdamW> makeAdamW(const NamedTensors& params,
                                               const AdamWConfig& config);

void setLearningRate(torch::optim::Optimizer& optimizer, double lr);

// The L2 norm of all gradients together (parameters without a gradient count as zero). When it
// exceeds `maxNorm` (> 0) every gradient is scaled by maxNorm / (norm + 1e-6). Returns the norm
// before clipping; a non-finite norm is returned without touching the gradients.
double clipGradNorm(const std::vector<torch::Tensor>& params, double maxNorm);

}  // namespace come::train
