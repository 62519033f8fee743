#include "model/mocmae_decoder.hpp"

#include "model/masks.hpp"
#include "model/mocmae_encoder.hpp"

#include <stdexcept>

namespace come::model {

MoCmaeDecoderImpl::MoCmaeDecoderImpl(const MoCmaeConfig& config) : config_(config) {
    validate(config_);
    const int64_t w = config_.width;
    convIn_ = register_module(
        "conv_in", torch::nn::Conv1d(torch::nn::Conv1dOptions(config_.latentDim, w, 3).padding(1)));
    if (config_.decoderTransformerLayers > 0)
        transformer_ = register_module(
            "transformer",
            TransformerStack(
                TransformerBlockOptions{w, config_.heads, config_.ffMultiplier, config_.dropout},
                config_.decoderTransformerLayers));
    stages_ = register_module("stages", torch::nn::ModuleList());
    up_ = register_module("up", torch::nn::ModuleList());
    for (int64_t s = 0; s < config_.downsampleLayers; ++s) {
        torch::nn::ModuleList blocks;
        // Mirror of the encoder: largest dilation first.
        int64_t dilation = 1;
        for (int64_t b = 1; b < config_.resBlocksPerStage; ++b) dilation *= config_.dilationGrowth;
        for (int64_t b = 0; b < config_.resBlocksPerStage; ++b) {
            blocks->push_back(ResBlock1d(w, dilation, 0.0));
            dilation /= config_.dilationGrowth;
            if (dilation < 1) dilation = 1;
        }
        stages_->push_back(blocks);
        up_->push_back(torch::nn::Conv1d(torch::nn::Conv1dOptions(w, w, 3).padding(1)));
    }
    convMid_ = register_module("conv_mid",
                               torch::nn::Conv1d(torch::nn::Conv1dOptions(w, w, 3).padding(1)));
    convOut_ = register_module(
        "conv_out", torch::nn::Conv1d(torch::nn::Conv1dOptions(w, config_.inputDim, 3).padding(1)));
}

torch::Tensor MoCmaeDecoderImpl::forward(const torch::Tensor& z, const torch::Tensor& latentMask,
                                         const torch::Tensor& frameMask) {
    checkRank(z, 3, "latent");
    checkFloating(z, "latent");
    checkSize(z, 2, config_.latentDim, "latent");
    const int64_t n = z.size(1);
    const int64_t factor = temporalFactor(config_);
    if (n == 0 || n * factor > config_.maxFrames)
        throw std::runtime_error("latent: " + std::to_string(n) + " tokens; expected 1 to " +
                                 std::to_string(config_.maxFrames / factor));
    checkMask(latentMask, z.size(0), n, "latent mask");
    if (frameMask.defined()) checkMask(frameMask, z.size(0), n * factor, "frame mask");

    torch::Tensor mask = latentMask;
    torch::Tensor h = maskChannelsFirst(z.transpose(1, 2), mask);
    h = maskChannelsFirst(torch::relu(convIn_(h)), mask);
    if (transformer_) h = transformer_(h.transpose(1, 2), mask).transpose(1, 2);
    for (int64_t s = 0; s < config_.downsampleLayers; ++s) {
        for (const auto& block : *stages_[s]->as<torch::nn::ModuleListImpl>())
            h = block->as<ResBlock1d>()->forward(h, mask);
        mask = upsampleMask(mask, 2);
        h = h.repeat_interleave(2, 2);  // nearest-neighbour x2
        h = maskChannelsFirst(torch::relu(up_[s]->as<torch::nn::Conv1dImpl>()->forward(h)), mask);
    }
    h = maskChannelsFirst(torch::relu(convMid_(h)), mask);
    const torch::Tensor outMask = frameMask.defined() ? frameMask : mask;
    return maskChannelsFirst(convOut_(h), outMask).transpose(1, 2);
}

}  // namespace come::model
