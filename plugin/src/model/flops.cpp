#include "model/flops.hpp"

#include <stdexcept>

namespace come::model {
namespace {

using F = double;

F conv(F length, F in, F out, F kernel) {
    return 2.0 * length * in * out * kernel;
}
F linear(F tokens, F in, F out) {
    return 2.0 * tokens * in * out;
}
// Self-attention (projections + scores + weighted sum) over n tokens of width w.
F selfAttention(F n, F w) {
    return linear(n, w, w) * 4.0 + 2.0 * (2.0 * n * n * w);
}
F transformerLayer(F n, F w, F ff) {
    return selfAttention(n, w) + linear(n, w, ff) + linear(n, ff, w);
}

void requireFrames(const MoCmaeConfig& c, int64_t frames) {
    const int64_t factor = int64_t{1} << c.downsampleLayers;
    if (frames <= 0 || frames % factor != 0)
        throw std::runtime_error("flops: frames must be a positive multiple of " +
                                 std::to_string(factor));
}

// Trunk of the ccDIT (embeddings and blocks, no head), batch 1.
F ccditTrunkFlops(const CcditConfig& c, F n, F words) {
    const F w = static_cast<F>(c.width);
    const bool useWords = c.useWordCrossAttention;
    const bool inContext = useWords && c.blockType == "dit";
    const bool cross = useWords && !inContext;
    F total = linear(n, static_cast<F>(c.latentDim), w);
    total += linear(1, static_cast<F>(c.timestepFrequencyDim), w) + linear(1, w, w);
    if (c.useSentence) total += linear(1, static_cast<F>(c.sentenceDim), w) + linear(1, w, w);
    if (useWords) total += linear(words, static_cast<F>(c.wordDim), w);
    const F s = inContext ? n + words : n;  // self-attention sequence
    const F chunks = cross ? 9.0 : 6.0;
    F block = linear(1, w, chunks * w) + selfAttention(s, w);
    block += linear(s, w, w * c.mlpMultiplier) + linear(s, w * c.mlpMultiplier, w);
    if (cross)
        block += linear(n, w, w) * 2.0 + linear(words, w, w) * 2.0 + 2.0 * (2.0 * n * words * w);
    total += block * static_cast<F>(c.depth);
    if (c.useSkip) total += linear(s, 2.0 * w, w) * static_cast<F>((c.depth - 1) / 2);
    return total;
}

}  // namespace

double mocmaeEncoderFlops(const MoCmaeConfig& c, int64_t frames) {
    requireFrames(c, frames);
    const F w = static_cast<F>(c.width);
    F t = static_cast<F>(frames);
    F total = conv(t, static_cast<F>(c.inputDim), w, 3);
    for (int64_t s = 0; s < c.downsampleLayers; ++s) {
        t /= 2.0;
        total += conv(t, w, w, 4);
        total += static_cast<F>(c.resBlocksPerStage) * (conv(t, w, w, 3) + conv(t, w, w, 1));
    }
    total +=
        static_cast<F>(c.encoderTransformerLayers) * transformerLayer(t, w, w * c.ffMultiplier);
    total += linear(t, w, static_cast<F>(c.variational ? 2 * c.latentDim : c.latentDim));
    return total;
}

double mocmaeDecoderFlops(const MoCmaeConfig& c, int64_t frames) {
    requireFrames(c, frames);
    const F w = static_cast<F>(c.width);
    F t = static_cast<F>(frames / (int64_t{1} << c.downsampleLayers));
    F total = conv(t, static_cast<F>(c.latentDim), w, 3);
    total +=
        static_cast<F>(c.decoderTransformerLayers) * transformerLayer(t, w, w * c.ffMultiplier);
    for (int64_t s = 0; s < c.downsampleLayers; ++s) {
        total += static_cast<F>(c.resBlocksPerStage) * (conv(t, w, w, 3) + conv(t, w, w, 1));
        t *= 2.0;
        total += conv(t, w, w, 3);
    }
    total += conv(t, w, w, 3) + conv(t, w, static_cast<F>(c.inputDim), 3);
    return total;
}

double ccditFlops(const CcditConfig& c, int64_t tokens, int64_t words) {
    if (tokens <= 0 || words < 0) throw std::runtime_error("flops: bad token or word count");
    const F w = static_cast<F>(c.width);
    const F n = static_cast<F>(tokens);
    return ccditTrunkFlops(c, n, static_cast<F>(words)) + linear(1, w, 2.0 * w) +
           linear(n, w, static_cast<F>(c.latentDim));
}

double controlNetFlops(const CcditConfig& ccdit, const ControlNetConfig& c, int64_t tokens,
                       int64_t words) {
    if (tokens <= 0 || words < 0) throw std::runtime_error("flops: bad token or word count");
    const F w = static_cast<F>(ccdit.width);
    const F h = static_cast<F>(c.hiddenDim);
    const F n = static_cast<F>(tokens);
    F t = n * static_cast<F>(int64_t{1} << c.downsampleLayers);
    F total = conv(t, static_cast<F>(c.controlDim), h, 3);
    for (int64_t i = 0; i < c.downsampleLayers; ++i) {
        t /= 2.0;
        total += conv(t, h, h, 4);
    }
    total += conv(n, h, w, 1);
    total += ccditTrunkFlops(ccdit, n, static_cast<F>(words));
    total += linear(n, w, w) * static_cast<F>(ccdit.depth);
    return total;
}

int64_t parameterCount(const torch::nn::Module& module) {
    int64_t count = 0;
    for (const auto& p : module.parameters(true)) count += p.numel();
    return count;
}

}  // namespace come::model
