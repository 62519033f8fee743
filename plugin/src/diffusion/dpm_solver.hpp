#pragma once
// DPM-Solver++ (Lu et al. 2022), multistep, orders 1 and 2 (midpoint), ODE and SDE variants, on
// Karras sigmas, following diffusers' DPMSolverMultistepScheduler (algorithm_type "dpmsolver++"
// / "sde-dpmsolver++", use_karras_sigmas=True).
#include "diffusion/scheduler.hpp"

namespace come::diffusion {

class DpmSolverScheduler final : public Scheduler {
  public:
    explicit DpmSolverScheduler(const SamplerConfig& config);
    NoiseLevel sampleLevel(int step) const override;  // VP coefficients of sigmas()[step]

  protected:
    StepOutput doStep(int step, const torch::Tensor& modelOutput, const torch::Tensor& sample,
                      const NoiseSource& noise) override;

  private:
    torch::Tensor toDataPrediction(int step, const torch::Tensor& modelOutput,
                                   const torch::Tensor& sample) const;

    bool sde_;
    torch::Tensor previousX0_;  // the data prediction of the previous step
    int lowerOrderNums_ = 0;
};

}  // namespace come::diffusion
