#pragma once
// MoCMAE objective (paper Eq. 4-7), every term restricted to valid frames / tokens:
//   L = Lrec(full) + w_m * Lrec(masked) + lambda * InfoNCE + eta * KL
//   Lrec = SmoothL1(X, X_rec) + alpha * SmoothL1(V(X), V(X_rec)),  V = frame-to-frame difference.
// Both branches reconstruct the full clip (the masked one must fill in its hidden frames).
#include "model/config.hpp"
#include "model/mocmae.hpp"

namespace come::model {

struct MoCmaeLosses {
    torch::Tensor total;                 // scalar the optimiser minimises
    torch::Tensor reconstruction;        // full branch, features
    torch::Tensor velocity;              // full branch, frame differences
    torch::Tensor maskedReconstruction;  // masked branch, features (0 when absent)
    torch::Tensor maskedVelocity;
    torch::Tensor contrastive;  // symmetric InfoNCE (0 when disabled)
    torch::Tensor kl;           // MoCMVAE only (0 otherwise)
};

// Mean SmoothL1 over the valid frames' elements: a, b (B, T, D), mask (B, T).
torch::Tensor maskedSmoothL1(const torch::Tensor& a, const torch::Tensor& b,
                             const torch::Tensor& mask, double beta);
// Same on V(.) = x[:, 1:] - x[:, :-1], counting a difference when both its frames are valid.
torch::Tensor maskedVelocitySmoothL1(const torch::Tensor& a, const torch::Tensor& b,
                                     const torch::Tensor& mask, double beta);
// Symmetric InfoNCE (Eq. 5, averaged over both directions) between pooled latents (B, C) of the
// masked and full branches: cosine similarity / tau, the matching clip is the positive.
torch::Tensor infoNce(const torch::Tensor& pooledMasked, const torch::Tensor& pooledFull,
                      double temperature);
// KL(N(mean, exp(logvar)) || N(0, I)) averaged over valid tokens' elements.
torch::Tensor maskedKl(const torch::Tensor& mean, const torch::Tensor& logVariance,
                       const torch::Tensor& mask);

MoCmaeLosses mocmaeLoss(const MoCmaeConfig& config, const torch::Tensor& x,
                        const torch::Tensor& frameMask, const MoCmaeTrainOutput& output);

}  // namespace come::model
