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

// What a block reuses across the denoising steps of one generation.
struct CcditBlockPrepared {
    StackedProjection selfProjection;
    AttentionContext words;  // the words' cross-attention keys and values (ccDIT blocks)
};

class CcditBlockImpl : public torch::nn::Module {
  public:
    explicit CcditBlockImpl(const CcditBlockOptions& options);
    // words (B, W, width) when the block has cross-attention (else ignored).
    CcditBlockPrepared prepare(const torch::Tensor& words);
    // x (B, N, width); modulation (B, chunks, 1, width): the AdaLN rows b1, s1 + 1, g1, (b2,
    // s2 + 1, g2,) b3, s3 + 1, g3 (the ccDIT computes them for all blocks at once); tokenMask over
    // x's tokens; wordMask over the words when the block has cross-attention.
    torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& modulation,
                          const KeyMask& tokenMask, const CcditBlockPrepared& prepared,
                          const KeyMask* wordMask);

    bool hasCrossAttention() const { return options_.crossAttention; }
    int64_t modulationChunks() const { return options_.crossAttention ? 9 : 6; }
    const torch::nn::Linear& adaLn() const { return adaLn_; }

  private:
    CcditBlockOptions options_;
    torch::nn::LayerNorm norm1_{nullptr}, norm2_{nullptr}, norm3_{nullptr};
    Attention selfAttention_{nullptr}, crossAttention_{nullptr};
    Mlp mlp_{nullptr};
    torch::nn::Linear adaLn_{nullptr};
};
TORCH_MODULE(CcditBlock);

// LN(x) * (1 + scale) + shift from (B, 1, width) rows with the 1 already added to the scale.
torch::Tensor modulatePlusOne(const torch::Tensor& normed, const torch::Tensor& shift,
                              const torch::Tensor& scalePlusOne);

}  // namespace come::model
