#pragma once
// One sampler's schedule and update rule (the equivalent of a diffusers scheduler after
// set_timesteps). The sampling loop in sampler.hpp drives it; it can also be driven by hand.
//
// Dtypes follow diffusers where it changes numbers: the schedule and every scalar coefficient
// are float32; DPM-Solver and Euler round the incoming sample to float32 inside a step; the
// result has the model output's dtype.
#include <torch/torch.h>

#include <functional>
#include <memory>
#include <vector>

#include "diffusion/noise_schedule.hpp"
#include "diffusion/sampler_config.hpp"

namespace come::diffusion {

// Standard-normal noise for step `step` with the given shape and dtype.
using NoiseSource =
    std::function<torch::Tensor(int step, at::IntArrayRef shape, at::ScalarType dtype)>;

// The sample's composition at one point of the loop: x = signal * clean + noise * unit noise.
struct NoiseLevel {
    double signal = 1.0;
    double noise = 0.0;
};

struct StepOutput {
    torch::Tensor prevSample;
    torch::Tensor x0Pred;              // the data prediction the update used (after clipping)
    int solverOrder = 0;               // DPM-Solver only: the order of the update used
    std::vector<torch::Tensor> noise;  // the noise drawn in this step, in order
};

class Scheduler {
  public:
    virtual ~Scheduler() = default;

    const SamplerConfig& config() const { return config_; }
    const NoiseSchedule& schedule() const { return schedule_; }
    int numSteps() const { return static_cast<int>(timesteps_.size()); }
    // Model timestep per step (integers except for Euler).
    const std::vector<double>& timesteps() const { return timesteps_; }
    // DPM-Solver and Euler: numSteps() + 1 sigmas, the last the final sigma. Empty otherwise.
    const std::vector<float>& sigmas() const { return sigmas_; }
    // The initial sample is unit noise times this.
    double initNoiseSigma() const { return initNoiseSigma_; }

    virtual torch::Tensor scaleModelInput(const torch::Tensor& sample, int step) const;
    // The level of the sample that enters step `step` (0..numSteps(); numSteps(): the result),
    // in the sampler's own parameterisation: what a known clean value is noised to in order to
    // stand in that sample (inpainting). Default: alpha_bar of timesteps()[step], 1 at the end.
    virtual NoiseLevel sampleLevel(int step) const;
    // Steps must be taken in order 0, 1, ..., numSteps() - 1 (multistep solvers keep history).
    StepOutput step(int step, const torch::Tensor& modelOutput, const torch::Tensor& sample,
                    const NoiseSource& noise);

  protected:
    explicit Scheduler(const SamplerConfig& config);
    virtual StepOutput doStep(int step, const torch::Tensor& modelOutput,
                              const torch::Tensor& sample, const NoiseSource& noise) = 0;
    // Draws noise through the source, checking what comes back.
    static torch::Tensor drawNoise(const NoiseSource& noise, int step, const torch::Tensor& like,
                                   at::ScalarType dtype);

    SamplerConfig config_;
    NoiseSchedule schedule_;
    std::vector<double> timesteps_;
    std::vector<float> sigmas_;
    double initNoiseSigma_ = 1.0;

  private:
    int nextStep_ = 0;
};

std::unique_ptr<Scheduler> makeScheduler(const SamplerConfig& config);

}  // namespace come::diffusion
