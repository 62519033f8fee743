#include "model/transformer_block.hpp"

#include "model/masks.hpp"

namespace come::model {

TransformerBlockImpl::TransformerBlockImpl(const TransformerBlockOptions& o) {
    norm1_ = register_module("norm1", torch::nn::LayerNorm(torch::nn::LayerNormOptions({o.width})));
    attention_ =
        register_module("attn", Attention(AttentionOptions{o.width, 0, o.heads, o.dropout}));
    norm2_ = register_module("norm2", torch::nn::LayerNorm(torch::nn::LayerNormOptions({o.width})));
    mlp_ = register_module(
        "mlp", Mlp(MlpOptions{o.width, o.width * o.ffMultiplier, o.width, true, o.dropout}));
    dropout_ = register_module("dropout", torch::nn::Dropout(o.dropout));
}

torch::Tensor TransformerBlockImpl::forward(const torch::Tensor& x, const torch::Tensor& mask) {
    const torch::Tensor n1 = norm1_(x);
    torch::Tensor h = x + dropout_(attention_(n1, n1, mask));
    return h + dropout_(mlp_(norm2_(h)));
}

TransformerStackImpl::TransformerStackImpl(const TransformerBlockOptions& options, int64_t layers)
    : width_(options.width) {
    blocks_ = register_module("blocks", torch::nn::ModuleList());
    for (int64_t i = 0; i < layers; ++i) blocks_->push_back(TransformerBlock(options));
    norm_ = register_module("norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({width_})));
}

torch::Tensor TransformerStackImpl::forward(const torch::Tensor& x, const torch::Tensor& mask) {
    const torch::Tensor positions =
        torch::arange(x.size(1), torch::TensorOptions().dtype(torch::kFloat).device(x.device()));
    torch::Tensor pe = sinusoidalEmbedding(positions, width_ - width_ % 2);
    if (width_ % 2 != 0) pe = torch::constant_pad_nd(pe, {0, 1});  // odd width: last channel 0
    torch::Tensor h = x + pe.to(x.scalar_type()).unsqueeze(0);
    for (const auto& block : *blocks_) h = block->as<TransformerBlock>()->forward(h, mask);
    return maskTokens(norm_(h), mask);
}

}  // namespace come::model
