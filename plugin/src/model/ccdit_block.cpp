#include "model/ccdit_block.hpp"

#include "model/masks.hpp"

#include <stdexcept>

namespace come::model {
namespace {

torch::nn::LayerNorm plainLayerNorm(int64_t width) {
    // No affine parameters: AdaLN supplies scale and shift.
    return torch::nn::LayerNorm(
        torch::nn::LayerNormOptions({width}).elementwise_affine(false).eps(1e-6));
}

}  // namespace

torch::Tensor modulate(const torch::Tensor& normed, const torch::Tensor& shift,
                       const torch::Tensor& scale) {
    return normed * (1 + scale.unsqueeze(1)) + shift.unsqueeze(1);
}

CcditBlockImpl::CcditBlockImpl(const CcditBlockOptions& o) : options_(o) {
    norm1_ = register_module("norm1", plainLayerNorm(o.width));
    selfAttention_ =
        register_module("self_attn", Attention(AttentionOptions{o.width, 0, o.heads, o.dropout}));
    if (o.crossAttention) {
        norm2_ = register_module("norm2", plainLayerNorm(o.width));
        crossAttention_ = register_module(
            "cross_attn", Attention(AttentionOptions{o.width, 0, o.heads, o.dropout}));
    }
    norm3_ = register_module("norm3", plainLayerNorm(o.width));
    mlp_ = register_module(
        "mlp", Mlp(MlpOptions{o.width, o.width * o.mlpMultiplier, o.width, true, o.dropout}));
    const int64_t chunks = o.crossAttention ? 9 : 6;
    adaLn_ = register_module("adaln", torch::nn::Linear(o.width, chunks * o.width));
    zeroParameters(*adaLn_);
}

torch::Tensor CcditBlockImpl::forward(const torch::Tensor& x, const torch::Tensor& condition,
                                      const torch::Tensor& tokenMask, const torch::Tensor& words,
                                      const torch::Tensor& wordMask) {
    const int64_t chunks = options_.crossAttention ? 9 : 6;
    const std::vector<torch::Tensor> m = adaLn_(torch::silu(condition)).chunk(chunks, 1);
    torch::Tensor h = x;
    const torch::Tensor a = modulate(norm1_(h), m[0], m[1]);
    h = h + m[2].unsqueeze(1) * selfAttention_(a, a, tokenMask);
    int64_t next = 3;
    if (options_.crossAttention) {
        if (!words.defined() || !wordMask.defined())
            throw std::runtime_error("ccDIT block: cross-attention needs words and a word mask");
        h = h +
            m[5].unsqueeze(1) * crossAttention_(modulate(norm2_(h), m[3], m[4]), words, wordMask);
        next = 6;
    }
    h = h + m[next + 2].unsqueeze(1) * mlp_(modulate(norm3_(h), m[next], m[next + 1]));
    return h;
}

}  // namespace come::model
