#pragma once
// Padding masks (bool, true = a real frame / token / word) and the shape checks every forward
// runs on its inputs. Convolutions see padding, so the conv stacks zero padded positions after
// every layer: a clip's outputs then do not depend on how much padding follows it.
#include <torch/torch.h>

#include <string>

namespace come::model {

// (B, T) -> (B, ceil(T / factor)): a coarse position is valid when any frame it covers is.
torch::Tensor downsampleMask(const torch::Tensor& mask, int64_t factor);
// (B, N) -> (B, N * factor).
torch::Tensor upsampleMask(const torch::Tensor& mask, int64_t factor);
// Zeroes padded positions of channel-first activations x (B, C, T) with mask (B, T).
torch::Tensor maskChannelsFirst(const torch::Tensor& x, const torch::Tensor& mask);
// Zeroes padded positions of token-major activations x (B, T, C) with mask (B, T).
torch::Tensor maskTokens(const torch::Tensor& x, const torch::Tensor& mask);
// Mean over valid tokens: x (B, T, C), mask (B, T) -> (B, C). Clips with no valid token give 0.
torch::Tensor maskedMeanTokens(const torch::Tensor& x, const torch::Tensor& mask);
// lengths (B) -> mask (B, maxLength).
torch::Tensor lengthsToMask(const torch::Tensor& lengths, int64_t maxLength);

// Throw std::runtime_error("<what>: expected ...") on a wrong rank, size or dtype.
void checkRank(const torch::Tensor& t, int64_t rank, const std::string& what);
void checkSize(const torch::Tensor& t, int64_t dim, int64_t size, const std::string& what);
void checkMask(const torch::Tensor& mask, int64_t batch, int64_t length, const std::string& what);
void checkFloating(const torch::Tensor& t, const std::string& what);

}  // namespace come::model
