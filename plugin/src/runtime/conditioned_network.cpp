#include "runtime/conditioned_network.hpp"

#include <stdexcept>

namespace come {

std::pair<torch::Tensor, torch::Tensor> padWords(const torch::Tensor& words,
                                                 const torch::Tensor& mask, int64_t length) {
    const int64_t extra = length - words.size(1);
    if (extra <= 0) return {words, mask};
    return {torch::cat(
                {words, torch::zeros({words.size(0), extra, words.size(2)}, words.options())}, 1),
            torch::cat({mask, torch::zeros({mask.size(0), extra}, mask.options())}, 1)};
}

torch::Tensor lengthMask(const std::vector<int>& lengths, int64_t maxLength) {
    auto mask = torch::zeros({static_cast<int64_t>(lengths.size()), maxLength}, torch::kBool);
    for (size_t i = 0; i < lengths.size(); ++i)
        mask[static_cast<int64_t>(i)].narrow(0, 0, lengths[i]).fill_(true);
    return mask;
}

namespace {

// The text, masks and control signal of the rows, on the model's device and in its precision.
struct RowInputs {
    torch::Tensor sentence, words, wordMask, latentMask, signal;
};

// The prepared networks and one step: the ControlNet's residuals (when there is a signal) into
// `net`'s blocks.
struct PreparedNetworks {
    model::Ccdit net{nullptr};
    model::ControlNet controlnet{nullptr};
    std::shared_ptr<model::CcditPrepared> prepared;
    std::shared_ptr<model::ControlNetPrepared> control;

    torch::Tensor operator()(const torch::Tensor& x, const torch::Tensor& t) {
        if (control) {
            const model::ControlResiduals residuals = controlnet->forward(*control, x, t);
            return net->forward(*prepared, x, t, &residuals);
        }
        return net->forward(*prepared, x, t);
    }
};

PreparedNetworks prepareNetworks(const LoadedModel& model, model::Ccdit net, const RowInputs& in,
                                 const torch::Tensor& guidance, float controlScale,
                                 const std::vector<double>& timesteps) {
    // Module holders are shared pointers: copies give non-const access for forward(), which in
    // eval mode under inference mode mutates nothing, so concurrent jobs may share the weights.
    // The prepared conditions are this job's own.
    PreparedNetworks p;
    p.net = std::move(net);
    p.controlnet = model.controlnet;
    p.prepared = std::make_shared<model::CcditPrepared>(
        p.net->prepare(in.sentence, in.words, in.wordMask, in.latentMask, guidance));
    p.net->precomputeTimesteps(*p.prepared, timesteps);
    if (in.signal.defined()) {
        p.control = std::make_shared<model::ControlNetPrepared>(p.controlnet->prepare(
            in.sentence, in.words, in.wordMask, in.latentMask, in.signal, controlScale));
        p.controlnet->precomputeTimesteps(*p.control, timesteps);
    }
    return p;
}

}  // namespace

ConditionedNetwork conditionNetwork(const LoadedModel& model, const NetworkConditions& c) {
    const int64_t batch = static_cast<int64_t>(c.prompts.size());
    if (batch < 1 || c.tokens.size() != c.prompts.size() ||
        c.guidanceScales.size() != c.prompts.size())
        throw std::invalid_argument(
            "conditionNetwork: one token count and one guidance scale per prompt are needed");
    for (int n : c.tokens)
        if (n < 1 || n > c.maxTokens)
            throw std::invalid_argument("conditionNetwork: a row of " + std::to_string(n) +
                                        " tokens does not fit " + std::to_string(c.maxTokens));
    if (c.controlSignal.defined() && !model.controlnet)
        throw std::invalid_argument("this model has no ControlNet");
    if (c.student && !model.student)
        throw std::invalid_argument("this model has no distilled student (sampler lcm)");
    const torch::Device device = model.placement.device;
    const torch::ScalarType dtype = model.placement.dtype;
    const torch::Tensor latentMask = lengthMask(c.tokens, c.maxTokens).to(device);
    const torch::Tensor scales = torch::tensor(c.guidanceScales);
    const torch::Tensor signal =
        c.controlSignal.defined() ? c.controlSignal.to(device, dtype) : torch::Tensor();

    text::TextEncoding cond = model.textEncoder->encode(c.prompts);
    ConditionedNetwork network;
    network.unknownWords = std::move(cond.unknownWords);
    if (c.student) {
        const RowInputs in{cond.sentence.to(device, dtype), cond.words.to(device, dtype),
                           cond.wordMask.to(device), latentMask, signal};
        auto step = prepareNetworks(model, model.student, in, scales.to(device, dtype),
                                    c.controlScale, c.timesteps);
        network.forward = [step, dtype](const torch::Tensor& x, const torch::Tensor& t) mutable {
            return step(x.to(dtype), t).to(torch::kFloat32);
        };
        return network;
    }

    // The prompts' rows, then the empty prompt's (the unconditional branch).
    text::TextEncoding uncond = model.textEncoder->encode({std::string()});
    const int64_t words = std::max(cond.words.size(1), uncond.words.size(1));
    auto [condWords, condMask] = padWords(cond.words, cond.wordMask, words);
    auto [uncondWords, uncondMask] = padWords(uncond.words, uncond.wordMask, words);
    const RowInputs in{
        torch::cat({cond.sentence, uncond.sentence.expand({batch, -1})}, 0).to(device, dtype),
        torch::cat({condWords, uncondWords.expand({batch, -1, -1})}, 0).to(device, dtype),
        torch::cat({condMask, uncondMask.expand({batch, -1})}, 0).to(device),
        torch::cat({latentMask, latentMask}, 0),
        signal.defined() ? torch::cat({signal, signal}, 0) : signal};
    auto step = prepareNetworks(model, model.ccdit, in, {}, c.controlScale, c.timesteps);
    const torch::Tensor rowScales = scales.view({batch, 1, 1}).to(device);
    network.forward = [step, rowScales, dtype](const torch::Tensor& x,
                                               const torch::Tensor& t) mutable {
        const torch::Tensor x2 = torch::cat({x, x}, 0).to(dtype);  // no copy in float32
        const torch::Tensor out = step(x2, torch::cat({t, t}, 0)).to(torch::kFloat32);
        const int64_t b = x.size(0);
        const torch::Tensor conditional = out.narrow(0, 0, b), unconditional = out.narrow(0, b, b);
        return unconditional + (conditional - unconditional) * rowScales;
    };
    return network;
}

}  // namespace come
