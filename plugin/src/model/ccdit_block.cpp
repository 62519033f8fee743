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

torch::Tensor modulatePlusOne(const torch::Tensor& normed, const torch::Tensor& shift,
                              const torch::Tensor& scalePlusOne) {
    return torch::addcmul(shift, normed, scalePlusOne);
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
    adaLn_ = register_module("adaln", torch::nn::Linear(o.width, modulationChunks() * o.width));
    zeroParameters(*adaLn_);
}

CcditBlockPrepared CcditBlockImpl::prepare(const torch::Tensor& words) {
    CcditBlockPrepared p;
    p.selfProjection = selfAttention_->stackProjections();
    if (options_.crossAttention) {
        if (!words.defined())
            throw std::runtime_error("ccDIT block: cross-attention needs words and a word mask");
        p.words = crossAttention_->projectContext(words);
    }
    return p;
}

torch::Tensor CcditBlockImpl::forward(const torch::Tensor& x, const torch::Tensor& modulation,
                                      const KeyMask& tokenMask, const CcditBlockPrepared& prepared,
                                      const KeyMask* wordMask) {
    const auto m = [&](int64_t i) { return modulation.select(1, i); };  // (B, 1, width)
    torch::Tensor h = x;
    const torch::Tensor a = modulatePlusOne(norm1_(h), m(0), m(1));
    h = torch::addcmul(h, m(2),
                       selfAttention_->attendSelf(a, &tokenMask, &prepared.selfProjection));
    int64_t next = 3;
    if (options_.crossAttention) {
        if (!prepared.words.keys.defined() || !wordMask)
            throw std::runtime_error("ccDIT block: cross-attention needs words and a word mask");
        const torch::Tensor query = modulatePlusOne(norm2_(h), m(3), m(4));
        h = torch::addcmul(h, m(5), crossAttention_->attend(query, prepared.words, wordMask));
        next = 6;
    }
    return torch::addcmul(h, m(next + 2), mlp_(modulatePlusOne(norm3_(h), m(next), m(next + 1))));
}

}  // namespace come::model
