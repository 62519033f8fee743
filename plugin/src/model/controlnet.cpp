#include "model/controlnet.hpp"
#include "model/parallel_linear.hpp"

#include "model/layers.hpp"
#include "model/masks.hpp"
#include "tensor/module_state.hpp"

#include <stdexcept>

namespace come::model {

ControlEncoderImpl::ControlEncoderImpl(const ControlNetConfig& config, int64_t width)
    : config_(config) {
    const int64_t c = config_.hiddenDim;
    convIn_ = register_module(
        "conv_in",
        torch::nn::Conv1d(torch::nn::Conv1dOptions(config_.controlDim, c, 3).padding(1)));
    down_ = register_module("down", torch::nn::ModuleList());
    for (int64_t i = 0; i < config_.downsampleLayers; ++i)
        down_->push_back(torch::nn::Conv1d(torch::nn::Conv1dOptions(c, c, 4).stride(2).padding(1)));
    proj_ = register_module("proj", torch::nn::Conv1d(torch::nn::Conv1dOptions(c, width, 1)));
}

torch::Tensor ControlEncoderImpl::forward(const torch::Tensor& control,
                                          const torch::Tensor& latentMask) {
    const int64_t factor = int64_t{1} << config_.downsampleLayers;
    checkRank(control, 3, "control signal");
    checkFloating(control, "control signal");
    checkSize(control, 0, latentMask.size(0), "control signal");
    checkSize(control, 1, latentMask.size(1) * factor, "control signal");
    checkSize(control, 2, config_.controlDim, "control signal");
    const int64_t valueDims = config_.controlDim - 1;
    const torch::Tensor constrained =
        (control.select(2, valueDims) > 0.5).to(control.scalar_type());
    // Values count only where the mask says so.
    const torch::Tensor input = torch::cat(
        {control.slice(2, 0, valueDims) * constrained.unsqueeze(2), constrained.unsqueeze(2)}, 2);
    torch::Tensor mask = upsampleMask(latentMask, factor);
    torch::Tensor h = maskChannelsFirst(input.transpose(1, 2), mask);
    h = maskChannelsFirst(torch::silu(convIn_(h)), mask);
    for (int64_t i = 0; i < config_.downsampleLayers; ++i) {
        mask = downsampleMask(mask, 2);
        h = maskChannelsFirst(torch::silu(down_[i]->as<torch::nn::Conv1dImpl>()->forward(h)), mask);
    }
    return maskChannelsFirst(proj_(h), mask).transpose(1, 2);
}

ControlNetImpl::ControlNetImpl(const CcditConfig& ccditConfig, const ControlNetConfig& config)
    : ccditConfig_(ccditConfig), config_(config) {
    validate(ccditConfig_);
    validate(config_);
    trunk_ = register_module("trunk", Ccdit(ccditConfig_, false));
    encoder_ = register_module("control_encoder", ControlEncoder(config_, ccditConfig_.width));
    zeroLinears_ = register_module("zero_linears", torch::nn::ModuleList());
    for (int64_t i = 0; i < ccditConfig_.depth; ++i) {
        torch::nn::Linear linear(ccditConfig_.width, ccditConfig_.width);
        zeroParameters(*linear);
        zeroLinears_->push_back(linear);
    }
}

void ControlNetImpl::copyFrom(Ccdit source) {
    const std::vector<std::string> missing = copyMatchingState(*source, *trunk_);
    if (!missing.empty())
        throw std::runtime_error("ControlNet: the ccDIT has no parameter " + missing.front() +
                                 " of the trunk's shape (different configuration?)");
}

ControlNetPrepared ControlNetImpl::prepare(const torch::Tensor& sentence,
                                           const torch::Tensor& words,
                                           const torch::Tensor& wordMask,
                                           const torch::Tensor& latentMask,
                                           const torch::Tensor& control, double scale) {
    ControlNetPrepared p;
    p.trunk = trunk_->prepare(sentence, words, wordMask, latentMask);
    p.controlTokens = encoder_(control, latentMask);
    p.scale = scale;
    return p;
}

void ControlNetImpl::precomputeTimesteps(ControlNetPrepared& prepared,
                                         const std::vector<double>& timesteps) {
    trunk_->precomputeTimesteps(prepared.trunk, timesteps);
}

ControlResiduals ControlNetImpl::forward(const ControlNetPrepared& prepared, const torch::Tensor& x,
                                         const torch::Tensor& t) {
    trunk_->checkLatents(prepared.trunk, x, t);
    const torch::Tensor tokens = trunk_->embedTokens(x) + prepared.controlTokens;
    std::vector<torch::Tensor> outputs;
    trunk_->runBlocks(tokens, trunk_->modulation(prepared.trunk, t), prepared.trunk, nullptr,
                      &outputs);
    ControlResiduals residuals;
    residuals.blocks.reserve(outputs.size());
    for (size_t i = 0; i < outputs.size(); ++i) {
        const auto* zero = zeroLinears_[i]->as<torch::nn::LinearImpl>();
        torch::Tensor r = linear(outputs[i], zero->weight, zero->bias);
        residuals.blocks.push_back(maskTokens(r, prepared.trunk.latentMask) * prepared.scale);
    }
    return residuals;
}

ControlResiduals ControlNetImpl::forward(const torch::Tensor& x, const torch::Tensor& t,
                                         const torch::Tensor& sentence, const torch::Tensor& words,
                                         const torch::Tensor& wordMask,
                                         const torch::Tensor& latentMask,
                                         const torch::Tensor& control, double scale) {
    return forward(prepare(sentence, words, wordMask, latentMask, control, scale), x, t);
}

ControlNet makeControlNet(Ccdit ccdit, const ControlNetConfig& config) {
    ControlNet net(ccdit->config(), config);
    net->copyFrom(ccdit);
    // Follow the source's device and dtype.
    const torch::Tensor reference = ccdit->parameters().front();
    net->to(reference.device(), reference.scalar_type());
    return net;
}

torch::Tensor makeControlSignal(const torch::Tensor& pelvis, const torch::Tensor& constrained) {
    checkRank(pelvis, 3, "pelvis trajectory");
    checkSize(pelvis, 2, 3, "pelvis trajectory");
    checkMask(constrained, pelvis.size(0), pelvis.size(1), "constrained-frame mask");
    const torch::Tensor m = constrained.to(pelvis.scalar_type()).unsqueeze(2);
    return torch::cat({pelvis * m, m}, 2);
}

}  // namespace come::model
