#pragma once
// Compact weight storage: a float matrix kept as int8 with one float32 scale per row (its
// absolute maximum / 127), stored as NAME (I8) and NAME + kRowScaleSuffix (F32, one per row).
// Used for the shipped model's ControlNet, whose weights would not otherwise fit the size budget;
// loaders call dequantizeRows, which widens every such pair back to float32 and leaves all other
// tensors alone. Relative error per weight is at most 1/254 of its row's largest magnitude.
#include <map>
#include <string>

#include "tensor/safetensors_torch.hpp"

namespace come {

inline constexpr const char* kRowScaleSuffix = ".__row_scale";

// Float tensors of rank >= 2 and at least `minElements` values become int8 + scales; other
// float tensors are converted to float16; everything else is kept.
NamedTensors quantizeRows(const NamedTensors& tensors, int64_t minElements = 4096);

// Inverse of quantizeRows (float32 out). Throws std::runtime_error naming `source` and the
// tensor when a scale has no int8 partner, the shapes disagree, or a scale is not finite.
std::map<std::string, torch::Tensor> dequantizeRows(std::map<std::string, torch::Tensor> tensors,
                                                    const std::string& source);

}  // namespace come
