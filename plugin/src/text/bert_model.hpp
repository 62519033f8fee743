#pragma once
// The BERT encoder (Hugging Face transformers' BertModel without its pooler) as torch::nn modules:
// word + position + token-type embeddings and LayerNorm, then post-LN layers of multi-head
// self-attention with an additive key mask and an exact (erf) GELU MLP. Module names equal the
// Hugging Face parameter names ("embeddings.word_embeddings.weight",
// "encoder.layer.N.attention.self.query.weight", ...), so a BertModel safetensors file loads by
// name.
#include <torch/torch.h>

#include <cstdint>
#include <filesystem>
#include <string>

#include "tensor/module_state.hpp"

namespace come::text {

struct BertConfig {
    int64_t vocabSize = 30522;
    int64_t hidden = 384;
    int64_t layers = 6;
    int64_t heads = 12;
    int64_t intermediate = 1536;
    int64_t maxPositions = 512;
    int64_t typeVocabSize = 2;
    double layerNormEps = 1e-12;

    // Hugging Face config.json of a BertModel; only absolute positions and the exact "gelu" are
    // accepted. Throws naming the file and the field.
    static BertConfig fromFile(const std::filesystem::path& configJson);
    // Validates ranges and that heads divide hidden; throws naming the field.
    void validate() const;
};

class BertLayerImpl : public torch::nn::Module {
  public:
    explicit BertLayerImpl(const BertConfig& config);
    // x: (B, L, hidden); keyBias: (B, 1, 1, L), 0 for real tokens and a large negative number
    // for padding.
    torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& keyBias);

  private:
    int64_t heads_;
    torch::nn::Linear query_{nullptr}, key_{nullptr}, value_{nullptr}, attentionDense_{nullptr},
        intermediateDense_{nullptr}, outputDense_{nullptr};
    torch::nn::LayerNorm attentionNorm_{nullptr}, outputNorm_{nullptr};
};
TORCH_MODULE(BertLayer);

class BertModelImpl : public torch::nn::Module {
  public:
    explicit BertModelImpl(const BertConfig& config);
    // ids: (B, L) int64 with L <= maxPositions; mask: (B, L) bool, true = real token. Returns
    // the last layer's token states (B, L, hidden); rows of padding hold values that mean
    // nothing. Token type 0 everywhere (one sentence).
    torch::Tensor forward(const torch::Tensor& ids, const torch::Tensor& mask);
    const BertConfig& config() const { return config_; }

  private:
    BertConfig config_;
    torch::nn::Embedding wordEmbeddings_{nullptr}, positionEmbeddings_{nullptr},
        tokenTypeEmbeddings_{nullptr};
    torch::nn::LayerNorm embeddingNorm_{nullptr};
    torch::nn::ModuleList layers_;
};
TORCH_MODULE(BertModel);

// Loads a Hugging Face BertModel safetensors file: every parameter present with its exact shape
// and nothing else, except the unused pooler ("pooler.dense.*", shape-checked) and the
// "embeddings.position_ids" buffer (checked to be 0..maxPositions-1). Throws naming the file and
// the first offending tensor (load into a fresh model: a failure can leave it half-loaded).
void loadBertWeights(BertModel& model, const std::filesystem::path& safetensors);

}  // namespace come::text
