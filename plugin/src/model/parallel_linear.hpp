#pragma once
// Linear layers for the small products of a diffusion step (about a hundred rows): without
// autograd, on the CPU in float32 with more than one intra-op thread, the product is split into
// one block of output columns per thread, each run by the BLAS on one thread. OpenBLAS threads
// such products poorly (measured here: at width 256 two threads lose to one), the column blocks
// run each at the one-thread rate. Autograd, other devices and types, large products and calls
// from inside a parallel region go to torch::linear. The values are the same products.
#include <torch/torch.h>

namespace come::model {

// x (..., in) -> (..., out) with weight (out, in) and bias (out) or undefined.
torch::Tensor linear(const torch::Tensor& x, const torch::Tensor& weight,
                     const torch::Tensor& bias);
torch::Tensor linear(const torch::nn::Linear& layer, const torch::Tensor& x);

}  // namespace come::model
