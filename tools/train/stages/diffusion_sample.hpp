#pragma once
// The diffusion training sample of a batch of standardised latents, shared by the ccDIT and
// ControlNet stages. Per clip, from the clip's own random stream and in this order: condition
// dropout, timestep t uniform in [0, numTrainTimesteps), noise; then x_t and the target. A
// clip's draws depend only on its stream, never on the rest of its batch.
#include <torch/torch.h>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "diffusion/forward_process.hpp"
#include "diffusion/noise_schedule.hpp"
#include "model/config.hpp"

namespace come::stages {

struct DiffusionSample {
    std::vector<std::string> prompts;  // the captions, "" where the condition is dropped
    torch::Tensor timesteps;           // (B) long
    torch::Tensor noise;               // (B, N, C)
    torch::Tensor noisy;               // x_t, (B, N, C)
    torch::Tensor target;              // what a `prediction` network is trained to output
    // Each clip's stream after these draws, for a stage's own further draws (ControlNet masks).
    std::vector<torch::Generator> generators;
};

// `z`: (B, N, latentDim) latents; `generatorOf(i)`: clip i's random stream.
DiffusionSample drawDiffusion(const std::function<torch::Generator(int64_t)>& generatorOf,
                              const torch::Tensor& z, const std::vector<std::string>& captions,
                              const model::CcditConfig& config,
                              const diffusion::NoiseSchedule& schedule,
                              diffusion::PredictionType prediction, double dropProbability);

}  // namespace come::stages
