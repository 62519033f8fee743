#include "eval/retrieval_metrics.hpp"

#include <algorithm>
#include <stdexcept>
#include <vector>

namespace come::eval {

RetrievalScores retrievalScores(const torch::Tensor& distancesIn) {
    if (!distancesIn.defined() || distancesIn.dim() != 2 ||
        distancesIn.size(0) != distancesIn.size(1) || distancesIn.size(0) < 1)
        throw std::invalid_argument("retrievalScores: expected a square (N, N) distance matrix");
    const torch::Tensor d = distancesIn.to(torch::kFloat64);
    const torch::Tensor own = d.diagonal().unsqueeze(1);
    const torch::Tensor ranks = ((d < own).sum(1) + (d == own).sum(1)).contiguous();  // 1-based
    auto r = ranks.accessor<int64_t, 1>();
    const int64_t n = d.size(0);
    std::vector<int64_t> sorted(static_cast<size_t>(n));
    RetrievalScores scores;
    for (int64_t i = 0; i < n; ++i) {
        sorted[static_cast<size_t>(i)] = r[i];
        for (size_t k = 0; k < kRecallAt.size(); ++k)
            if (r[i] <= kRecallAt[k]) scores.recall[k] += 1.0;
    }
    for (double& v : scores.recall) v /= static_cast<double>(n);
    std::sort(sorted.begin(), sorted.end());
    const size_t mid = static_cast<size_t>(n) / 2;
    scores.medianRank = n % 2 == 1 ? static_cast<double>(sorted[mid])
                                   : 0.5 * static_cast<double>(sorted[mid - 1] + sorted[mid]);
    return scores;
}

}  // namespace come::eval
