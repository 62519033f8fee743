#pragma once
// Cross-modal retrieval over N matched pairs (the paper's appendix A.2): each query's own item
// ranked among all N by distance; recall at 1, 2, 3, 5, 10 and the median rank (1-based).
#include <torch/torch.h>

#include <array>

namespace come::eval {

inline constexpr std::array<int, 5> kRecallAt = {1, 2, 3, 5, 10};

struct RetrievalScores {
    std::array<double, 5> recall{};  // at kRecallAt
    double medianRank = 0.0;         // mean of the two middle ranks for even N
};

// `distances` (N, N): row = query, column = item, matched on the diagonal. Ties count against
// the query. For the other direction pass distances.t().
RetrievalScores retrievalScores(const torch::Tensor& distances);

}  // namespace come::eval
