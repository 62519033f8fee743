#pragma once
// The text tower of OpenAI's CLIP (model.CLIP.encode_text): token + positional embedding, pre-LN
// residual blocks with causal multi-head attention and a QuickGELU MLP, ln_final, and the
// projection of the end-of-text feature. Parameter names equal OpenAI's state_dict names, so an
// OpenAI checkpoint loads by name. Attention is written with matmul + softmax (LibTorch 1.13 and
// 2.x alike).
#include <torch/torch.h>

#include <cstdint>
#include <string>

namespace come::text {

struct ClipTextConfig {
    int64_t width = 512;
    int64_t layers = 12;
    int64_t heads = 8;
    int64_t contextLength = 77;
    int64_t vocabSize = 49408;
    int64_t embedDim = 512;  // text_projection output
    double layerNormEps = 1e-5;

    static ClipTextConfig vitB32() { return {}; }
    // Validates ranges and that heads divide width; throws naming the field.
    void validate() const;
    int64_t mlpWidth() const { return 4 * width; }
};

struct ClipTextOutput {
    torch::Tensor features;  // (B, L, width): ln_final output for every position
    torch::Tensor eotIndex;  // (B,) int64: argmax of the tokens (first end-of-text)
    torch::Tensor sentence;  // (B, embedDim): features[eotIndex] @ text_projection
};

class ClipResidualBlockImpl : public torch::nn::Module {
  public:
    ClipResidualBlockImpl(int64_t width, int64_t heads, double eps);
    torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& causalMask);

  private:
    int64_t width_, heads_;
    torch::nn::LayerNorm ln1_{nullptr}, ln2_{nullptr};
    torch::Tensor inProjWeight_, inProjBias_;
    torch::nn::Linear outProj_{nullptr}, fc_{nullptr}, proj_{nullptr};
};
TORCH_MODULE(ClipResidualBlock);

class ClipTextTransformerImpl : public torch::nn::Module {
  public:
    explicit ClipTextTransformerImpl(const ClipTextConfig& config);
    // tokens: (B, L) integer ids with L <= contextLength, each row holding its end-of-text token
    // (the row maximum, as clip.tokenize produces).
    ClipTextOutput forward(const torch::Tensor& tokens);
    const ClipTextConfig& config() const { return config_; }

  private:
    ClipTextConfig config_;
    torch::nn::Embedding tokenEmbedding_{nullptr};
    torch::Tensor positionalEmbedding_, textProjection_;
    torch::nn::ModuleList blocks_;
    torch::nn::LayerNorm lnFinal_{nullptr};
};
TORCH_MODULE(ClipTextTransformer);

}  // namespace come::text
