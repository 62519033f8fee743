#include "model/attention.hpp"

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

torch::Tensor scaledDotProductAttention(const torch::Tensor& q, const torch::Tensor& k,
                                        const torch::Tensor& v, const torch::Tensor& keyMask,
                                        torch::nn::Dropout& dropout) {
    const double scale = 1.0 / std::sqrt(static_cast<double>(q.size(3)));
    torch::Tensor scores = torch::matmul(q, k.transpose(2, 3)) * scale;
    if (!keyMask.defined()) return torch::matmul(dropout(torch::softmax(scores, -1)), v);
    const torch::Tensor blocked = keyMask.logical_not().unsqueeze(1).unsqueeze(2);
    scores = scores.masked_fill(blocked, lowestFinite(scores.scalar_type()));
    torch::Tensor weights = torch::softmax(scores, -1);
    // Masked keys underflow to 0 except in rows where every key is masked: zero those rows.
    const torch::Tensor anyKey = keyMask.any(1).to(weights.scalar_type()).reshape({-1, 1, 1, 1});
    weights = weights.masked_fill(blocked, 0.0) * anyKey;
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
    if (keyMask.defined())
        checkMask(keyMask, context.size(0), context.size(1), "attention key mask");
    const int64_t h = options_.heads;
    const torch::Tensor o =
        scaledDotProductAttention(splitHeads(q_(query), h), splitHeads(k_(context), h),
                                  splitHeads(v_(context), h), keyMask, dropout_);
    return out_(o.transpose(1, 2).reshape({query.size(0), query.size(1), options_.dim}));
}

}  // namespace come::model
