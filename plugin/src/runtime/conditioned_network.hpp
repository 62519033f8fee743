#pragma once
// The diffusion networks of a loaded model conditioned on a batch of prompts, as one guided
// denoiser: the text encoded once, every tensor on the model's device, what does not change
// between steps (text projections, masks, stacked weights) prepared once. With the ccDIT, both
// branches of classifier-free guidance in one batched forward per step (the unconditioned rows
// take the empty prompt), combined per row with the row's scale; with the distilled student
// (sampler lcm), one forward per step, the scales an input of the network. Single clips
// (latent_generation) and compositions (motion_composition) sample through it.
#include <torch/torch.h>

#include <string>
#include <vector>

#include "diffusion/sampler.hpp"
#include "runtime/model_directory.hpp"

namespace come {

struct ConditionedNetwork {
    // x (B, maxTokens, C) and t (B) in float32 -> the guided prediction (B, maxTokens, C),
    // float32.
    diffusion::Denoiser forward;
    std::vector<std::vector<std::string>> unknownWords;  // per prompt
};

struct NetworkConditions {
    std::vector<std::string> prompts;
    std::vector<int> tokens;  // the valid latent tokens of each row (the rest: padding)
    int64_t maxTokens = 0;
    std::vector<float> guidanceScales;  // per row
    bool student = false;               // the distilled student (the model must have one)
    // (B, maxTokens * factor, 4) from model::makeControlSignal, or undefined.
    torch::Tensor controlSignal;
    float controlScale = 1.0f;
    // The sampler's, whose per-step conditioning is then computed once up front.
    std::vector<double> timesteps;
};

ConditionedNetwork conditionNetwork(const LoadedModel& model, const NetworkConditions& conditions);

// Pads (B, L, D) words and (B, L) masks to `length` tokens (unchanged when L >= length).
std::pair<torch::Tensor, torch::Tensor> padWords(const torch::Tensor& words,
                                                 const torch::Tensor& mask, int64_t length);

// (B, maxLength) bool: the first lengths[i] entries of row i.
torch::Tensor lengthMask(const std::vector<int>& lengths, int64_t maxLength);

}  // namespace come
