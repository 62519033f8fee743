#pragma once
// The forward (noising) process x_t = alpha_t x0 + sigma_t eps, the training targets of the three
// prediction types and the conversions between predictions at a given (x_t, t).
#include <torch/torch.h>

#include <string>

#include "diffusion/noise_schedule.hpp"

namespace come::diffusion {

enum class PredictionType { V, Epsilon, Sample };

// "v" / "v_prediction", "epsilon" / "eps", "x0" / "sample".
PredictionType parsePredictionType(const std::string& name);
std::string predictionTypeName(PredictionType type);  // "v", "epsilon", "x0"

// alpha_t = sqrt(alpha_bar_t), sigma_t = sqrt(1 - alpha_bar_t) for per-sample integer timesteps
// (shape [B], any integer dtype), shaped [B, 1, ...] to broadcast against `like` and in its dtype
// and device. Timesteps outside the schedule are an error.
struct AlphaSigma {
    torch::Tensor alpha;
    torch::Tensor sigma;
};
AlphaSigma alphaSigma(const NoiseSchedule& schedule, const torch::Tensor& timesteps,
                      const torch::Tensor& like);

torch::Tensor qSample(const NoiseSchedule& schedule, const torch::Tensor& x0,
                      const torch::Tensor& noise, const torch::Tensor& timesteps);
// v = alpha_t eps - sigma_t x0.
torch::Tensor velocity(const NoiseSchedule& schedule, const torch::Tensor& x0,
                       const torch::Tensor& noise, const torch::Tensor& timesteps);
// What a model of the given prediction type is trained to output.
torch::Tensor trainingTarget(PredictionType type, const NoiseSchedule& schedule,
                             const torch::Tensor& x0, const torch::Tensor& noise,
                             const torch::Tensor& timesteps);

// Re-expresses a prediction made at x_t. From epsilon to x0 divides by alpha_t (infinite at a
// zero-SNR end); from x0 to epsilon/v divides by sigma_t (never 0 inside the schedule).
torch::Tensor convertPrediction(PredictionType from, PredictionType to,
                                const torch::Tensor& prediction, const torch::Tensor& xt,
                                const AlphaSigma& coefficients);

}  // namespace come::diffusion
