#include "eval/matching.hpp"

#include <stdexcept>

namespace come::eval {
namespace {

void requirePairs(const torch::Tensor& motion, const torch::Tensor& text, const char* what) {
    if (!motion.defined() || !text.defined() || motion.dim() != 2 || text.dim() != 2 ||
        motion.sizes() != text.sizes())
        throw std::invalid_argument(std::string(what) +
                                    ": motion and text embeddings must be (N, D) of one shape");
}

}  // namespace

torch::Tensor euclideanDistances(const torch::Tensor& a, const torch::Tensor& b) {
    if (a.dim() != 2 || b.dim() != 2 || a.size(1) != b.size(1))
        throw std::invalid_argument("euclideanDistances: expected (N, D) and (M, D)");
    const torch::Tensor x = a.to(torch::kFloat64), y = b.to(torch::kFloat64);
    // Direct differences rather than the |a|^2 - 2ab + |b|^2 expansion: exact zeros stay zero.
    return (x.unsqueeze(1) - y.unsqueeze(0)).pow(2).sum(-1).sqrt();
}

RPrecision rPrecision(const torch::Tensor& motion, const torch::Tensor& text, int64_t batchSize) {
    requirePairs(motion, text, "rPrecision");
    if (batchSize < 2) throw std::invalid_argument("rPrecision: batch size must be at least 2");
    RPrecision result;
    const int64_t n = motion.size(0);
    std::array<int64_t, 3> hits{};
    result.rank.assign(static_cast<size_t>(n), -1);
    for (int64_t begin = 0; begin + batchSize <= n; begin += batchSize) {
        const torch::Tensor d = euclideanDistances(motion.narrow(0, begin, batchSize),
                                                   text.narrow(0, begin, batchSize));
        const torch::Tensor own = d.diagonal().unsqueeze(1);
        // rank = captions strictly closer + other captions at the same distance
        const torch::Tensor closer = (d < own).sum(1) + (d == own).sum(1) - 1;
        auto acc = closer.accessor<int64_t, 1>();
        for (int64_t i = 0; i < batchSize; ++i) {
            result.rank[static_cast<size_t>(begin + i)] = acc[i];
            for (int k = 0; k < 3; ++k)
                if (acc[i] <= k) ++hits[static_cast<size_t>(k)];
        }
        ++result.batches;
    }
    if (result.batches == 0)
        throw std::invalid_argument("rPrecision: fewer rows than one batch of " +
                                    std::to_string(batchSize));
    const double total = static_cast<double>(result.batches * batchSize);
    for (size_t k = 0; k < 3; ++k) result.topK[k] = static_cast<double>(hits[k]) / total;
    return result;
}

double mmDist(const torch::Tensor& motion, const torch::Tensor& text) {
    requirePairs(motion, text, "mmDist");
    if (motion.size(0) == 0) throw std::invalid_argument("mmDist: no rows");
    return (motion.to(torch::kFloat64) - text.to(torch::kFloat64))
        .pow(2)
        .sum(1)
        .sqrt()
        .mean()
        .item<double>();
}

}  // namespace come::eval
