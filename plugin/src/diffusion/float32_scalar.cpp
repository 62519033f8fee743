#include "diffusion/float32_scalar.hpp"

#include <torch/torch.h>

namespace come::diffusion::f32 {

float log(float x) {
    return torch::log(torch::scalar_tensor(x, torch::kFloat32)).item<float>();
}

float exp(float x) {
    return torch::exp(torch::scalar_tensor(x, torch::kFloat32)).item<float>();
}

}  // namespace come::diffusion::f32
