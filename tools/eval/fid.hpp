#pragma once
// Frechet distance between two feature sets modelled as Gaussians (FID, Heusel et al. 2017):
// |mu1 - mu2|^2 + tr(S1 + S2 - 2 (S1 S2)^(1/2)). Computed in double precision; the trace of the
// matrix square root comes from the symmetric matrix S1^(1/2) S2 S1^(1/2), whose eigenvalues are
// those of S1 S2, so no non-symmetric square root (and its complex round-off) is needed.
#include <torch/torch.h>

namespace come::eval {

struct GaussianStats {
    torch::Tensor mean;  // (D,) float64
    torch::Tensor cov;   // (D, D) float64, unbiased (ddof 1) as numpy's np.cov
};

// Mean and covariance of the rows of `features` (N, D); needs N >= 2 and finite values.
GaussianStats gaussianStats(const torch::Tensor& features);
// The Frechet distance of two Gaussians of the same dimension (>= 0, round-off clamped).
double frechetDistance(const GaussianStats& a, const GaussianStats& b);
// Convenience: FID between two feature sets.
double fid(const torch::Tensor& a, const torch::Tensor& b);

}  // namespace come::eval
