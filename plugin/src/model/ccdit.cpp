#include "model/ccdit.hpp"
#include "model/parallel_linear.hpp"

#include "model/masks.hpp"

#include <algorithm>
#include <stdexcept>

namespace come::model {

CcditImpl::CcditImpl(const CcditConfig& config, bool withOutputHead)
    : config_(config), withOutputHead_(withOutputHead) {
    validate(config_);
    const int64_t w = config_.width;
    inputProj_ = register_module("input_proj", torch::nn::Linear(config_.latentDim, w));
    if (config_.positionEmbedding == "learned")
        positionEmbedding_ =
            register_parameter("pos_embed", torch::randn({config_.maxLatentTokens, w}) * 0.02);
    timeEmbed_ = register_module("time_embed", TimestepEmbedder(config_.timestepFrequencyDim, w));
    if (config_.guidanceInput) {
        guidanceEmbed_ =
            register_module("guidance_embed", TimestepEmbedder(config_.timestepFrequencyDim, w));
        guidanceEmbed_->zeroOutput();
    }
    if (config_.useSentence)
        sentenceEmbed_ = register_module("sentence_embed",
                                         Mlp(MlpOptions{config_.sentenceDim, w, w, false, 0.0}));
    if (usesWords())
        wordProj_ = register_module("word_proj", torch::nn::Linear(config_.wordDim, w));
    blocks_ = register_module("blocks", torch::nn::ModuleList());
    const bool cross = usesWords() && !wordsInContext();
    for (int64_t i = 0; i < config_.depth; ++i)
        blocks_->push_back(CcditBlock(
            CcditBlockOptions{w, config_.heads, config_.mlpMultiplier, config_.dropout, cross}));
    skips_ = register_module("skips", torch::nn::ModuleList());
    if (config_.useSkip) {
        numSkips_ = (config_.depth - 1) / 2;
        for (int64_t i = 0; i < numSkips_; ++i) skips_->push_back(torch::nn::Linear(2 * w, w));
    }
    if (withOutputHead_) {
        finalNorm_ = register_module(
            "final_norm",
            torch::nn::LayerNorm(
                torch::nn::LayerNormOptions({w}).elementwise_affine(false).eps(1e-6)));
        finalAdaLn_ = register_module("final_adaln", torch::nn::Linear(w, 2 * w));
        outputProj_ = register_module("output_proj", torch::nn::Linear(w, config_.latentDim));
        zeroParameters(*finalAdaLn_);
        zeroParameters(*outputProj_);
    }
}

int64_t CcditImpl::skipSource(int64_t block) const {
    const int64_t source = config_.depth - 1 - block;
    return (source >= 0 && source < numSkips_) ? source : -1;
}

void CcditImpl::checkConditions(const torch::Tensor& sentence, const torch::Tensor& words,
                                const torch::Tensor& wordMask,
                                const torch::Tensor& latentMask) const {
    checkRank(latentMask, 2, "ccDIT latent mask");
    const int64_t b = latentMask.size(0), n = latentMask.size(1);
    if (n < 1 || n > config_.maxLatentTokens)
        throw std::runtime_error("ccDIT latent: " + std::to_string(n) + " tokens; expected 1 to " +
                                 std::to_string(config_.maxLatentTokens));
    checkMask(latentMask, b, n, "ccDIT latent mask");
    if (config_.useSentence) {
        checkRank(sentence, 2, "ccDIT sentence embedding");
        checkFloating(sentence, "ccDIT sentence embedding");
        checkSize(sentence, 0, b, "ccDIT sentence embedding");
        checkSize(sentence, 1, config_.sentenceDim, "ccDIT sentence embedding");
    }
    if (usesWords()) {
        checkRank(words, 3, "ccDIT word features");
        checkFloating(words, "ccDIT word features");
        checkSize(words, 0, b, "ccDIT word features");
        checkSize(words, 2, config_.wordDim, "ccDIT word features");
        if (words.size(1) < 1 || words.size(1) > config_.maxWords)
            throw std::runtime_error("ccDIT word features: " + std::to_string(words.size(1)) +
                                     " words; expected 1 to " + std::to_string(config_.maxWords));
        checkMask(wordMask, b, words.size(1), "ccDIT word mask");
    }
}

void CcditImpl::checkLatents(const CcditPrepared& prepared, const torch::Tensor& x,
                             const torch::Tensor& t) const {
    checkRank(x, 3, "ccDIT latent");
    checkFloating(x, "ccDIT latent");
    checkSize(x, 0, prepared.batch, "ccDIT latent");
    checkSize(x, 1, prepared.latentMask.size(1), "ccDIT latent");
    checkSize(x, 2, config_.latentDim, "ccDIT latent");
    checkRank(t, 1, "ccDIT timesteps");
    checkSize(t, 0, prepared.batch, "ccDIT timesteps");
}

StackedProjection CcditImpl::stackModulation() const {
    std::vector<torch::Tensor> weights, biases;
    const auto add = [&](const torch::nn::Linear& adaLn, std::vector<int64_t> scaleChunks) {
        weights.push_back(adaLn->weight);
        torch::Tensor bias = adaLn->bias;
        const int64_t w = config_.width;
        // The scales enter as (1 + scale): add the 1 here, once.
        torch::Tensor one = torch::zeros_like(bias);
        for (int64_t c : scaleChunks) one.narrow(0, c * w, w).fill_(1.0);
        biases.push_back(bias + one);
    };
    for (const auto& module : *blocks_) {
        const auto* block = module->as<CcditBlock>();
        add(block->adaLn(), block->hasCrossAttention() ? std::vector<int64_t>{1, 4, 7}
                                                       : std::vector<int64_t>{1, 4});
    }
    if (withOutputHead_) add(finalAdaLn_, {1});
    return {torch::cat(weights), torch::cat(biases)};
}

CcditPrepared CcditImpl::prepare(const torch::Tensor& sentence, const torch::Tensor& words,
                                 const torch::Tensor& wordMask, const torch::Tensor& latentMask,
                                 const torch::Tensor& guidance) {
    checkConditions(sentence, words, wordMask, latentMask);
    CcditPrepared p;
    p.batch = latentMask.size(0);
    p.latentMask = latentMask;
    const torch::ScalarType dtype = inputProj_->weight.scalar_type();
    if (sentenceEmbed_) p.rowCondition = sentenceEmbed_(sentence);
    if (guidanceEmbed_) {
        if (!guidance.defined())
            throw std::runtime_error("ccDIT student: the guidance scales are required");
        checkRank(guidance, 1, "ccDIT guidance scales");
        checkFloating(guidance, "ccDIT guidance scales");
        checkSize(guidance, 0, p.batch, "ccDIT guidance scales");
        // Scaled like timesteps, so the sinusoid's frequencies resolve tenths of a scale.
        const torch::Tensor g = guidanceEmbed_(guidance.to(torch::kFloat) * 100.0);
        p.rowCondition = p.rowCondition.defined() ? p.rowCondition + g : g;
    } else if (guidance.defined()) {
        throw std::runtime_error("ccDIT: guidance scales given to a network without that input");
    }
    torch::Tensor projected;
    if (wordProj_) projected = linear(wordProj_, words);
    if (wordsInContext()) {
        p.words = projected;
        p.wordMask = wordMask;
        p.tokenMask = makeKeyMask(torch::cat({wordMask, latentMask}, 1), dtype);
    } else {
        p.tokenMask = makeKeyMask(latentMask, dtype);
        if (usesWords()) p.wordKeyMask = makeKeyMask(wordMask, dtype);
    }
    p.modulation = stackModulation();
    p.blocks.reserve(static_cast<size_t>(config_.depth));
    for (const auto& module : *blocks_)
        p.blocks.push_back(
            module->as<CcditBlock>()->prepare(wordsInContext() ? torch::Tensor() : projected));
    return p;
}

torch::Tensor CcditImpl::conditionAt(const CcditPrepared& prepared, const torch::Tensor& t) {
    torch::Tensor condition = timeEmbed_(t);
    if (prepared.rowCondition.defined()) condition = condition + prepared.rowCondition;
    return condition;
}

void CcditImpl::precomputeTimesteps(CcditPrepared& prepared, const std::vector<double>& timesteps) {
    prepared.modulationAt.clear();
    const auto steps = static_cast<int64_t>(timesteps.size());
    const int64_t bytes = steps * prepared.batch * prepared.modulation.bias.numel() *
                          static_cast<int64_t>(prepared.modulation.bias.element_size());
    if (steps == 0 || bytes > (int64_t{64} << 20)) return;
    const torch::Device device = prepared.latentMask.device();
    std::vector<float> values(timesteps.begin(), timesteps.end());
    const torch::Tensor t = torch::tensor(values).to(device);
    // (S, 1, w) + (1, B, w): every timestep with every row's sentence.
    torch::Tensor condition = timeEmbed_(t).unsqueeze(1);
    if (prepared.rowCondition.defined())
        condition = condition + prepared.rowCondition.unsqueeze(0);
    else
        condition = condition.expand({steps, prepared.batch, -1});
    const torch::Tensor rows =
        linear(torch::silu(condition), prepared.modulation.weight, prepared.modulation.bias);
    for (int64_t s = 0; s < steps; ++s) prepared.modulationAt.emplace_back(values[s], rows[s]);
}

torch::Tensor CcditImpl::modulation(const CcditPrepared& prepared, const torch::Tensor& t) {
    if (!prepared.modulationAt.empty() && t.is_cpu() && t.scalar_type() == torch::kFloat) {
        const torch::Tensor tc = t.contiguous();
        const float* v = tc.data_ptr<float>();
        const bool uniform = std::all_of(v, v + tc.numel(), [&](float x) { return x == v[0]; });
        if (uniform)
            for (const auto& [timestep, rows] : prepared.modulationAt)
                if (timestep == v[0]) return rows;
    }
    return linear(torch::silu(conditionAt(prepared, t)), prepared.modulation.weight,
                  prepared.modulation.bias);
}

torch::Tensor CcditImpl::embedTokens(const torch::Tensor& x) {
    torch::Tensor h = linear(inputProj_, x);
    const int64_t n = x.size(1);
    if (positionEmbedding_.defined()) {
        h = h + positionEmbedding_.slice(0, 0, n).unsqueeze(0);
    } else {
        const torch::Tensor positions =
            torch::arange(n, torch::TensorOptions().dtype(torch::kFloat).device(x.device()));
        torch::Tensor pe = sinusoidalEmbedding(positions, config_.width - config_.width % 2);
        if (config_.width % 2 != 0) pe = torch::constant_pad_nd(pe, {0, 1});
        h = h + pe.to(h.scalar_type()).unsqueeze(0);
    }
    return h;
}

torch::Tensor CcditImpl::runBlocks(const torch::Tensor& tokens, const torch::Tensor& modulation,
                                   const CcditPrepared& prepared, const ControlResiduals* control,
                                   std::vector<torch::Tensor>* blockOutputs) {
    if (control && static_cast<int64_t>(control->blocks.size()) != config_.depth)
        throw std::runtime_error("ccDIT: " + std::to_string(control->blocks.size()) +
                                 " control residuals for " + std::to_string(config_.depth) +
                                 " blocks");
    // In-context (plain DiT) mode runs words and latents as one sequence: words first.
    const int64_t prefix = wordsInContext() ? prepared.words.size(1) : 0;
    torch::Tensor h = prefix > 0 ? torch::cat({prepared.words, tokens}, 1) : tokens;
    const int64_t total = h.size(1), w = config_.width, b = tokens.size(0);
    const KeyMask* wordMask = usesWords() && !wordsInContext() ? &prepared.wordKeyMask : nullptr;
    std::vector<torch::Tensor> outputs;
    outputs.reserve(config_.depth);
    int64_t offset = 0;  // into the modulation rows
    for (int64_t j = 0; j < config_.depth; ++j) {
        const int64_t source = skipSource(j);
        if (source >= 0)
            h = linear(torch::cat({h, outputs[source]}, 2),
                       skips_[source]->as<torch::nn::LinearImpl>()->weight,
                       skips_[source]->as<torch::nn::LinearImpl>()->bias);
        auto* block = blocks_[j]->as<CcditBlock>();
        const int64_t chunks = block->modulationChunks();
        const torch::Tensor m = modulation.narrow(1, offset, chunks * w).view({b, chunks, 1, w});
        offset += chunks * w;
        h = block->forward(h, m, prepared.tokenMask, prepared.blocks[static_cast<size_t>(j)],
                           wordMask);
        if (control) {
            const torch::Tensor& r = control->blocks[j];
            if (r.sizes() != tokens.sizes())
                throw std::runtime_error("ccDIT: control residual " + std::to_string(j) +
                                         " does not match the latent tokens' shape");
            h = prefix > 0 ? torch::cat({h.slice(1, 0, prefix), h.slice(1, prefix, total) + r}, 1)
                           : h + r;
        }
        outputs.push_back(h);
        if (blockOutputs) blockOutputs->push_back(h.slice(1, prefix, total));
    }
    return h.slice(1, prefix, total);
}

torch::Tensor CcditImpl::outputHead(const torch::Tensor& hidden, const torch::Tensor& modulation,
                                    const CcditPrepared& prepared) {
    if (!withOutputHead_) throw std::runtime_error("ccDIT: this trunk has no output head");
    const int64_t w = config_.width;
    const torch::Tensor m =
        modulation.narrow(1, modulation.size(1) - 2 * w, 2 * w).view({hidden.size(0), 2, 1, w});
    return maskTokens(
        linear(outputProj_, modulatePlusOne(finalNorm_(hidden), m.select(1, 0), m.select(1, 1))),
        prepared.latentMask);
}

torch::Tensor CcditImpl::forward(const CcditPrepared& prepared, const torch::Tensor& x,
                                 const torch::Tensor& t, const ControlResiduals* control) {
    checkLatents(prepared, x, t);
    const torch::Tensor m = modulation(prepared, t);
    const torch::Tensor hidden = runBlocks(embedTokens(x), m, prepared, control, nullptr);
    return outputHead(hidden, m, prepared);
}

torch::Tensor CcditImpl::forward(const torch::Tensor& x, const torch::Tensor& t,
                                 const torch::Tensor& sentence, const torch::Tensor& words,
                                 const torch::Tensor& wordMask, const torch::Tensor& latentMask,
                                 const ControlResiduals* control) {
    return forward(prepare(sentence, words, wordMask, latentMask), x, t, control);
}

}  // namespace come::model
