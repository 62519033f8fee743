#pragma once
// Scalar float32 arithmetic as the reference does it on 0-dim float32 tensors. +, -, *, /, sqrt
// are correctly rounded in IEEE float on both sides; log and exp go through LibTorch's own
// kernels so that they round exactly as the reference's tensors did.
#include <cmath>

namespace come::diffusion::f32 {

float log(float x);
float exp(float x);
inline float sqrt(float x) {
    return std::sqrt(x);
}

}  // namespace come::diffusion::f32
