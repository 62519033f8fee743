#pragma once
// The DDPM ancestral sampler (Ho et al. 2020) on a subset of timesteps, following diffusers'
// DDPMScheduler with the 'fixed_small' (posterior) variance.
#include "diffusion/scheduler.hpp"

namespace come::diffusion {

class DdpmScheduler final : public Scheduler {
  public:
    explicit DdpmScheduler(const SamplerConfig& config);

    // The 'fixed_small' variance of a step (clamped to >= 1e-20 as the reference does).
    float variance(int step) const;

  protected:
    StepOutput doStep(int step, const torch::Tensor& modelOutput, const torch::Tensor& sample,
                      const NoiseSource& noise) override;

  private:
    float alphaProdPrev(int step) const;
};

}  // namespace come::diffusion
