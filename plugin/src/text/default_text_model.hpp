#pragma once
// The embedded default text encoder's network: word embedding + learned positions, a few pre-LN
// transformer layers (bidirectional attention with a key padding mask, GELU MLP), a final
// LayerNorm, and a sentence vector (masked mean over the real positions, or the <bos> position)
// projected to `sentenceDim`. Parameter names are stable for checkpoints:
//   word_embedding.weight, position_embedding, layers.N.{ln_1,ln_2}.{weight,bias},
//   layers.N.attn.{in_proj_weight,in_proj_bias}, layers.N.attn.out_proj.{weight,bias},
//   layers.N.mlp.{fc1,fc2}.{weight,bias}, ln_final.{weight,bias}, sentence_projection.{weight,bias}
#include <torch/torch.h>

#include <cstdint>
#include <map>
#include <nlohmann/json_fwd.hpp>
#include <string>

namespace come::text {

enum class SentencePooling { MaskedMean, Bos };

struct DefaultTextConfig {
    int64_t vocabSize = 0;  // from the WordVocabulary
    int64_t width = 256;
    int64_t layers = 4;
    int64_t heads = 4;
    int64_t mlpWidth = 1024;
    int64_t maxWords = 48;  // sequence length including <bos>
    int64_t sentenceDim = 256;
    double dropout = 0.1;
    SentencePooling pooling = SentencePooling::MaskedMean;

    void validate() const;  // throws naming the field
    nlohmann::json toJson() const;
    static DefaultTextConfig fromJson(const nlohmann::json& json, const std::string& nameForErrors);
};

struct DefaultTextOutput {
    torch::Tensor words;     // (B, L, width), zero at padded positions
    torch::Tensor sentence;  // (B, sentenceDim)
};

class DefaultTextLayerImpl : public torch::nn::Module {
  public:
    DefaultTextLayerImpl(int64_t width, int64_t heads, int64_t mlpWidth, double dropout);
    // x: (B, L, W); keyMask: (B, 1, 1, L) additive (0 real, -inf padding).
    torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& keyMask);

  private:
    int64_t width_, heads_;
    torch::nn::LayerNorm ln1_{nullptr}, ln2_{nullptr};
    torch::Tensor inProjWeight_, inProjBias_;
    torch::nn::Linear outProj_{nullptr}, fc1_{nullptr}, fc2_{nullptr};
    torch::nn::Dropout dropout_{nullptr};
};
TORCH_MODULE(DefaultTextLayer);

class DefaultTextModelImpl : public torch::nn::Module {
  public:
    explicit DefaultTextModelImpl(const DefaultTextConfig& config);
    // ids: (B, L) int64 with L <= maxWords, position 0 holding <bos>; mask: (B, L) bool, true for
    // real positions (position 0 must be real).
    DefaultTextOutput forward(const torch::Tensor& ids, const torch::Tensor& mask);
    const DefaultTextConfig& config() const { return config_; }

  private:
    DefaultTextConfig config_;
    torch::nn::Embedding wordEmbedding_{nullptr};
    torch::Tensor positionEmbedding_;
    torch::nn::ModuleList layers_;
    torch::nn::LayerNorm lnFinal_{nullptr};
    torch::nn::Linear sentenceProjection_{nullptr};
};
TORCH_MODULE(DefaultTextModel);

// Copies named tensors into the model after checking names and shapes (all or nothing); throws
// naming `source` and the first missing, unexpected or mis-shaped tensor.
void loadDefaultTextState(DefaultTextModel& model,
                          const std::map<std::string, torch::Tensor>& tensors,
                          const std::string& source);

}  // namespace come::text
