#pragma once
// The T2M-style evaluator (Guo et al. 2022) as this project builds it: a caption encoder (word
// and part-of-speech embeddings -> bidirectional GRU) and a motion encoder (a convolutional
// movement encoder over normalised 263-dim features, 4x temporal downsampling, then a
// bidirectional GRU), both ending in a linear map to a shared space whose outputs are
// L2-normalised. Trained contrastively; used only to measure generated motions, so it shares no
// module or code with the generator.
#include <torch/torch.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace come::eval {

struct EvaluatorConfig {
    int64_t wordVocab = 0, posVocab = 0;  // from the caption vocabulary
    int64_t wordDim = 128, posDim = 16;
    int64_t textHidden = 128;
    int64_t movementDim = 256;  // channels of the convolutional movement encoder
    int64_t motionHidden = 256;
    int64_t embedDim = 256;
    double temperature = 0.1;  // InfoNCE temperature on cosine similarity
    nlohmann::json toJson() const;
    static EvaluatorConfig fromJson(const nlohmann::json& j, const std::string& source);
};

inline constexpr int64_t kEvaluatorUnit = 4;  // frames per motion-encoder step

// A padded batch of tokenised captions.
struct CaptionBatch {
    torch::Tensor words, pos;  // (B, L) int64, padded with 0
    torch::Tensor lengths;     // (B,) int64 on the CPU
};
// A padded batch of normalised motions; lengths are multiples of kEvaluatorUnit.
struct MotionBatch {
    torch::Tensor features;  // (B, T, 263) float32, zero past each length
    torch::Tensor lengths;   // (B,) int64 on the CPU
};

class CaptionEncoderImpl : public torch::nn::Module {
  public:
    explicit CaptionEncoderImpl(const EvaluatorConfig& config);
    torch::Tensor forward(const CaptionBatch& batch);  // (B, embedDim), unit length

  private:
    torch::nn::Embedding words_{nullptr}, pos_{nullptr};
    torch::nn::GRU gru_{nullptr};
    torch::nn::Linear out_{nullptr};
};
TORCH_MODULE(CaptionEncoder);

class MotionEncoderImpl : public torch::nn::Module {
  public:
    explicit MotionEncoderImpl(const EvaluatorConfig& config);
    torch::Tensor forward(const MotionBatch& batch);  // (B, embedDim), unit length

  private:
    torch::nn::Conv1d conv1_{nullptr}, conv2_{nullptr};
    torch::nn::GRU gru_{nullptr};
    torch::nn::Linear out_{nullptr};
};
TORCH_MODULE(MotionEncoder);

class EvaluatorImpl : public torch::nn::Module {
  public:
    explicit EvaluatorImpl(const EvaluatorConfig& config);
    const EvaluatorConfig& config() const { return config_; }
    CaptionEncoder text{nullptr};
    MotionEncoder motion{nullptr};

    // Symmetric InfoNCE over the batch; pairs whose captions are identical (`sameCaption`
    // (B, B) bool, true on the diagonal) are not used as negatives.
    torch::Tensor contrastiveLoss(const torch::Tensor& motionEmb, const torch::Tensor& textEmb,
                                  const torch::Tensor& sameCaption) const;

  private:
    EvaluatorConfig config_;
};
TORCH_MODULE(Evaluator);

}  // namespace come::eval
