#pragma once
// Multistep consistency sampling (Luo et al. 2023, LCM; MotionLCM) for a student distilled on a
// grid of teacher timesteps: T - 1, T - 1 - k, ..., (k the grid interval). The student's
// consistency function is f(x_t, t) = c_skip(t) x_t + c_out(t) x0(x_t, t), x0 from its
// prediction; each step takes f as the clean sample and, except at the last, noises it afresh to
// the next timestep. Steps are chosen evenly from the grid, the first at T - 1 (pure noise on a
// zero-SNR schedule), so at most T / k steps.
#include "diffusion/forward_process.hpp"
#include "diffusion/scheduler.hpp"

namespace come::diffusion {

// LCM's boundary coefficients with sigma_data 0.5 and timestep scaling 10: c_skip(0) = 1 and
// c_out(0) = 0, both within 1e-6 of (0, 1) above t = 50.
struct ConsistencyBoundary {
    double skip = 0.0;
    double out = 1.0;
};
ConsistencyBoundary consistencyBoundary(double timestep);

// The consistency function f(x_t, t) = c_skip(t) x_t + c_out(t) x0(x_t, t) from a prediction of
// `type` made at `sample` with per-row integer timesteps (B): what the sampler steps to and what
// distillation trains.
torch::Tensor consistencyFunction(const NoiseSchedule& schedule, PredictionType type,
                                  const torch::Tensor& prediction, const torch::Tensor& sample,
                                  const torch::Tensor& timesteps);

// The training grid, lowest first: k - 1, 2k - 1, ..., T - 1.
std::vector<int64_t> consistencyGrid(int64_t numTrainTimesteps, int64_t interval);

class LcmScheduler final : public Scheduler {
  public:
    explicit LcmScheduler(const SamplerConfig& config);

  protected:
    StepOutput doStep(int step, const torch::Tensor& modelOutput, const torch::Tensor& sample,
                      const NoiseSource& noise) override;
};

}  // namespace come::diffusion
