#include "model/ccdit.hpp"

#include "model/masks.hpp"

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

void CcditImpl::checkInputs(const torch::Tensor& x, const torch::Tensor& t,
                            const torch::Tensor& sentence, const torch::Tensor& words,
                            const torch::Tensor& wordMask, const torch::Tensor& latentMask) const {
    checkRank(x, 3, "ccDIT latent");
    checkFloating(x, "ccDIT latent");
    checkSize(x, 2, config_.latentDim, "ccDIT latent");
    const int64_t b = x.size(0), n = x.size(1);
    if (n < 1 || n > config_.maxLatentTokens)
        throw std::runtime_error("ccDIT latent: " + std::to_string(n) + " tokens; expected 1 to " +
                                 std::to_string(config_.maxLatentTokens));
    checkMask(latentMask, b, n, "ccDIT latent mask");
    checkRank(t, 1, "ccDIT timesteps");
    checkSize(t, 0, b, "ccDIT timesteps");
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

torch::Tensor CcditImpl::embedTokens(const torch::Tensor& x) {
    torch::Tensor h = inputProj_(x);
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

CcditConditioning CcditImpl::embedConditions(const torch::Tensor& t, const torch::Tensor& sentence,
                                             const torch::Tensor& words,
                                             const torch::Tensor& wordMask) {
    CcditConditioning cond;
    cond.condition = timeEmbed_(t);
    if (sentenceEmbed_) cond.condition = cond.condition + sentenceEmbed_(sentence);
    if (wordProj_) {
        cond.words = wordProj_(words);
        cond.wordMask = wordMask;
    }
    return cond;
}

torch::Tensor CcditImpl::runBlocks(const torch::Tensor& tokens, const CcditConditioning& cond,
                                   const torch::Tensor& latentMask, const ControlResiduals* control,
                                   std::vector<torch::Tensor>* blockOutputs) {
    if (control && static_cast<int64_t>(control->blocks.size()) != config_.depth)
        throw std::runtime_error("ccDIT: " + std::to_string(control->blocks.size()) +
                                 " control residuals for " + std::to_string(config_.depth) +
                                 " blocks");
    // In-context (plain DiT) mode runs words and latents as one sequence: words first.
    const int64_t prefix = wordsInContext() ? cond.words.size(1) : 0;
    torch::Tensor h = prefix > 0 ? torch::cat({cond.words, tokens}, 1) : tokens;
    const torch::Tensor mask = prefix > 0 ? torch::cat({cond.wordMask, latentMask}, 1) : latentMask;
    const int64_t total = h.size(1);
    std::vector<torch::Tensor> outputs;
    outputs.reserve(config_.depth);
    for (int64_t j = 0; j < config_.depth; ++j) {
        const int64_t source = skipSource(j);
        if (source >= 0)
            h = skips_[source]->as<torch::nn::LinearImpl>()->forward(
                torch::cat({h, outputs[source]}, 2));
        auto* block = blocks_[j]->as<CcditBlock>();
        h = block->hasCrossAttention()
                ? block->forward(h, cond.condition, mask, cond.words, cond.wordMask)
                : block->forward(h, cond.condition, mask);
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

torch::Tensor CcditImpl::outputHead(const torch::Tensor& hidden, const CcditConditioning& cond,
                                    const torch::Tensor& latentMask) {
    if (!withOutputHead_) throw std::runtime_error("ccDIT: this trunk has no output head");
    const auto m = finalAdaLn_(torch::silu(cond.condition)).chunk(2, 1);
    return maskTokens(outputProj_(modulate(finalNorm_(hidden), m[0], m[1])), latentMask);
}

torch::Tensor CcditImpl::forward(const torch::Tensor& x, const torch::Tensor& t,
                                 const torch::Tensor& sentence, const torch::Tensor& words,
                                 const torch::Tensor& wordMask, const torch::Tensor& latentMask,
                                 const ControlResiduals* control) {
    checkInputs(x, t, sentence, words, wordMask, latentMask);
    const CcditConditioning cond = embedConditions(t, sentence, words, wordMask);
    const torch::Tensor hidden = runBlocks(embedTokens(x), cond, latentMask, control, nullptr);
    return outputHead(hidden, cond, latentMask);
}

}  // namespace come::model
