#pragma once
// Per-timestep loss weights of the diffusion objective (Loss = w_t * MSE(pred, target)).
//   StableMinSnr (paper Eq. 9, default): w = min(SNR, gamma) / (SNR + phi); finite at SNR = 0.
//   MinSnr (Hang et al. 2023, epsilon form): w = min(SNR, gamma) / SNR, evaluated as
//     min(1, gamma / SNR) so that its limit 1 is returned at a zero-SNR timestep.
//   Uniform: w = 1.
#include <torch/torch.h>

#include <string>

namespace come::diffusion {

enum class LossWeighting { Uniform, MinSnr, StableMinSnr };

LossWeighting parseLossWeighting(
    const std::string& name);  // "uniform", "min-snr", "stable-min-snr"
std::string lossWeightingName(LossWeighting weighting);

struct LossWeightConfig {
    LossWeighting kind = LossWeighting::StableMinSnr;
    double gamma = 4.0;
    double phi = 2.0;

    void validate() const;  // gamma > 0, phi > 0 (finite); throws std::invalid_argument
};

double lossWeight(const LossWeightConfig& config, double snr);
// Elementwise over an SNR tensor (any floating dtype); returns the same dtype.
torch::Tensor lossWeights(const LossWeightConfig& config, const torch::Tensor& snr);

}  // namespace come::diffusion
