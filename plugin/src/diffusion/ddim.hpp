#pragma once
// DDIM (Song et al. 2021), following diffusers' DDIMScheduler: deterministic for eta = 0,
// optional x0 clipping, the final step going to alpha_bar = 1 (set_alpha_to_one).
#include "diffusion/scheduler.hpp"

namespace come::diffusion {

class DdimScheduler final : public Scheduler {
  public:
    explicit DdimScheduler(const SamplerConfig& config);
    // After a step the sample is at the previous timestep DDIM steps back to.
    NoiseLevel sampleLevel(int step) const override;

  protected:
    StepOutput doStep(int step, const torch::Tensor& modelOutput, const torch::Tensor& sample,
                      const NoiseSource& noise) override;

  private:
    float finalAlphaCumprod_;
};

}  // namespace come::diffusion
