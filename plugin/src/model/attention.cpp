#include "model/attention.hpp"
#include "model/parallel_linear.hpp"

#include "model/masks.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace come::model {
namespace {

// The most negative finite value of the scores' type: exp() of it underflows to exactly zero,
// and unlike -inf a fully masked row stays finite (no NaN through softmax).
double lowestFinite(torch::ScalarType type) {
    switch (type) {
        case torch::kHalf:
            return -65504.0;
        case torch::kBFloat16:
            return -3.38e38;
        case torch::kDouble:
            return std::numeric_limits<double>::lowest();
        default:
            return std::numeric_limits<float>::lowest();
    }
}

torch::Tensor splitHeads(const torch::Tensor& x, int64_t heads) {
    const int64_t b = x.size(0), n = x.size(1), d = x.size(2);
    return x.reshape({b, n, heads, d / heads}).transpose(1, 2);
}

}  // namespace

KeyMask makeKeyMask(const torch::Tensor& keyMask, torch::ScalarType dtype) {
    KeyMask m;
    // Half the lowest finite value: adding a score keeps it finite (no NaN through softmax in
    // any precision) and exp() of it still underflows to exactly zero.
    m.bias = torch::zeros(keyMask.sizes(), keyMask.options().dtype(dtype))
                 .masked_fill(keyMask.logical_not(), 0.5 * lowestFinite(dtype))
                 .unsqueeze(1)
                 .unsqueeze(2);
    const torch::Tensor anyKey = keyMask.any(1);
    // Checked once per mask, not per layer (a host sync on a GPU).
    if (!anyKey.all().item<bool>()) m.anyKey = anyKey.to(dtype).reshape({-1, 1, 1, 1});
    return m;
}

torch::Tensor scaledDotProductAttention(const torch::Tensor& q, const torch::Tensor& k,
                                        const torch::Tensor& v, const KeyMask* mask,
                                        torch::nn::Dropout& dropout) {
    const double scale = 1.0 / std::sqrt(static_cast<double>(q.size(3)));
    torch::Tensor scores = torch::matmul(q * scale, k.transpose(2, 3));
    if (mask) scores = scores + mask->bias;
    torch::Tensor weights = torch::softmax(scores, -1);
    // Masked keys underflow to 0 except in rows where every key is masked: zero those rows.
    if (mask && mask->anyKey.defined()) weights = weights * mask->anyKey;
    return torch::matmul(dropout(weights), v);
}

AttentionImpl::AttentionImpl(const AttentionOptions& options) : options_(options) {
    if (options_.kvDim == 0) options_.kvDim = options_.dim;
    if (options_.heads <= 0 || options_.dim % options_.heads != 0)
        throw std::runtime_error("Attention: width " + std::to_string(options_.dim) +
                                 " is not divisible by " + std::to_string(options_.heads) +
                                 " heads");
    q_ = register_module("q", torch::nn::Linear(options_.dim, options_.dim));
    k_ = register_module("k", torch::nn::Linear(options_.kvDim, options_.dim));
    v_ = register_module("v", torch::nn::Linear(options_.kvDim, options_.dim));
    out_ = register_module("out", torch::nn::Linear(options_.dim, options_.dim));
    dropout_ = register_module("dropout", torch::nn::Dropout(options_.dropout));
}

torch::Tensor AttentionImpl::forward(const torch::Tensor& query, const torch::Tensor& context,
                                     const torch::Tensor& keyMask) {
    checkRank(query, 3, "attention query");
    checkRank(context, 3, "attention context");
    checkSize(query, 2, options_.dim, "attention query");
    checkSize(context, 2, options_.kvDim, "attention context");
    checkSize(context, 0, query.size(0), "attention context");
    if (!keyMask.defined()) return attend(query, projectContext(context), nullptr);
    checkMask(keyMask, context.size(0), context.size(1), "attention key mask");
    const KeyMask mask = makeKeyMask(keyMask, query.scalar_type());
    return attend(query, projectContext(context), &mask);
}

StackedProjection AttentionImpl::stackProjections() const {
    if (options_.kvDim != options_.dim)
        throw std::runtime_error("attention: self-attention needs equal query and key widths");
    return {torch::cat({q_->weight, k_->weight, v_->weight}),
            torch::cat({q_->bias, k_->bias, v_->bias})};
}

torch::Tensor AttentionImpl::attendSelf(const torch::Tensor& x, const KeyMask* mask,
                                        const StackedProjection* stacked) {
    // One wider product instead of three narrow ones.
    const StackedProjection own = stacked ? StackedProjection{} : stackProjections();
    const StackedProjection& p = stacked ? *stacked : own;
    const torch::Tensor qkv = linear(x, p.weight, p.bias);
    const std::vector<torch::Tensor> parts = qkv.chunk(3, 2);
    const int64_t h = options_.heads;
    return mergeHeads(scaledDotProductAttention(splitHeads(parts[0], h), splitHeads(parts[1], h),
                                                splitHeads(parts[2], h), mask, dropout_),
                      x);
}

AttentionContext AttentionImpl::projectContext(const torch::Tensor& context) {
    return {splitHeads(linear(k_, context), options_.heads),
            splitHeads(linear(v_, context), options_.heads)};
}

torch::Tensor AttentionImpl::attend(const torch::Tensor& query, const AttentionContext& context,
                                    const KeyMask* mask) {
    return mergeHeads(scaledDotProductAttention(splitHeads(linear(q_, query), options_.heads),
                                                context.keys, context.values, mask, dropout_),
                      query);
}

torch::Tensor AttentionImpl::mergeHeads(const torch::Tensor& o, const torch::Tensor& query) {
    return linear(out_, o.transpose(1, 2).reshape({query.size(0), query.size(1), options_.dim}));
}

}  // namespace come::model
