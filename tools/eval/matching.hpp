#pragma once
// Text-motion matching metrics of the T2M protocol (Guo et al. 2022) on evaluator embeddings:
// R-precision in batches of 32 and MM-Dist. Row i of `motion` belongs to row i of `text`.
#include <torch/torch.h>

#include <array>
#include <cstdint>
#include <vector>

namespace come::eval {

inline constexpr int kRPrecisionBatch = 32;

// (N, M) Euclidean distances between the rows of a (N, D) and b (M, D), float64.
torch::Tensor euclideanDistances(const torch::Tensor& a, const torch::Tensor& b);

struct RPrecision {
    std::array<double, 3> topK{};  // fraction of motions whose caption ranks within 1, 2, 3
    int64_t batches = 0;
    std::vector<int64_t> rank;  // per row, its caption's rank (0 = nearest); -1 when dropped
};
// Consecutive batches of `batchSize` rows (an incomplete last batch is dropped, as T2M's loader
// does): for each motion, its own caption's rank among the batch's captions by distance.
// Ties count against the motion (a caption at the same distance ranks ahead of it).
RPrecision rPrecision(const torch::Tensor& motion, const torch::Tensor& text,
                      int64_t batchSize = kRPrecisionBatch);
// Mean distance between each motion and its caption.
double mmDist(const torch::Tensor& motion, const torch::Tensor& text);

}  // namespace come::eval
