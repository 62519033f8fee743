#pragma once
// A ridge-regression map from one embedding space to another, fitted on training pairs: lets
// MoCMAE's pooled latents be compared with the text encoder's sentence vectors for retrieval
// without training a TMR-style joint model (the paper's A.2 trains one; this is the cheap
// linear probe of the same question: how much caption information the latents carry).
#include <torch/torch.h>

namespace come::eval {

struct LinearMap {
    torch::Tensor weight;                               // (Din + 1, Dout): last row is the bias
    torch::Tensor apply(const torch::Tensor& x) const;  // (N, Din) -> (N, Dout)
};

// Fits x (N, Din) -> y (N, Dout) by ridge regression with penalty `lambda` (not on the bias).
LinearMap fitRidge(const torch::Tensor& x, const torch::Tensor& y, double lambda = 1e-2);

// Rows scaled to unit length (zero rows stay zero).
torch::Tensor unitRows(const torch::Tensor& x);

}  // namespace come::eval
