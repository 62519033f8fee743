#pragma once
// MoCMAE decoder (the light half, convolution only): Conv1D in + ReLU, then per stage dilated
// ResBlocks, nearest-neighbour upsampling x2 and a Conv1D, then Conv1D + ReLU + Conv1D out to the
// feature size. decoderTransformerLayers > 0 inserts Transformer blocks at the latent rate (the
// paper's symmetric MoCMAE* variant). Padded positions are zeroed after every convolution.
#include "model/config.hpp"
#include "model/layers.hpp"
#include "model/transformer_block.hpp"

namespace come::model {

class MoCmaeDecoderImpl : public torch::nn::Module {
  public:
    explicit MoCmaeDecoderImpl(const MoCmaeConfig& config);
    // z (B, N, C), latentMask (B, N); frameMask (B, N * factor) or undefined (frames of valid
    // tokens). Returns features (B, N * factor, inputDim), zero on padded frames.
    torch::Tensor forward(const torch::Tensor& z, const torch::Tensor& latentMask,
                          const torch::Tensor& frameMask = {});

    const MoCmaeConfig& config() const { return config_; }

  private:
    MoCmaeConfig config_;
    torch::nn::Conv1d convIn_{nullptr}, convMid_{nullptr}, convOut_{nullptr};
    TransformerStack transformer_{nullptr};
    torch::nn::ModuleList stages_{nullptr};  // ResBlock1d lists, one per stage
    torch::nn::ModuleList up_{nullptr};      // conv after each upsampling
};
TORCH_MODULE(MoCmaeDecoder);

}  // namespace come::model
