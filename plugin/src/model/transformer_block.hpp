#pragma once
// Pre-LayerNorm Transformer encoder block (self-attention + GELU MLP) over padded token
// sequences, used by MoCMAE's encoder (and the symmetric MoCMAE* decoder).
#include "model/attention.hpp"
#include "model/layers.hpp"

namespace come::model {

struct TransformerBlockOptions {
    int64_t width = 0;
    int64_t heads = 1;
    int64_t ffMultiplier = 4;
    double dropout = 0.0;
};

class TransformerBlockImpl : public torch::nn::Module {
  public:
    explicit TransformerBlockImpl(const TransformerBlockOptions& options);
    // x (B, N, width), mask (B, N) true = valid token (padded tokens are never attended to).
    torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& mask);

  private:
    torch::nn::LayerNorm norm1_{nullptr}, norm2_{nullptr};
    Attention attention_{nullptr};
    Mlp mlp_{nullptr};
    torch::nn::Dropout dropout_{nullptr};
};
TORCH_MODULE(TransformerBlock);

// A stack of blocks with sinusoidal positions added first and a final LayerNorm.
class TransformerStackImpl : public torch::nn::Module {
  public:
    TransformerStackImpl(const TransformerBlockOptions& options, int64_t layers);
    torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& mask);

  private:
    int64_t width_;
    torch::nn::ModuleList blocks_{nullptr};
    torch::nn::LayerNorm norm_{nullptr};
};
TORCH_MODULE(TransformerStack);

}  // namespace come::model
