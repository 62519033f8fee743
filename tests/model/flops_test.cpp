#include "model/flops.hpp"
#include "model/ccdit.hpp"
#include "model/controlnet.hpp"
#include "model/mocmae.hpp"

#include <gtest/gtest.h>

using namespace come::model;

namespace {

// 2 x (weights of all matrix products) per token: a lower bound of the FLOPs of a token-wise
// network, which the analytic count must reach and only exceed by the attention terms.
int64_t matrixWeights(torch::nn::Module& m, const std::string& prefix) {
    int64_t n = 0;
    for (const auto& p : m.named_parameters())
        // AdaLN regressors run once per clip, not per token: left out of the bound.
        if (p.key().rfind(prefix, 0) == 0 && p.value().dim() >= 2 &&
            p.key().find("adaln") == std::string::npos)
            n += p.value().numel();
    return n;
}

}  // namespace

TEST(Flops, ReportForPaperAndEmbeddedConfigs) {
    const int64_t frames = 196, tokens = 49, words = 20;
    for (const char* name : {"paper", "embedded"}) {
        const ModelConfig c = modelConfigByName(name);
        const double enc = mocmaeEncoderFlops(c.mocmae, frames);
        const double dec = mocmaeDecoderFlops(c.mocmae, frames);
        const double den = ccditFlops(c.ccdit, tokens, words);
        const double ctl = controlNetFlops(c.ccdit, c.controlnet, tokens, words);
        std::printf(
            "%s per forward at %lld frames / %lld words: encoder %.3f GFLOP, decoder %.3f GFLOP, "
            "ccDIT %.3f GFLOP, ControlNet %.3f GFLOP; 10 steps + CFG + decode %.3f GFLOP\n",
            name, static_cast<long long>(frames), static_cast<long long>(words), enc / 1e9,
            dec / 1e9, den / 1e9, ctl / 1e9, (20 * den + dec) / 1e9);
        EXPECT_GT(dec, enc * 0.1);
        // The ControlNet costs about one ccDIT trunk.
        EXPECT_GT(ctl, 0.8 * den);
        EXPECT_LT(ctl, 1.5 * den);
    }
    // Parameter bounds on the embedded models (the paper's take seconds to initialise; their
    // counts: MoCMAE 30.5 M, ccDIT 69.5 M, ControlNet 71.8 M).
    const ModelConfig c = modelConfigByName("embedded");
    MoCmae mocmae(c.mocmae);
    Ccdit ccdit(c.ccdit);
    ControlNet control(c.ccdit, c.controlnet);
    std::printf(
        "embedded: MoCMAE %.2f M params (encoder %.2f M, decoder %.2f M), ccDIT %.2f M, "
        "ControlNet %.2f M\n",
        parameterCount(*mocmae) / 1e6, parameterCount(*mocmae->encoder()) / 1e6,
        parameterCount(*mocmae->decoder()) / 1e6, parameterCount(*ccdit) / 1e6,
        parameterCount(*control) / 1e6);
    // ccDIT: every weight matrix of the blocks is applied to every latent token (cross
    // attention's k/v to the words instead), plus attention products.
    const double den = ccditFlops(c.ccdit, tokens, words);
    const double blockWeights = static_cast<double>(matrixWeights(*ccdit, "blocks."));
    EXPECT_GT(den, 2.0 * blockWeights * (tokens - 1) * 0.9);
    EXPECT_LT(den, 2.0 * blockWeights * (tokens + words) * 1.5);
    EXPECT_GT(mocmaeEncoderFlops(c.mocmae, frames),
              2.0 * matrixWeights(*mocmae->encoder(), "transformer.") * (frames / 4));
}

TEST(Flops, ExactForAOneLayerConvStack) {
    MoCmaeConfig c = modelConfigByName("tiny").mocmae;
    c.resBlocksPerStage = 0;
    c.encoderTransformerLayers = 0;
    c.downsampleLayers = 1;
    c.maxFrames = 8;
    // conv_in 8x263x32x3, down 4x32x32x4, proj 4x32x8: all x2.
    EXPECT_DOUBLE_EQ(mocmaeEncoderFlops(c, 8),
                     2.0 * (8.0 * 263 * 32 * 3 + 4.0 * 32 * 32 * 4 + 4.0 * 32 * 8));
    EXPECT_THROW(mocmaeEncoderFlops(c, 7), std::runtime_error);
}
