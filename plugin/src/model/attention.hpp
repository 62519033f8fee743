#pragma once
// Multi-head attention written with matmul + softmax and an explicit key padding mask (builds on
// LibTorch 1.13 and 2.x alike; no fused kernels). Masked keys get exactly zero weight; a query
// whose keys are all masked (e.g. an empty caption) attends to nothing and outputs zero.
#include <torch/torch.h>

namespace come::model {

struct AttentionOptions {
    int64_t dim = 0;    // query width, also the output width
    int64_t kvDim = 0;  // key / value input width (0: same as dim)
    int64_t heads = 1;
    double dropout = 0.0;  // on the attention weights
};

class AttentionImpl : public torch::nn::Module {
  public:
    explicit AttentionImpl(const AttentionOptions& options);
    // query (B, Nq, dim), context (B, Nk, kvDim), keyMask (B, Nk) bool true = attendable, or
    // undefined (all keys valid). Returns (B, Nq, dim).
    torch::Tensor forward(const torch::Tensor& query, const torch::Tensor& context,
                          const torch::Tensor& keyMask = {});

  private:
    AttentionOptions options_;
    torch::nn::Linear q_{nullptr}, k_{nullptr}, v_{nullptr}, out_{nullptr};
    torch::nn::Dropout dropout_{nullptr};
};
TORCH_MODULE(Attention);

// The core: q (B, H, Nq, d), k and v (B, H, Nk, d), keyMask (B, Nk) or undefined.
torch::Tensor scaledDotProductAttention(const torch::Tensor& q, const torch::Tensor& k,
                                        const torch::Tensor& v, const torch::Tensor& keyMask,
                                        torch::nn::Dropout& dropout);

}  // namespace come::model
