#include "model/mocmae_encoder.hpp"

#include "model/masks.hpp"

#include <stdexcept>

namespace come::model {

int64_t temporalFactor(const MoCmaeConfig& config) {
    return int64_t{1} << config.downsampleLayers;
}

void checkMotionInput(const MoCmaeConfig& config, const torch::Tensor& x,
                      const torch::Tensor& frameMask) {
    checkRank(x, 3, "motion features");
    checkFloating(x, "motion features");
    checkSize(x, 2, config.inputDim, "motion features");
    const int64_t t = x.size(1);
    if (t == 0 || t % temporalFactor(config) != 0 || t > config.maxFrames)
        throw std::runtime_error(
            "motion features: " + std::to_string(t) + " frames; expected a positive multiple of " +
            std::to_string(temporalFactor(config)) + " up to " + std::to_string(config.maxFrames));
    checkMask(frameMask, x.size(0), t, "frame mask");
}

MoCmaeEncoderImpl::MoCmaeEncoderImpl(const MoCmaeConfig& config) : config_(config) {
    validate(config_);
    const int64_t w = config_.width;
    convIn_ = register_module(
        "conv_in", torch::nn::Conv1d(torch::nn::Conv1dOptions(config_.inputDim, w, 3).padding(1)));
    down_ = register_module("down", torch::nn::ModuleList());
    stages_ = register_module("stages", torch::nn::ModuleList());
    for (int64_t s = 0; s < config_.downsampleLayers; ++s) {
        // Kernel 4, stride 2, padding 1: exactly T/2 outputs, each seeing frames 2j-1 .. 2j+2.
        down_->push_back(torch::nn::Conv1d(torch::nn::Conv1dOptions(w, w, 4).stride(2).padding(1)));
        torch::nn::ModuleList blocks;
        int64_t dilation = 1;
        for (int64_t b = 0; b < config_.resBlocksPerStage; ++b) {
            blocks->push_back(ResBlock1d(w, dilation, 0.0));
            dilation *= config_.dilationGrowth;
        }
        stages_->push_back(blocks);
    }
    if (config_.encoderTransformerLayers > 0)
        transformer_ = register_module(
            "transformer",
            TransformerStack(
                TransformerBlockOptions{w, config_.heads, config_.ffMultiplier, config_.dropout},
                config_.encoderTransformerLayers));
    const int64_t outDim = config_.variational ? 2 * config_.latentDim : config_.latentDim;
    projection_ = register_module("proj", torch::nn::Linear(w, outDim));
}

MoCmaeEncoding MoCmaeEncoderImpl::forward(const torch::Tensor& x, const torch::Tensor& frameMask) {
    checkMotionInput(config_, x, frameMask);
    torch::Tensor mask = frameMask;
    torch::Tensor h = maskChannelsFirst(x.transpose(1, 2), mask);  // (B, D, T)
    h = maskChannelsFirst(torch::relu(convIn_(h)), mask);
    for (int64_t s = 0; s < config_.downsampleLayers; ++s) {
        mask = downsampleMask(mask, 2);
        h = maskChannelsFirst(torch::relu(down_[s]->as<torch::nn::Conv1dImpl>()->forward(h)), mask);
        for (const auto& block : *stages_[s]->as<torch::nn::ModuleListImpl>())
            h = block->as<ResBlock1d>()->forward(h, mask);
    }
    h = h.transpose(1, 2);  // (B, N, width)
    if (transformer_) h = transformer_(h, mask);
    const torch::Tensor out = maskTokens(projection_(h), mask);
    MoCmaeEncoding result;
    result.latentMask = mask;
    if (config_.variational) {
        auto parts = out.chunk(2, 2);
        result.mean = parts[0];
        // Bounded log-variance: exp() stays finite in any precision early in training.
        result.logVariance = maskTokens(parts[1].clamp(-30.0, 20.0), mask);
    } else {
        result.mean = out;
    }
    return result;
}

}  // namespace come::model
