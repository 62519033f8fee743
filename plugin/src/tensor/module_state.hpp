#pragma once
// A module's weights as named tensors (parameters and buffers under their registered names),
// and a strict loader: every tensor the module has must be present with the same shape, and no
// tensor may be left over. The first problem is reported with the source and the tensor's name.
#include <torch/torch.h>

#include <map>
#include <string>
#include <vector>

#include "tensor/safetensors_torch.hpp"

namespace come {

// A named container for child modules, so that weights get names such as "attn.q_proj.weight".
struct ModuleGroup : torch::nn::Module {};

NamedTensors moduleState(const torch::nn::Module& module, const std::string& prefix = "");
void loadModuleState(torch::nn::Module& module, const std::map<std::string, torch::Tensor>& tensors,
                     const std::string& source, const std::string& prefix = "");

// Copies (without gradient) each parameter and buffer of `source` into the one of `target` with
// the same name and shape: a network started from another that shares its layers (the
// ControlNet's trunk, a distilled student). Returns the names of `target`'s parameters that
// found none.
std::vector<std::string> copyMatchingState(const torch::nn::Module& source,
                                           torch::nn::Module& target);
// As copyMatchingState, and a parameter of `source` that is smaller than `target`'s in some
// dimensions (same rank) fills its leading block, the rest zeroed: a network whose inputs were
// widened (new input features appended) starts as `source` with the new inputs unheard.
std::vector<std::string> copyWideningState(const torch::nn::Module& source,
                                           torch::nn::Module& target);

}  // namespace come
