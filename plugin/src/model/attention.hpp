#pragma once
// Multi-head attention written with matmul + softmax and an explicit key padding mask (builds on
// LibTorch 1.13 and 2.x alike; no fused kernels). Masked keys get exactly zero weight; a query
// whose keys are all masked (e.g. an empty caption) attends to nothing and outputs zero.
#include <torch/torch.h>

namespace come::model {

// A key padding mask in the form the scores take it, built once and shared by every layer that
// attends to the same keys.
struct KeyMask {
    torch::Tensor bias;    // (B, 1, 1, Nk): 0 for attendable keys, a huge negative value otherwise
    torch::Tensor anyKey;  // (B, 1, 1, 1): 0 for rows without an attendable key; undefined if none
};
// keyMask (B, Nk) bool, true = attendable; dtype: the scores' type.
KeyMask makeKeyMask(const torch::Tensor& keyMask, torch::ScalarType dtype);

// Keys and values split into heads, (B, H, Nk, d) each: a fixed context projected once.
struct AttentionContext {
    torch::Tensor keys, values;
};

// The query, key and value projections stacked into one (3 dim, dim) linear layer.
struct StackedProjection {
    torch::Tensor weight, bias;
};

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

    // Self-attention of x (B, N, dim) with one product for queries, keys and values; `stacked`
    // from stackProjections() (inference: stacked once per generation), else stacked here.
    torch::Tensor attendSelf(const torch::Tensor& x, const KeyMask* mask,
                             const StackedProjection* stacked = nullptr);
    StackedProjection stackProjections() const;
    // Cross-attention of query (B, Nq, dim) to a context projected by projectContext.
    AttentionContext projectContext(const torch::Tensor& context);
    torch::Tensor attend(const torch::Tensor& query, const AttentionContext& context,
                         const KeyMask* mask);

  private:
    torch::Tensor mergeHeads(const torch::Tensor& o, const torch::Tensor& query);

    AttentionOptions options_;
    torch::nn::Linear q_{nullptr}, k_{nullptr}, v_{nullptr}, out_{nullptr};
    torch::nn::Dropout dropout_{nullptr};
};
TORCH_MODULE(Attention);

// The core: q (B, H, Nq, d), k and v (B, H, Nk, d), mask null (all keys attendable).
torch::Tensor scaledDotProductAttention(const torch::Tensor& q, const torch::Tensor& k,
                                        const torch::Tensor& v, const KeyMask* mask,
                                        torch::nn::Dropout& dropout);

}  // namespace come::model
