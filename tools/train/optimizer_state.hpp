#pragma once
// AdamW's per-parameter state (exp_avg, exp_avg_sq, max_exp_avg_sq, step) as named tensors and
// plain numbers, so that checkpoints hold it in safetensors + JSON instead of LibTorch's own
// archive format. Works with LibTorch 1.13 (state keyed by the TensorImpl address as a string)
// and 2.x (keyed by the TensorImpl pointer itself).
#include <torch/torch.h>

#include <map>
#include <string>

#include "tensor/safetensors_torch.hpp"

namespace come::train {

struct AdamWState {
    // "exp_avg.<param>", "exp_avg_sq.<param>" and, with amsgrad, "max_exp_avg_sq.<param>".
    NamedTensors tensors;
    // The update count of each parameter that has state (parameters never updated have none).
    std::map<std::string, int64_t> steps;
};

// The state of `optimizer` for the named parameters (which must be the ones it optimises).
AdamWState exportAdamWState(const torch::optim::AdamW& optimizer, const NamedTensors& params);

// Replaces the optimizer's state with `state`. Every tensor is checked against its parameter's
// shape; unknown or missing entries are errors naming `source` (the checkpoint) and the parameter.
void importAdamWState(torch::optim::AdamW& optimizer, const NamedTensors& params,
                      const std::map<std::string, torch::Tensor>& tensors,
                      const std::map<std::string, int64_t>& steps, const std::string& source);

}  // namespace come::train
