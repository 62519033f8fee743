#include "model/layers.hpp"
#include "model/parallel_linear.hpp"

#include "model/masks.hpp"

#include <cmath>
#include <stdexcept>

namespace come::model {

torch::Tensor sinusoidalEmbedding(const torch::Tensor& positions, int64_t dim, double maxPeriod) {
    if (dim % 2 != 0) throw std::runtime_error("sinusoidalEmbedding: dim must be even");
    const int64_t half = dim / 2;
    const auto options = torch::TensorOptions().dtype(torch::kFloat).device(positions.device());
    const torch::Tensor freqs = torch::exp(torch::arange(half, options) *
                                           (-std::log(maxPeriod) / static_cast<double>(half)));
    const torch::Tensor args = positions.to(torch::kFloat).unsqueeze(1) * freqs.unsqueeze(0);
    return torch::cat({torch::cos(args), torch::sin(args)}, 1);
}

torch::Tensor geluTanh(const torch::Tensor& x) {
    // Under autograd, LibTorch's kernel and its fused backward (the composite's five-op
    // backward measured slower in training).
    if (!x.is_cpu() || x.scalar_type() != torch::kFloat ||
        (torch::GradMode::is_enabled() && x.requires_grad()))
        return torch::gelu(x, "tanh");
    const double k = 2.0 * std::sqrt(2.0 / M_PI);
    return x.square().mul_(k * 0.044715).add_(k).mul_(x).sigmoid_().mul_(x);
}

MlpImpl::MlpImpl(const MlpOptions& options) : options_(options) {
    fc1_ = register_module("fc1", torch::nn::Linear(options.inDim, options.hiddenDim));
    fc2_ = register_module("fc2", torch::nn::Linear(options.hiddenDim, options.outDim));
    dropout_ = register_module("dropout", torch::nn::Dropout(options.dropout));
}

torch::Tensor MlpImpl::forward(const torch::Tensor& x) {
    torch::Tensor h = linear(fc1_, x);
    h = options_.gelu ? geluTanh(h) : torch::silu(h);
    return linear(fc2_, dropout_(h));
}

TimestepEmbedderImpl::TimestepEmbedderImpl(int64_t frequencyDim, int64_t width)
    : frequencyDim_(frequencyDim) {
    mlp_ = register_module("mlp", Mlp(MlpOptions{frequencyDim, width, width, false, 0.0}));
}

torch::Tensor TimestepEmbedderImpl::forward(const torch::Tensor& t) {
    const torch::Tensor weight = mlp_->parameters().front();
    return mlp_(sinusoidalEmbedding(t, frequencyDim_).to(weight.scalar_type()));
}

void TimestepEmbedderImpl::zeroOutput() {
    zeroParameters(*mlp_->output());
}

ResBlock1dImpl::ResBlock1dImpl(int64_t channels, int64_t dilation, double dropout) {
    conv1_ = register_module(
        "conv1",
        torch::nn::Conv1d(
            torch::nn::Conv1dOptions(channels, channels, 3).padding(dilation).dilation(dilation)));
    conv2_ = register_module("conv2",
                             torch::nn::Conv1d(torch::nn::Conv1dOptions(channels, channels, 1)));
    dropout_ = register_module("dropout", torch::nn::Dropout(dropout));
}

torch::Tensor ResBlock1dImpl::forward(const torch::Tensor& x, const torch::Tensor& mask) {
    torch::Tensor h = maskChannelsFirst(conv1_(torch::relu(x)), mask);
    h = conv2_(dropout_(torch::relu(h)));
    return maskChannelsFirst(x + h, mask);
}

void zeroParameters(torch::nn::Module& module) {
    torch::NoGradGuard noGrad;
    for (auto& p : module.parameters()) p.zero_();
}

}  // namespace come::model
