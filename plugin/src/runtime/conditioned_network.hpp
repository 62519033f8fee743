#pragma once
// The diffusion networks of a loaded model conditioned on a batch of prompts: the text encoded
// once, every tensor on the model's device, one batched forward of the conditioned rows and the
// unconditioned ones (the empty prompt) per call, as classifier-free guidance pairs them; what
// does not change between steps (text projections, masks, stacked weights) prepared once. Single
// clips (latent_generation) and compositions (motion_composition) sample through it.
#include <torch/torch.h>

#include <string>
#include <vector>

#include "diffusion/guidance.hpp"
#include "runtime/model_directory.hpp"

namespace come {

struct ConditionedNetwork {
    // x2 (2B, maxTokens, C) and t2 (2B) in float32 -> the prediction (2B, maxTokens, C), float32.
    diffusion::BatchedModel forward;
    std::vector<std::vector<std::string>> unknownWords;  // per prompt
};

// `tokens[i]`: the valid latent tokens of row i (the rest of maxTokens is padding).
// `controlSignal`: (B, maxTokens * factor, 4) from model::makeControlSignal, or undefined.
// `timesteps`: the sampler's, whose per-step conditioning is then computed once up front.
ConditionedNetwork conditionNetwork(const LoadedModel& model,
                                    const std::vector<std::string>& prompts,
                                    const std::vector<int>& tokens, int64_t maxTokens,
                                    const torch::Tensor& controlSignal = {},
                                    float controlScale = 1.0f,
                                    const std::vector<double>& timesteps = {});

// (B, maxLength) bool: the first lengths[i] entries of row i.
torch::Tensor lengthMask(const std::vector<int>& lengths, int64_t maxLength);

}  // namespace come
