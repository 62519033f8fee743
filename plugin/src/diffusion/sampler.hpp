#pragma once
// The sampling loop: from unit noise to a sample with any of the schedulers, the model given as
// a function. What a pipeline does:
//   x = noise * init_noise_sigma
//   for each step: v = model(scale_model_input(x), t); x = step(v, x)
#include <torch/torch.h>

#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "diffusion/cancelled.hpp"
#include "diffusion/sampler_config.hpp"
#include "diffusion/scheduler.hpp"

namespace come::diffusion {

// The model: its prediction (of SamplerConfig::prediction type, v by default) for the model
// input x (B, ...) at per-sample timesteps t (shape [B], float32, on x's device; integers
// except for Euler). Must return a tensor of x's shape.
using Denoiser = std::function<torch::Tensor(const torch::Tensor& x, const torch::Tensor& t)>;

// Progress: called with (0, steps) before the first step and (i + 1, steps) after step i.
// Returning false cancels: sample() throws Cancelled before doing any further step.
using StepCallback = std::function<bool(int done, int steps)>;

// Everything a step saw and produced, for comparison with reference trajectories.
struct TraceStep {
    int index = 0;
    double timestep = 0.0;
    std::optional<float> sigma, sigmaNext;  // DPM-Solver / Euler
    torch::Tensor modelInput, modelOutput, x0Pred, prevSample;
    int solverOrder = 0;
    std::vector<torch::Tensor> noise;
};
struct Trace {
    std::vector<double> timesteps;
    std::vector<float> sigmas;
    double initNoiseSigma = 1.0;
    torch::Tensor initialSample;
    std::vector<TraceStep> steps;
};

// Noise from a torch::Generator seeded once per job, drawn on the CPU (the same numbers on any
// device) and moved to the sample's device by the scheduler.
NoiseSource generatorNoise(uint64_t seed);

// Inpainting: parts of the sample that are known. Before the first step and after every step,
// where `mask` is true the sample is replaced by `clean` noised to that point's level
// (Scheduler::sampleLevel) with `noise` (the initial noise when undefined), so the model sees
// the known values as it would see any sample of that level and the unknown rest follows them;
// the result holds `clean` exactly there when the last level is noise-free.
struct KnownSample {
    torch::Tensor clean;  // the sample's shape
    torch::Tensor mask;   // bool, broadcastable to the sample
    torch::Tensor noise;  // optional, the sample's shape
};

// Runs the whole loop. `initialNoise` is unit Gaussian noise of the output's shape and dtype;
// `noise` is needed by stochastic samplers (DPM-Solver++ SDE, DDPM, DDIM with eta > 0).
torch::Tensor sample(const SamplerConfig& config, const Denoiser& model,
                     const torch::Tensor& initialNoise, const NoiseSource& noise = {},
                     const StepCallback& onStep = {}, Trace* trace = nullptr,
                     const KnownSample* known = nullptr);

}  // namespace come::diffusion
