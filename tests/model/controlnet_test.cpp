#include "model/controlnet.hpp"
#include "model/masks.hpp"

#include "model_test_util.hpp"

using namespace come::model;
using namespace come::model::test;

namespace {

struct Fixture {
    ModelConfig config = modelConfigByName("tiny");
    Ccdit ccdit{nullptr};
    torch::Tensor x, t, sentence, words, wordMask, latentMask, control;

    explicit Fixture(uint64_t seed, int64_t batch = 2, int64_t tokens = 9) {
        torch::manual_seed(seed);
        ccdit = Ccdit(config.ccdit);
        perturbZeroParameters(*ccdit);  // a "trained" denoiser: non-trivial outputs
        ccdit->eval();
        const CcditConfig& c = config.ccdit;
        x = torch::randn({batch, tokens, c.latentDim});
        t = torch::randint(0, 1000, {batch}, torch::kLong);
        sentence = torch::randn({batch, c.sentenceDim});
        words = torch::randn({batch, 6, c.wordDim});
        wordMask = prefixMask(std::vector<int64_t>(batch, 4), 6);
        std::vector<int64_t> lengths(batch, tokens);
        lengths.back() = tokens - 3;
        latentMask = prefixMask(lengths, tokens);
        const torch::Tensor pelvis = torch::randn({batch, tokens * 4, 3});
        const torch::Tensor constrained = torch::rand({batch, tokens * 4}) < 0.3;
        control = makeControlSignal(pelvis, constrained);
    }
    torch::Tensor denoise(const ControlResiduals* r = nullptr) {
        return ccdit->forward(x, t, sentence, words, wordMask, latentMask, r);
    }
    ControlResiduals residuals(ControlNet& net, const torch::Tensor& c, double scale = 1.0) {
        return net->forward(x, t, sentence, words, wordMask, latentMask, c, scale);
    }
};

}  // namespace

TEST(ControlNet, AtInitialisationTheControlledOutputEqualsCcdit) {
    Fixture f(1);
    ControlNet net = makeControlNet(f.ccdit, f.config.controlnet);
    net->eval();
    const ControlResiduals r = f.residuals(net, f.control);
    ASSERT_EQ(static_cast<int64_t>(r.blocks.size()), f.config.ccdit.depth);
    for (const auto& b : r.blocks) EXPECT_EQ(b.sizes(), (std::vector<int64_t>{2, 9, 32}));
    const torch::Tensor plain = f.denoise();
    EXPECT_GT(plain.abs().max().item<double>(), 1e-4);
    EXPECT_TRUE(torch::equal(f.denoise(&r), plain));
    // The trunk is an exact copy of the ccDIT's.
    const auto source = f.ccdit->named_parameters();
    int trunkParameters = 0;
    for (const auto& p : net->named_parameters()) {
        if (p.key().rfind("trunk.", 0) != 0) continue;
        ++trunkParameters;
        const torch::Tensor* s = source.find(p.key().substr(6));
        ASSERT_NE(s, nullptr) << p.key();
        EXPECT_TRUE(torch::equal(*s, p.value())) << p.key();
    }
    EXPECT_GT(trunkParameters, 10) << "no trunk parameters compared";
    EXPECT_EQ(net->named_parameters().find("trunk.output_proj.weight"), nullptr);
}

TEST(ControlNet, ResidualsFollowTheConstrainedFramesOnlyAndScale) {
    Fixture f(2);
    ControlNet net = makeControlNet(f.ccdit, f.config.controlnet);
    perturbZeroParameters(*net);  // open the zero linears
    net->eval();
    const ControlResiduals r = f.residuals(net, f.control);
    EXPECT_GT(maxAbsDiff(f.denoise(&r), f.denoise()), 1e-5);
    // Changing the trajectory on unconstrained frames changes nothing.
    torch::Tensor noisy = f.control.clone();
    const torch::Tensor free = noisy.select(2, 3) < 0.5;
    noisy.slice(2, 0, 3).masked_scatter_(free.unsqueeze(2).expand({-1, -1, 3}),
                                         torch::randn({free.sum().item<int64_t>() * 3}) * 10);
    ASSERT_FALSE(torch::equal(noisy, f.control));
    const ControlResiduals r2 = f.residuals(net, noisy);
    for (size_t i = 0; i < r.blocks.size(); ++i)
        EXPECT_LT(maxAbsDiff(r.blocks[i], r2.blocks[i]), 1e-6);
    // ... while on constrained frames it does.
    torch::Tensor moved = f.control.clone();
    moved.slice(2, 0, 3).add_(moved.select(2, 3).unsqueeze(2) * 0.5);
    EXPECT_GT(maxAbsDiff(f.residuals(net, moved).blocks.back(), r.blocks.back()), 1e-5);
    // Scale multiplies every residual; scale 0 gives the plain ccDIT.
    const ControlResiduals half = f.residuals(net, f.control, 0.5);
    EXPECT_LT(maxAbsDiff(half.blocks[1] * 2.0, r.blocks[1]), 1e-6);
    const ControlResiduals off = f.residuals(net, f.control, 0.0);
    EXPECT_TRUE(torch::equal(f.denoise(&off), f.denoise()));
    // Padded tokens carry no residual.
    for (const auto& b : r.blocks)
        EXPECT_EQ(maskTokens(b, f.latentMask.logical_not()).abs().max().item<float>(), 0.0f);
}

TEST(ControlNet, PaddingInvariant) {
    Fixture f(3, 1, 6);
    ControlNet net = makeControlNet(f.ccdit, f.config.controlnet);
    perturbZeroParameters(*net);
    net->eval();
    f.latentMask.fill_(true);
    const ControlResiduals r = f.residuals(net, f.control);
    const torch::Tensor y = f.denoise(&r);
    // Same clip with 4 padded tokens (garbage latents, trajectory values and masks there).
    Fixture g(3, 1, 10);
    g.ccdit = f.ccdit;
    g.t = f.t;
    g.sentence = f.sentence;
    g.words = f.words;
    g.wordMask = f.wordMask;
    g.x.slice(1, 0, 6).copy_(f.x);
    g.control.slice(1, 0, 24).copy_(f.control);
    g.latentMask = prefixMask({6}, 10);
    const ControlResiduals rg = g.residuals(net, g.control);
    const torch::Tensor yg = g.denoise(&rg);
    EXPECT_LT(maxAbsDiff(y, yg.slice(1, 0, 6)), 1e-5);
}

TEST(ControlNet, GradientsReachEveryTrainableParameter) {
    Fixture f(4);
    ControlNet net = makeControlNet(f.ccdit, f.config.controlnet);
    perturbZeroParameters(*net);
    net->train();
    for (auto& p : f.ccdit->parameters()) p.set_requires_grad(false);  // frozen denoiser
    const ControlResiduals r = f.residuals(net, f.control);
    const torch::Tensor loss = (f.denoise(&r) - torch::randn_like(f.x)).pow(2).mean();
    loss.backward();
    expectAllGradients(*net);
    for (const auto& p : f.ccdit->parameters()) EXPECT_FALSE(p.grad().defined());
}

TEST(ControlNet, RejectsBadControlAndMismatchedSource) {
    Fixture f(5);
    ControlNet net = makeControlNet(f.ccdit, f.config.controlnet);
    try {
        f.residuals(net, f.control.slice(1, 0, 20));
        ADD_FAILURE() << "no error for a short control signal";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("control signal"), std::string::npos) << e.what();
    }
    CcditConfig other = f.config.ccdit;
    other.width = 16;
    ControlNet wrong(other, f.config.controlnet);
    EXPECT_THROW(wrong->copyFrom(f.ccdit), std::runtime_error);
}

// As the sampler runs it: trunk conditions and the encoded signal prepared once, the AdaLN rows
// of the timesteps computed up front; the residuals are those of the one-shot forward.
TEST(ControlNet, PreparedStepsMatchTheOneShotForward) {
    Fixture f(6, 3);
    ControlNet net = makeControlNet(f.ccdit, f.config.controlnet);
    perturbZeroParameters(*net);
    net->eval();
    ControlNetPrepared prepared =
        net->prepare(f.sentence, f.words, f.wordMask, f.latentMask, f.control, 0.7);
    net->precomputeTimesteps(prepared, {900.0, 42.0});
    for (float step : {42.0f, 300.0f}) {  // 300: not in the table
        f.t = torch::full({3}, step);
        const ControlResiduals once = f.residuals(net, f.control, 0.7);
        const ControlResiduals stepped = net->forward(prepared, f.x, f.t);
        ASSERT_EQ(once.blocks.size(), stepped.blocks.size());
        for (size_t i = 0; i < once.blocks.size(); ++i)
            EXPECT_LT(maxAbsDiff(once.blocks[i], stepped.blocks[i]), 1e-5) << "block " << i;
        EXPECT_GT(once.blocks.back().abs().max().item<double>(), 1e-4);
    }
}
