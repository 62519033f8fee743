#include "model/mocmae.hpp"
#include "model/masks.hpp"
#include "model/mocmae_loss.hpp"

#include "model_test_util.hpp"

#include <cmath>

using namespace come::model;
using namespace come::model::test;

namespace {

MoCmaeConfig tinyConfig() {
    return modelConfigByName("tiny").mocmae;
}

// Smooth synthetic "motion": per-channel sinusoids of different frequency and phase per clip.
torch::Tensor smoothClips(int64_t batch, int64_t frames, int64_t dims, uint64_t seed) {
    torch::manual_seed(seed);
    const torch::Tensor t = torch::arange(frames, torch::kFloat).reshape({1, frames, 1});
    const torch::Tensor freq = torch::rand({batch, 1, dims}) * 0.3 + 0.05;
    const torch::Tensor phase = torch::rand({batch, 1, dims}) * 6.28;
    const torch::Tensor amp = torch::rand({batch, 1, dims}) + 0.5;
    return amp * torch::sin(t * freq + phase);
}

}  // namespace

TEST(MoCmae, ShapesForVariableLengths) {
    torch::manual_seed(1);
    MoCmae model(tinyConfig());
    model->eval();
    for (const int64_t frames : {4, 28, 64}) {
        const torch::Tensor x = torch::randn({3, frames, 263});
        const torch::Tensor mask = prefixMask({frames, frames / 2 + 1, 1}, frames);
        const MoCmaeEncoding enc = model->encode(x, mask);
        ASSERT_EQ(enc.mean.sizes(), (std::vector<int64_t>{3, frames / 4, 8}));
        EXPECT_FALSE(enc.logVariance.defined());
        EXPECT_EQ(enc.latentMask.sum(1)[1].item<int64_t>(), ((frames / 2 + 1) + 3) / 4);
        const torch::Tensor y = model->decode(enc.mean, enc.latentMask, mask);
        ASSERT_EQ(y.sizes(), x.sizes());
        // Padded frames of the output are exactly zero.
        EXPECT_EQ(y[2].slice(0, 1).abs().max().item<float>(), 0.0f);
        EXPECT_TRUE(torch::isfinite(y).all().item<bool>());
    }
}

TEST(MoCmae, RejectsBadInputsWithNamedErrors) {
    MoCmae model(tinyConfig());
    const auto expectError = [&](const torch::Tensor& x, const torch::Tensor& m,
                                 const std::string& what) {
        try {
            model->encode(x, m);
            ADD_FAILURE() << "no error for " << what;
        } catch (const std::runtime_error& e) {
            EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
        }
    };
    expectError(torch::randn({2, 30, 263}), prefixMask({30, 30}, 30), "motion features");  // 30 % 4
    expectError(torch::randn({2, 68, 263}), prefixMask({68, 68}, 68), "motion features");  // > max
    expectError(torch::randn({2, 32, 262}), prefixMask({32, 32}, 32), "motion features");
    expectError(torch::randn({2, 32, 263}), torch::ones({2, 32}), "frame mask");  // not bool
    expectError(torch::randn({2, 32, 263}), prefixMask({32}, 32), "frame mask");
}

// Convolutions see padding: the stacks zero padded frames after every layer, so a clip's latent
// and reconstruction do not depend on how much (or what) padding follows it, nor on the batch.
TEST(MoCmae, EncoderAndDecoderArePaddingInvariant) {
    for (const bool symmetric : {false, true}) {
        MoCmaeConfig config = tinyConfig();
        config.decoderTransformerLayers = symmetric ? 1 : 0;
        torch::manual_seed(2);
        MoCmae model(config);
        model->eval();
        const int64_t length = 23;  // not a multiple of 4: the last token covers padding
        const torch::Tensor clip = torch::randn({1, length, 263});
        const auto padded = [&](int64_t total) {
            torch::Tensor x = torch::randn({2, total, 263}) * 100.0;  // garbage in the padding
            x[0].slice(0, 0, length).copy_(clip[0]);
            return x;
        };
        const torch::Tensor x1 = padded(24), x2 = padded(48);
        const torch::Tensor m1 = prefixMask({length, 24}, 24), m2 = prefixMask({length, 48}, 48);
        const MoCmaeEncoding e1 = model->encode(x1, m1), e2 = model->encode(x2, m2);
        const int64_t tokens = (length + 3) / 4;
        ASSERT_EQ(e1.latentMask[0].sum().item<int64_t>(), tokens);
        const torch::Tensor z1 = e1.mean[0].slice(0, 0, tokens),
                            z2 = e2.mean[0].slice(0, 0, tokens);
        EXPECT_GT(z1.abs().max().item<double>(), 1e-3);
        EXPECT_LT(maxAbsDiff(z1, z2), 1e-5);
        // Decoder: same latent, different garbage in the padded tokens.
        const torch::Tensor zPad1 = torch::randn({1, 6, 8}) * 50,
                            zPad2 = torch::randn({1, 12, 8}) * 50;
        zPad1[0].slice(0, 0, tokens).copy_(z1);
        zPad2[0].slice(0, 0, tokens).copy_(z1);
        const torch::Tensor y1 =
            model->decode(zPad1, prefixMask({tokens}, 6), prefixMask({length}, 24));
        const torch::Tensor y2 =
            model->decode(zPad2, prefixMask({tokens}, 12), prefixMask({length}, 48));
        EXPECT_GT(y1.abs().max().item<double>(), 1e-3);
        EXPECT_LT(maxAbsDiff(y1[0].slice(0, 0, length), y2[0].slice(0, 0, length)), 1e-5);
        EXPECT_EQ(y2[0].slice(0, length).abs().max().item<float>(), 0.0f);
    }
}

TEST(MoCmae, HiddenFramesAreTheRatioOfValidFrames) {
    const torch::Tensor mask = prefixMask({64, 40, 7, 1}, 64);
    at::Generator gen = at::detail::createCPUGenerator(7);
    for (const double ratio : {0.1, 0.5, 0.9}) {
        const torch::Tensor hidden = sampleHiddenFrames(mask, ratio, gen);
        EXPECT_FALSE((hidden & mask.logical_not()).any().item<bool>()) << "padding hidden";
        const std::vector<int64_t> lengths{64, 40, 7, 1};
        for (int64_t i = 0; i < 4; ++i) {
            const int64_t expected =
                std::min<int64_t>(std::llround(static_cast<double>(lengths[i]) * ratio),
                                  std::max<int64_t>(lengths[i] - 1, 0));
            EXPECT_EQ(hidden[i].sum().item<int64_t>(), expected) << ratio << " clip " << i;
        }
    }
    // Different draws hide different frames.
    const torch::Tensor a = sampleHiddenFrames(mask, 0.5, gen),
                        b = sampleHiddenFrames(mask, 0.5, gen);
    EXPECT_FALSE(torch::equal(a, b));
}

TEST(MoCmae, TrainingLossesAreFiniteAndTheMaskedBranchSeesTheToken) {
    torch::manual_seed(3);
    MoCmae model(tinyConfig());
    model->train();
    const torch::Tensor x = smoothClips(4, 32, 263, 4);
    const torch::Tensor mask = prefixMask({32, 24, 17, 32}, 32);
    at::Generator gen = at::detail::createCPUGenerator(11);
    const MoCmaeTrainOutput out = model->forwardTrain(x, mask, gen);
    ASSERT_TRUE(out.masked.has_value());
    EXPECT_EQ(out.hiddenFrames.sum().item<int64_t>(), 16 + 12 + 9 + 16);  // round(0.5 L)
    // The masked input differs from x exactly on the hidden frames.
    const torch::Tensor masked = model->applyMaskToken(x, out.hiddenFrames);
    const torch::Tensor changed = (masked != x).any(2);
    EXPECT_TRUE(torch::equal(changed, out.hiddenFrames));
    const MoCmaeLosses l = mocmaeLoss(model->config(), x, mask, out);
    for (const torch::Tensor& t : {l.total, l.reconstruction, l.velocity, l.maskedReconstruction,
                                   l.maskedVelocity, l.contrastive}) {
        EXPECT_TRUE(std::isfinite(t.item<double>()));
        EXPECT_GT(t.item<double>(), 0.0);
    }
    EXPECT_EQ(l.kl.item<double>(), 0.0);
    const double expected = l.reconstruction.item<double>() + 0.5 * l.velocity.item<double>() +
                            l.maskedReconstruction.item<double>() +
                            0.5 * l.maskedVelocity.item<double>() +
                            0.1 * l.contrastive.item<double>();
    EXPECT_NEAR(l.total.item<double>(), expected, 1e-5);
    // InfoNCE over 4 clips is near log(4) when the pooled latents are uninformative, and far
    // smaller when each masked latent equals its full one.
    const torch::Tensor p = torch::randn({4, 8});
    EXPECT_LT(infoNce(p, p, 0.1).item<double>(), 0.1);
    EXPECT_GT(infoNce(p, torch::randn({4, 8}), 10.0).item<double>(), 1.0);
}

TEST(MoCmae, LossesIgnorePaddedFrames) {
    const torch::Tensor a = torch::randn({2, 8, 5}), b = torch::randn({2, 8, 5});
    const torch::Tensor mask = prefixMask({5, 8}, 8);
    const double l1 = maskedSmoothL1(a, b, mask, 1.0).item<double>();
    torch::Tensor a2 = a.clone();
    a2[0].slice(0, 5).fill_(1000.0);
    EXPECT_DOUBLE_EQ(maskedSmoothL1(a2, b, mask, 1.0).item<double>(), l1);
    EXPECT_DOUBLE_EQ(maskedVelocitySmoothL1(a2, b, mask, 1.0).item<double>(),
                     maskedVelocitySmoothL1(a, b, mask, 1.0).item<double>());
}

TEST(MoCmae, AblationVariantsBuildAndTrain) {
    struct Variant {
        const char* name;
        void (*apply)(MoCmaeConfig&);
    };
    const std::vector<Variant> variants{
        {"paper", [](MoCmaeConfig&) {}},
        {"no transformer", [](MoCmaeConfig& c) { c.encoderTransformerLayers = 0; }},
        {"no masking", [](MoCmaeConfig& c) { c.useMasking = false; }},
        {"no contrast", [](MoCmaeConfig& c) { c.useContrastive = false; }},
        {"no masking no contrast",
         [](MoCmaeConfig& c) { c.useMasking = c.useContrastive = false; }},
        {"symmetric", [](MoCmaeConfig& c) { c.decoderTransformerLayers = 1; }},
        {"vae", [](MoCmaeConfig& c) { c.variational = true; }},
    };
    const torch::Tensor x = smoothClips(3, 16, 263, 5);
    const torch::Tensor mask = prefixMask({16, 12, 9}, 16);
    for (const Variant& v : variants) {
        MoCmaeConfig config = tinyConfig();
        v.apply(config);
        torch::manual_seed(6);
        MoCmae model(config);
        model->train();
        const MoCmaeTrainOutput out = model->forwardTrain(x, mask);
        const MoCmaeLosses l = mocmaeLoss(config, x, mask, out);
        EXPECT_TRUE(std::isfinite(l.total.item<double>())) << v.name;
        EXPECT_EQ(out.masked.has_value(), config.useMasking || config.useContrastive) << v.name;
        EXPECT_EQ(l.contrastive.item<double>() > 0.0, config.useContrastive) << v.name;
        EXPECT_EQ(l.kl.item<double>() > 0.0, config.variational) << v.name;
        if (config.variational) {
            EXPECT_TRUE(out.full.encoding.logVariance.defined());
        }
        l.total.backward();
        // The mask token is only used by the masking branch; everything else always gets grads.
        for (const auto& p : model->named_parameters(true)) {
            if (p.key() == "mask_token" && !config.useMasking) continue;
            ASSERT_TRUE(p.value().grad().defined()) << v.name << ": " << p.key();
            EXPECT_GT(p.value().grad().norm().item<double>(), 0.0) << v.name << ": " << p.key();
        }
    }
}

TEST(MoCmae, VariationalEncodingIsDeterministicInEval) {
    MoCmaeConfig config = tinyConfig();
    config.variational = true;
    torch::manual_seed(8);
    MoCmae model(config);
    const torch::Tensor x = smoothClips(2, 16, 263, 9);
    const torch::Tensor mask = prefixMask({16, 16}, 16);
    model->train();
    const auto a = model->forwardTrain(x, mask), b = model->forwardTrain(x, mask);
    EXPECT_GT(maxAbsDiff(a.full.latent, b.full.latent), 1e-4);  // sampled
    model->eval();
    const auto c = model->forwardTrain(x, mask), d = model->forwardTrain(x, mask);
    EXPECT_EQ(maxAbsDiff(c.full.latent, d.full.latent), 0.0);
    EXPECT_EQ(maxAbsDiff(c.full.latent, c.full.encoding.mean), 0.0);
}

TEST(MoCmae, OverfitsFourSmoothClips) {
    torch::manual_seed(10);
    MoCmaeConfig config = tinyConfig();
    config.dropout = 0.0;
    MoCmae model(config);
    model->train();
    const torch::Tensor x = smoothClips(4, 32, 263, 12);
    const torch::Tensor mask = prefixMask({32, 28, 24, 20}, 32);
    torch::optim::AdamW optimizer(model->parameters(), torch::optim::AdamWOptions(3e-3));
    at::Generator gen = at::detail::createCPUGenerator(13);
    double first = 0.0, firstRec = 0.0, last = 0.0, lastRec = 0.0;
    const int steps = 40;
    for (int step = 0; step < steps; ++step) {
        optimizer.zero_grad();
        const MoCmaeLosses l = mocmaeLoss(config, x, mask, model->forwardTrain(x, mask, gen));
        l.total.backward();
        optimizer.step();
        if (step == 0) first = l.total.item<double>(), firstRec = l.reconstruction.item<double>();
        last = l.total.item<double>();
        lastRec = l.reconstruction.item<double>();
    }
    std::printf("MoCMAE overfit: total %.4f -> %.4f, reconstruction %.4f -> %.4f in %d steps\n",
                first, last, firstRec, lastRec, steps);
    EXPECT_LT(lastRec, 0.3 * firstRec);
    EXPECT_LT(last, 0.5 * first);
}
