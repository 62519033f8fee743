#pragma once
// Latent-space quality over labelled clips (the paper's Table 7): silhouette score,
// Calinski-Harabasz index, Davies-Bouldin index (Euclidean, as scikit-learn defines them) and
// leave-one-out k-nearest-neighbour accuracy. `labels[i]` is the class of row i of `x` (N, D).
#include <torch/torch.h>

#include <cstdint>
#include <vector>

namespace come::eval {

// Mean over samples of (b - a) / max(a, b); a sample alone in its class scores 0 (sklearn).
// Needs 2 <= classes <= N - 1.
double silhouetteScore(const torch::Tensor& x, const std::vector<int64_t>& labels);
// (between-class dispersion / (k - 1)) / (within-class dispersion / (N - k)).
double calinskiHarabasz(const torch::Tensor& x, const std::vector<int64_t>& labels);
// Mean over classes of the worst (s_i + s_j) / |c_i - c_j|, s = mean distance to the centroid.
double daviesBouldin(const torch::Tensor& x, const std::vector<int64_t>& labels);
// Each sample's class predicted by majority among its k nearest other samples (ties: the class
// of the nearest neighbour among the tied classes); the fraction predicted right.
double knnAccuracy(const torch::Tensor& x, const std::vector<int64_t>& labels, int64_t k = 5);

}  // namespace come::eval
