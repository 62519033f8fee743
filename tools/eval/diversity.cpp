#include "eval/diversity.hpp"

#include <numeric>
#include <random>
#include <stdexcept>
#include <vector>

#include "come/skeleton/dataset.hpp"

namespace come::eval {
namespace {

std::vector<int64_t> sampleWithoutReplacement(int64_t n, int64_t k, std::mt19937_64& rng) {
    std::vector<int64_t> all(static_cast<size_t>(n));
    std::iota(all.begin(), all.end(), 0);
    for (int64_t i = 0; i < k; ++i) {  // partial Fisher-Yates
        const auto j = i + static_cast<int64_t>(uniformBelow(rng, static_cast<uint64_t>(n - i)));
        std::swap(all[static_cast<size_t>(i)], all[static_cast<size_t>(j)]);
    }
    all.resize(static_cast<size_t>(k));
    return all;
}

}  // namespace

double diversity(const torch::Tensor& features, int64_t pairs, uint64_t seed) {
    if (!features.defined() || features.dim() != 2 || features.size(0) < 2)
        throw std::invalid_argument("diversity: expected an (N, D) matrix with N >= 2");
    if (pairs < 1) throw std::invalid_argument("diversity: pairs must be positive");
    const int64_t n = features.size(0);
    const int64_t k = std::min(pairs, n);
    std::mt19937_64 rng(seed);
    const auto first = sampleWithoutReplacement(n, k, rng);
    const auto second = sampleWithoutReplacement(n, k, rng);
    const torch::Tensor x = features.to(torch::kFloat64);
    const torch::Tensor a = x.index_select(0, torch::tensor(first, torch::kLong));
    const torch::Tensor b = x.index_select(0, torch::tensor(second, torch::kLong));
    return (a - b).pow(2).sum(1).sqrt().mean().item<double>();
}

double mmodality(const torch::Tensor& features, int64_t pairs, uint64_t seed) {
    if (!features.defined() || features.dim() != 3 || features.size(0) < 1 || features.size(1) < 2)
        throw std::invalid_argument("mmodality: expected (C, S, D) with C >= 1 and S >= 2");
    if (pairs < 1) throw std::invalid_argument("mmodality: pairs must be positive");
    const int64_t captions = features.size(0), samples = features.size(1);
    std::mt19937_64 rng(seed);
    const torch::Tensor x = features.to(torch::kFloat64);
    double total = 0.0;
    for (int64_t c = 0; c < captions; ++c) {
        for (int64_t p = 0; p < pairs; ++p) {
            const auto i = static_cast<int64_t>(uniformBelow(rng, static_cast<uint64_t>(samples)));
            auto j = static_cast<int64_t>(uniformBelow(rng, static_cast<uint64_t>(samples - 1)));
            if (j >= i) ++j;
            total += (x[c][i] - x[c][j]).pow(2).sum().sqrt().item<double>();
        }
    }
    return total / static_cast<double>(captions * pairs);
}

}  // namespace come::eval
