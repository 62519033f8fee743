#pragma once
// Euler (Karras et al. 2022, Algorithm 2 without churn) on Karras sigmas, following diffusers'
// EulerDiscreteScheduler(use_karras_sigmas=True): fractional timesteps, model input scaled by
// 1 / sqrt(sigma^2 + 1), initial noise scaled by sigma_max.
#include "diffusion/scheduler.hpp"

namespace come::diffusion {

class EulerScheduler final : public Scheduler {
  public:
    explicit EulerScheduler(const SamplerConfig& config);

    torch::Tensor scaleModelInput(const torch::Tensor& sample, int step) const override;
    NoiseLevel sampleLevel(int step) const override;  // VE: x = clean + sigma * noise

  protected:
    StepOutput doStep(int step, const torch::Tensor& modelOutput, const torch::Tensor& sample,
                      const NoiseSource& noise) override;
};

}  // namespace come::diffusion
