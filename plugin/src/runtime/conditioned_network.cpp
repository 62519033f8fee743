#include "runtime/conditioned_network.hpp"

#include <stdexcept>

namespace come {

namespace {

// Pads (B, L, D) words and (B, L) masks to `length` tokens.
std::pair<torch::Tensor, torch::Tensor> padWords(const torch::Tensor& words,
                                                 const torch::Tensor& mask, int64_t length) {
    const int64_t extra = length - words.size(1);
    if (extra <= 0) return {words, mask};
    return {torch::cat(
                {words, torch::zeros({words.size(0), extra, words.size(2)}, words.options())}, 1),
            torch::cat({mask, torch::zeros({mask.size(0), extra}, mask.options())}, 1)};
}

}  // namespace

torch::Tensor lengthMask(const std::vector<int>& lengths, int64_t maxLength) {
    auto mask = torch::zeros({static_cast<int64_t>(lengths.size()), maxLength}, torch::kBool);
    for (size_t i = 0; i < lengths.size(); ++i)
        mask[static_cast<int64_t>(i)].narrow(0, 0, lengths[i]).fill_(true);
    return mask;
}

ConditionedNetwork conditionNetwork(const LoadedModel& model,
                                    const std::vector<std::string>& prompts,
                                    const std::vector<int>& tokens, int64_t maxTokens,
                                    const torch::Tensor& controlSignal, float controlScale,
                                    const std::vector<double>& timesteps) {
    const int64_t batch = static_cast<int64_t>(prompts.size());
    if (batch < 1 || tokens.size() != prompts.size())
        throw std::invalid_argument("conditionNetwork: one token count per prompt is needed");
    for (int n : tokens)
        if (n < 1 || n > maxTokens)
            throw std::invalid_argument("conditionNetwork: a row of " + std::to_string(n) +
                                        " tokens does not fit " + std::to_string(maxTokens));
    if (controlSignal.defined() && !model.controlnet)
        throw std::invalid_argument("this model has no ControlNet");
    const torch::Device device = model.placement.device;
    const torch::ScalarType dtype = model.placement.dtype;
    const torch::Tensor latentMask = lengthMask(tokens, maxTokens).to(device);

    // Text: the prompts and the empty prompt (the unconditional branch of guidance).
    text::TextEncoding cond = model.textEncoder->encode(prompts);
    text::TextEncoding uncond = model.textEncoder->encode({std::string()});
    const int64_t words = std::max(cond.words.size(1), uncond.words.size(1));
    auto [condWords, condMask] = padWords(cond.words, cond.wordMask, words);
    auto [uncondWords, uncondMask] = padWords(uncond.words, uncond.wordMask, words);
    const torch::Tensor sentence2 =
        torch::cat({cond.sentence, uncond.sentence.expand({batch, -1})}, 0).to(device, dtype);
    const torch::Tensor words2 =
        torch::cat({condWords, uncondWords.expand({batch, -1, -1})}, 0).to(device, dtype);
    const torch::Tensor wordMask2 =
        torch::cat({condMask, uncondMask.expand({batch, -1})}, 0).to(device);
    const torch::Tensor latentMask2 = torch::cat({latentMask, latentMask}, 0);

    // Module holders are shared pointers: copies give non-const access for forward(), which in
    // eval mode under inference mode mutates nothing, so concurrent jobs may share the weights.
    // The prepared conditions are this job's own.
    model::Ccdit ccdit = model.ccdit;
    model::ControlNet controlnet = model.controlnet;
    auto prepared = std::make_shared<model::CcditPrepared>(
        ccdit->prepare(sentence2, words2, wordMask2, latentMask2));
    ccdit->precomputeTimesteps(*prepared, timesteps);
    std::shared_ptr<model::ControlNetPrepared> control;
    if (controlSignal.defined()) {
        const torch::Tensor signal = controlSignal.to(device, dtype);
        control = std::make_shared<model::ControlNetPrepared>(
            controlnet->prepare(sentence2, words2, wordMask2, latentMask2,
                                torch::cat({signal, signal}, 0), controlScale));
        controlnet->precomputeTimesteps(*control, timesteps);
    }
    ConditionedNetwork network;
    network.unknownWords = std::move(cond.unknownWords);
    network.forward = [=](const torch::Tensor& x2Float, const torch::Tensor& t2) mutable {
        const torch::Tensor x2 = x2Float.to(dtype);  // no copy in float32
        if (control) {
            const model::ControlResiduals residuals = controlnet->forward(*control, x2, t2);
            return ccdit->forward(*prepared, x2, t2, &residuals).to(torch::kFloat32);
        }
        return ccdit->forward(*prepared, x2, t2).to(torch::kFloat32);
    };
    return network;
}

}  // namespace come
