#pragma once
// One ccDIT block (paper Sec. 4.2): AdaLN-Zero conditioning (DiT) on the global condition
// (timestep + sentence), self-attention over the latent tokens, cross-attention from the latent
// tokens to the word features, GELU MLP:
//   x += g1 * SelfAttn(LN(x) * (1 + s1) + b1)
//   x += g2 * CrossAttn(LN(x) * (1 + s2) + b2, words)      (ccDIT blocks only)
//   x += g3 * MLP(LN(x) * (1 + s3) + b3)
// (b, s, g) regressed from SiLU(c) by one linear layer initialised to zero, so every block starts
// as the identity. Without cross-attention the same block is DiT's adaLN-Zero block.
#include "model/attention.hpp"
#include "model/layers.hpp"

namespace come::model {

struct CcditBlockOptions {
    int64_t width = 0;
    int64_t heads = 1;
    int64_t mlpMultiplier = 4;
    double dropout = 0.0;
    bool crossAttention = true;
};

class CcditBlockImpl : public torch::nn::Module {
  public:
    explicit CcditBlockImpl(const CcditBlockOptions& options);
    // x (B, N, width); condition (B, width); tokenMask (B, N); words (B, W, width) and wordMask
    // (B, W) when the block has cross-attention (else ignored).
    torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& condition,
                          const torch::Tensor& tokenMask, const torch::Tensor& words = {},
                          const torch::Tensor& wordMask = {});

    bool hasCrossAttention() const { return options_.crossAttention; }

  private:
    CcditBlockOptions options_;
    torch::nn::LayerNorm norm1_{nullptr}, norm2_{nullptr}, norm3_{nullptr};
    Attention selfAttention_{nullptr}, crossAttention_{nullptr};
    Mlp mlp_{nullptr};
    torch::nn::Linear adaLn_{nullptr};
};
TORCH_MODULE(CcditBlock);

// LN(x) * (1 + scale) + shift with per-sample (B, width) shift and scale.
torch::Tensor modulate(const torch::Tensor& normed, const torch::Tensor& shift,
                       const torch::Tensor& scale);

}  // namespace come::model
