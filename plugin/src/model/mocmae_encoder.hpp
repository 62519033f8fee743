#pragma once
// MoCMAE encoder (asymmetric, the heavy half): Conv1D in + ReLU, then per stage a strided Conv1D
// (temporal x1/2) and dilated ResBlocks, then Transformer blocks over the T/4 tokens with the
// key padding mask, then a linear projection to the latent channels C (2C: mean and log-variance
// for the MoCMVAE variant). Padded frames are zeroed after every convolution.
#include "model/config.hpp"
#include "model/layers.hpp"
#include "model/transformer_block.hpp"

namespace come::model {

struct MoCmaeEncoding {
    torch::Tensor mean;         // (B, N, C), N = T / 2^downsampleLayers; padded tokens are 0
    torch::Tensor logVariance;  // (B, N, C) for the variational variant, else undefined
    torch::Tensor latentMask;   // (B, N) bool
};

class MoCmaeEncoderImpl : public torch::nn::Module {
  public:
    explicit MoCmaeEncoderImpl(const MoCmaeConfig& config);
    // x (B, T, inputDim) normalised features, frameMask (B, T) bool; T a multiple of 2^layers.
    MoCmaeEncoding forward(const torch::Tensor& x, const torch::Tensor& frameMask);

    const MoCmaeConfig& config() const { return config_; }

  private:
    MoCmaeConfig config_;
    torch::nn::Conv1d convIn_{nullptr};
    torch::nn::ModuleList down_{nullptr};    // strided convs, one per stage
    torch::nn::ModuleList stages_{nullptr};  // ModuleList of ResBlock1d per stage
    TransformerStack transformer_{nullptr};
    torch::nn::Linear projection_{nullptr};
};
TORCH_MODULE(MoCmaeEncoder);

// Frames per latent token: 2^downsampleLayers.
int64_t temporalFactor(const MoCmaeConfig& config);
// Validates x (B, T, inputDim) and frameMask (B, T) for the MoCMAE (names the failing input).
void checkMotionInput(const MoCmaeConfig& config, const torch::Tensor& x,
                      const torch::Tensor& frameMask);

}  // namespace come::model
