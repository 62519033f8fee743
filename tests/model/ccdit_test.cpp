#include "model/ccdit.hpp"
#include "model/attention.hpp"
#include "model/masks.hpp"
#include "model/student.hpp"
#include "tensor/module_state.hpp"

#include "model_test_util.hpp"

using namespace come::model;
using namespace come::model::test;

namespace {

CcditConfig tinyConfig() {
    CcditConfig c = modelConfigByName("tiny").ccdit;
    return c;
}

struct Inputs {
    torch::Tensor x, t, sentence, words, wordMask, latentMask;
};

Inputs randomInputs(const CcditConfig& c, int64_t batch, int64_t tokens, int64_t words) {
    Inputs in;
    in.x = torch::randn({batch, tokens, c.latentDim});
    in.t = torch::randint(0, c.numTrainTimesteps, {batch}, torch::kLong);
    in.sentence = torch::randn({batch, c.sentenceDim});
    in.words = torch::randn({batch, words, c.wordDim});
    std::vector<int64_t> wl, tl;
    for (int64_t b = 0; b < batch; ++b) {
        wl.push_back(std::max<int64_t>(1, words - b));
        tl.push_back(std::max<int64_t>(1, tokens - 2 * b));
    }
    in.wordMask = prefixMask(wl, words);
    in.latentMask = prefixMask(tl, tokens);
    return in;
}

torch::Tensor run(Ccdit& net, const Inputs& in, const ControlResiduals* control = nullptr) {
    return net->forward(in.x, in.t, in.sentence, in.words, in.wordMask, in.latentMask, control);
}

std::vector<std::pair<const char*, CcditConfig>> variants() {
    std::vector<std::pair<const char*, CcditConfig>> v;
    v.emplace_back("ccdit", tinyConfig());
    CcditConfig c = tinyConfig();
    c.useSentence = false;
    v.emplace_back("w/o sentence", c);
    c = tinyConfig();
    c.useWordCrossAttention = false;
    v.emplace_back("w/o word", c);
    c = tinyConfig();
    c.useSkip = false;
    v.emplace_back("w/o skip", c);
    c = tinyConfig();
    c.blockType = "dit";
    v.emplace_back("dit (words in context)", c);
    c = tinyConfig();
    c.positionEmbedding = "learned";
    c.depth = 4;
    v.emplace_back("learned positions, depth 4", c);
    return v;
}

// A block's AdaLN rows (B, chunks, 1, width) from a condition, the 1 added to the scales.
torch::Tensor modulationRows(CcditBlockImpl& block, const torch::Tensor& condition) {
    const int64_t b = condition.size(0), w = condition.size(1), chunks = block.modulationChunks();
    torch::Tensor m =
        torch::linear(torch::silu(condition), block.adaLn()->weight, block.adaLn()->bias)
            .view({b, chunks, 1, w});
    for (int64_t i = 1; i < chunks; i += 3) m.select(1, i).add_(1.0);
    return m;
}

}  // namespace

TEST(Ccdit, FreshNetworkPredictsZeroAndBlocksAreIdentity) {
    torch::manual_seed(1);
    const CcditConfig config = tinyConfig();
    Ccdit net(config);
    net->eval();
    const Inputs in = randomInputs(config, 2, 9, 6);
    EXPECT_EQ(run(net, in).abs().max().item<float>(), 0.0f);  // zero-init head

    CcditBlock block(CcditBlockOptions{32, 2, 2, 0.0, true});
    block->eval();
    const torch::Tensor x = torch::randn({2, 9, 32});
    const torch::Tensor words = torch::randn({2, 6, 32});
    const torch::Tensor cond = torch::randn({2, 32});
    const KeyMask tokenMask = makeKeyMask(in.latentMask, torch::kFloat);
    const KeyMask wordMask = makeKeyMask(in.wordMask, torch::kFloat);
    const auto forward = [&] {
        const torch::Tensor m = modulationRows(*block, cond);
        return block->forward(x, m, tokenMask, block->prepare(words), &wordMask);
    };
    EXPECT_TRUE(torch::equal(forward(), x)) << "AdaLN-Zero block is not the identity at init";
    // ... and only because of the zero gates: perturbed, it changes its input.
    perturbZeroParameters(*block);
    EXPECT_GT(maxAbsDiff(forward(), x), 1e-3);
}

// The block's update written out plainly from its parameters (LayerNorm, matmul-softmax
// attention with masked_fill, LibTorch's GELU), to hold the stacked, prepared implementation to.
TEST(Ccdit, BlockMatchesTheAdaLnZeroFormulaWrittenOut) {
    torch::manual_seed(11);
    torch::NoGradGuard noGrad;  // as in generation: the column-split products (parallel_linear)
    const int64_t w = 32, heads = 4;
    CcditBlock block(CcditBlockOptions{w, heads, 2, 0.0, true});
    block->eval();
    perturbZeroParameters(*block, 0.3);
    const torch::Tensor x = torch::randn({3, 7, w});
    const torch::Tensor words = torch::randn({3, 5, w});
    const torch::Tensor cond = torch::randn({3, w});
    const torch::Tensor tokens = prefixMask({7, 4, 1}, 7), wordMask = prefixMask({5, 2, 0}, 5);
    auto p = block->named_parameters();
    const auto lin = [&](const std::string& n, const torch::Tensor& v) {
        return torch::matmul(v, p[n + ".weight"].t()) + p[n + ".bias"];
    };
    const auto attention = [&](const std::string& n, const torch::Tensor& q,
                               const torch::Tensor& kv, const torch::Tensor& mask) {
        const auto split = [&](const torch::Tensor& v) {
            return v.reshape({3, v.size(1), heads, w / heads}).transpose(1, 2);
        };
        torch::Tensor s =
            torch::matmul(split(lin(n + ".q", q)), split(lin(n + ".k", kv)).transpose(2, 3)) /
            std::sqrt(double(w / heads));
        s = s.masked_fill(mask.logical_not().view({3, 1, 1, -1}), -1e30);
        const torch::Tensor a =
            torch::softmax(s, -1) * mask.any(1).to(torch::kFloat).view({3, 1, 1, 1});
        return lin(
            n + ".out",
            torch::matmul(a, split(lin(n + ".v", kv))).transpose(1, 2).reshape({3, q.size(1), w}));
    };
    const auto ln = [&](const torch::Tensor& v) { return torch::layer_norm(v, {w}, {}, {}, 1e-6); };
    const auto m = lin("adaln", torch::silu(cond)).chunk(9, 1);
    const auto mod = [&](const torch::Tensor& v, int i) {
        return v * (1 + m[i + 1].unsqueeze(1)) + m[i].unsqueeze(1);
    };
    torch::Tensor h = x;
    torch::Tensor a = mod(ln(h), 0);
    h = h + m[2].unsqueeze(1) * attention("self_attn", a, a, tokens);
    h = h + m[5].unsqueeze(1) * attention("cross_attn", mod(ln(h), 3), words, wordMask);
    h = h + m[8].unsqueeze(1) * lin("mlp.fc2", torch::gelu(lin("mlp.fc1", mod(ln(h), 6)), "tanh"));

    const KeyMask tokenKeys = makeKeyMask(tokens, torch::kFloat);
    const KeyMask wordKeys = makeKeyMask(wordMask, torch::kFloat);
    const torch::Tensor y = block->forward(x, modulationRows(*block, cond), tokenKeys,
                                           block->prepare(words), &wordKeys);
    EXPECT_LT(maxAbsDiff(y, h), 1e-5);
}

// What the sampler runs: the conditions prepared once, the AdaLN rows of its timesteps computed
// up front, then one forward per step; the same numbers as the one-shot forward, the ControlNet's
// residuals included.
TEST(Ccdit, PreparedStepsMatchTheOneShotForward) {
    torch::manual_seed(12);
    for (auto [name, config] : variants()) {
        Ccdit net(config);
        net->eval();
        perturbZeroParameters(*net);
        const Inputs in = randomInputs(config, 3, 9, 6);
        CcditPrepared prepared = net->prepare(in.sentence, in.words, in.wordMask, in.latentMask);
        net->precomputeTimesteps(prepared, {999.0, 500.0, 17.0});
        EXPECT_EQ(prepared.modulationAt.size(), 3u) << name;
        for (float step : {999.0f, 17.0f, 250.0f}) {  // 250: not in the table
            const torch::Tensor t = torch::full({3}, step);
            Inputs at = in;
            at.t = t;
            EXPECT_LT(maxAbsDiff(net->forward(prepared, in.x, t), run(net, at)), 1e-5)
                << name << " at t = " << step;
        }
    }
}

TEST(Ccdit, ShapesForVariableLengths) {
    torch::manual_seed(2);
    for (const auto& [name, config] : variants()) {
        Ccdit net(config);
        perturbZeroParameters(*net);
        net->eval();
        for (const int64_t tokens : {1, 7, 16}) {
            const Inputs in = randomInputs(config, 3, tokens, 5);
            const torch::Tensor y = run(net, in);
            ASSERT_EQ(y.sizes(), in.x.sizes()) << name;
            EXPECT_TRUE(torch::isfinite(y).all().item<bool>()) << name;
            // Padded tokens are zero.
            EXPECT_EQ(maskTokens(y, in.latentMask.logical_not()).abs().max().item<float>(), 0.0f);
        }
    }
}

// The outputs on a clip's valid tokens do not depend on the latent padding, the word padding
// (garbage values in both) or the other clips of the batch.
TEST(Ccdit, PaddingInvariantInLatentsAndWords) {
    for (const auto& [name, config] : variants()) {
        torch::manual_seed(3);
        Ccdit net(config);
        perturbZeroParameters(*net);
        net->eval();
        const int64_t tokens = 7, words = 4;
        const Inputs base = randomInputs(config, 1, tokens, words);
        const auto padded = [&](int64_t totalTokens, int64_t totalWords) {
            Inputs in = randomInputs(config, 2, totalTokens, totalWords);
            in.x = in.x * 50;
            in.words = in.words * 50;
            in.x[0].slice(0, 0, tokens).copy_(base.x[0]);
            in.words[0].slice(0, 0, words).copy_(base.words[0]);
            in.sentence[0].copy_(base.sentence[0]);
            in.t[0] = base.t[0];
            in.latentMask[0].fill_(false);
            in.latentMask[0].slice(0, 0, tokens).fill_(true);
            in.wordMask[0].fill_(false);
            in.wordMask[0].slice(0, 0, words).fill_(true);
            return in;
        };
        const torch::Tensor y0 = run(net, base)[0];
        const torch::Tensor y1 = run(net, padded(tokens + 1, words + 3))[0].slice(0, 0, tokens);
        const torch::Tensor y2 = run(net, padded(16, 12))[0].slice(0, 0, tokens);
        EXPECT_GT(y0.abs().max().item<double>(), 1e-4) << name;
        EXPECT_LT(maxAbsDiff(y0, y1), 1e-5) << name;
        EXPECT_LT(maxAbsDiff(y0, y2), 1e-5) << name;
        // The conditions do matter where the configuration uses them.
        Inputs other = base;
        other.words = torch::randn_like(base.words);
        EXPECT_EQ(maxAbsDiff(run(net, other)[0], y0) > 1e-5, config.useWordCrossAttention) << name;
        other = base;
        other.sentence = torch::randn_like(base.sentence);
        EXPECT_EQ(maxAbsDiff(run(net, other)[0], y0) > 1e-5, config.useSentence) << name;
        other = base;
        other.t = (base.t + 300) % config.numTrainTimesteps;
        EXPECT_GT(maxAbsDiff(run(net, other)[0], y0), 1e-5) << name;
    }
}

TEST(Attention, CrossAttentionIgnoresPaddedWordsAndEmptyCaptionsGiveZero) {
    torch::manual_seed(4);
    Attention attention(AttentionOptions{16, 12, 4, 0.0});
    attention->eval();
    const torch::Tensor q = torch::randn({1, 5, 16});
    const torch::Tensor words = torch::randn({1, 3, 12});
    const torch::Tensor padded = torch::cat({words, torch::randn({1, 6, 12}) * 100}, 1);
    const torch::Tensor y0 = attention(q, words, prefixMask({3}, 3));
    const torch::Tensor y1 = attention(q, padded, prefixMask({3}, 9));
    EXPECT_LT(maxAbsDiff(y0, y1), 1e-5);
    // Matches a plain softmax attention computed by hand on the unpadded words.
    const auto params = attention->named_parameters();
    const auto lin = [&](const std::string& n, const torch::Tensor& x) {
        return torch::matmul(x, params[n + ".weight"].t()) + params[n + ".bias"];
    };
    const auto heads = [](const torch::Tensor& x) {
        return x.reshape({1, -1, 4, 4}).transpose(1, 2);
    };
    const torch::Tensor w = torch::softmax(
        torch::matmul(heads(lin("q", q)), heads(lin("k", words)).transpose(2, 3)) / 2.0, -1);
    const torch::Tensor ref =
        lin("out", torch::matmul(w, heads(lin("v", words))).transpose(1, 2).reshape({1, 5, 16}));
    EXPECT_LT(maxAbsDiff(y0, ref), 1e-5);
    // All words masked: the attention contributes nothing (no NaN).
    const torch::Tensor none = attention(q, padded, prefixMask({0}, 9));
    EXPECT_TRUE(torch::isfinite(none).all().item<bool>());
    const torch::Tensor outBias = params["out.bias"];
    EXPECT_LT(maxAbsDiff(none[0], outBias.expand({5, 16})), 1e-6);
}

TEST(Ccdit, GradientsReachEveryParameter) {
    for (const auto& [name, config] : variants()) {
        torch::manual_seed(5);
        Ccdit net(config);
        // Zero-init gates/head would stop every gradient upstream at step 0.
        perturbZeroParameters(*net);
        net->train();
        const Inputs in = randomInputs(config, 3, 16, 6);
        const torch::Tensor target = torch::randn_like(in.x);
        const torch::Tensor loss = (run(net, in) - target).pow(2).mean();
        loss.backward();
        SCOPED_TRACE(name);
        expectAllGradients(*net);
    }
}

TEST(Ccdit, ZeroInitTrainsOutOfIdentity) {
    // Without any perturbation, two optimiser steps open the zero gates: then every parameter
    // receives gradient (the real training situation).
    torch::manual_seed(6);
    const CcditConfig config = tinyConfig();
    Ccdit net(config);
    net->train();
    torch::optim::Adam optimizer(net->parameters(), torch::optim::AdamOptions(1e-2));
    const Inputs in = randomInputs(config, 3, 12, 5);
    const torch::Tensor target = torch::randn_like(in.x);
    for (int step = 0; step < 3; ++step) {
        optimizer.zero_grad();
        (run(net, in) - target).pow(2).mean().backward();
        if (step < 2) optimizer.step();
    }
    expectAllGradients(*net);
}

TEST(Ccdit, RejectsBadInputsWithNamedErrors) {
    const CcditConfig config = tinyConfig();
    Ccdit net(config);
    const Inputs good = randomInputs(config, 2, 5, 4);
    const auto expectError = [&](Inputs in, const std::string& what) {
        try {
            run(net, in);
            ADD_FAILURE() << "no error for " << what;
        } catch (const std::runtime_error& e) {
            EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
        }
    };
    Inputs in = good;
    in.x = torch::randn({2, 5, 7});
    expectError(in, "ccDIT latent");
    in = good;
    in.x = torch::randn({2, 17, 8});
    in.latentMask = prefixMask({17, 17}, 17);
    expectError(in, "ccDIT latent");
    in = good;
    in.t = torch::zeros({3}, torch::kLong);
    expectError(in, "ccDIT timesteps");
    in = good;
    in.sentence = torch::randn({2, 23});
    expectError(in, "ccDIT sentence");
    in = good;
    in.words = torch::randn({2, 4, 19});
    expectError(in, "ccDIT word features");
    in = good;
    in.wordMask = prefixMask({4, 4}, 5);
    expectError(in, "ccDIT word mask");
    in = good;
    in.latentMask = torch::ones({2, 5});
    expectError(in, "ccDIT latent mask");
    ControlResiduals wrong;
    wrong.blocks.resize(2, torch::zeros({2, 5, 32}));
    try {
        run(net, good, &wrong);
        ADD_FAILURE() << "no error for a short residual list";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("control residuals"), std::string::npos);
    }
}

TEST(Ccdit, SkipPairsFollowUVit) {
    CcditConfig config = tinyConfig();
    config.depth = 10;
    Ccdit net(config);
    // Blocks 6..9 take the outputs of blocks 3..0; the middle blocks 4 and 5 take none.
    for (int64_t j = 0; j < 10; ++j) EXPECT_EQ(net->skipSource(j), j >= 6 ? 9 - j : -1) << j;
    config.useSkip = false;
    Ccdit plain(config);
    for (int64_t j = 0; j < 10; ++j) EXPECT_EQ(plain->skipSource(j), -1);
    EXPECT_EQ(plain->named_parameters().find("skips.0.weight"), nullptr);
}

// A distilled student (guidanceInput): copied from its teacher it is the teacher at every
// guidance scale (the new input starts at zero); trained, the scale changes the prediction, and
// the per-step path (with its timestep table) equals a fresh prepare at each step.
TEST(Ccdit, StudentStartsAsItsTeacherAndTakesTheGuidanceScale) {
    torch::manual_seed(21);
    CcditConfig teacherConfig = tinyConfig();
    Ccdit teacher(teacherConfig);
    teacher->eval();
    perturbZeroParameters(*teacher);
    Ccdit student = makeStudent(teacher);
    student->eval();
    EXPECT_TRUE(student->config().guidanceInput);
    const Inputs in = randomInputs(teacherConfig, 3, 9, 6);
    const torch::Tensor reference = run(teacher, in);
    for (float w : {1.0f, 2.5f, 7.0f}) {
        const CcditPrepared p = student->prepare(in.sentence, in.words, in.wordMask, in.latentMask,
                                                 torch::full({3}, w));
        EXPECT_LT(maxAbsDiff(student->forward(p, in.x, in.t.to(torch::kFloat)), reference), 1e-6)
            << "w = " << w;
    }
    perturbZeroParameters(*student);  // the guidance embedding's zero output layer
    const auto predict = [&](const torch::Tensor& w) {
        CcditPrepared p = student->prepare(in.sentence, in.words, in.wordMask, in.latentMask, w);
        student->precomputeTimesteps(p, {999.0});
        return student->forward(p, in.x, torch::full({3}, 999.0f));
    };
    const torch::Tensor low = predict(torch::full({3}, 1.0f));
    const torch::Tensor high = predict(torch::full({3}, 4.0f));
    EXPECT_GT(maxAbsDiff(low, high), 1e-3);
    // Each row hears its own scale.
    const torch::Tensor mixed = predict(torch::tensor({1.0f, 4.0f, 1.0f}));
    EXPECT_LT(maxAbsDiff(mixed[0], low[0]), 1e-5);
    EXPECT_LT(maxAbsDiff(mixed[1], high[1]), 1e-5);
    // The table's rows equal the condition computed at the step.
    CcditPrepared plain =
        student->prepare(in.sentence, in.words, in.wordMask, in.latentMask, torch::full({3}, 4.0f));
    EXPECT_LT(maxAbsDiff(student->forward(plain, in.x, torch::full({3}, 999.0f)), high), 1e-5);
    // A student needs the scales; a teacher refuses them.
    EXPECT_THROW(student->prepare(in.sentence, in.words, in.wordMask, in.latentMask),
                 std::runtime_error);
    EXPECT_THROW(
        student->prepare(in.sentence, in.words, in.wordMask, in.latentMask, torch::full({2}, 1.0f)),
        std::runtime_error);
    EXPECT_THROW(
        teacher->prepare(in.sentence, in.words, in.wordMask, in.latentMask, torch::full({3}, 1.0f)),
        std::runtime_error);
}

// A ccDIT for a wider text encoder (the hybrid: new features appended) started from a narrower
// one: every weight copied, the new inputs' weights zero, so whatever the new features hold the
// network predicts what the narrow one does; a plain copy finds no weight for the text inputs.
TEST(Ccdit, WidenedTextInputsStartAsTheNarrowNetwork) {
    torch::manual_seed(23);
    const CcditConfig narrowConfig = tinyConfig();
    Ccdit narrow(narrowConfig);
    narrow->eval();
    perturbZeroParameters(*narrow);
    CcditConfig wideConfig = narrowConfig;
    wideConfig.sentenceDim += 5;
    wideConfig.wordDim += 7;
    Ccdit wide(wideConfig);
    wide->eval();
    EXPECT_EQ(come::copyMatchingState(*narrow, *wide).size(), 2u);  // sentence_embed, word_proj
    EXPECT_TRUE(come::copyWideningState(*narrow, *wide).empty());
    const Inputs in = randomInputs(narrowConfig, 3, 9, 6);
    Inputs widened = in;
    widened.sentence = torch::cat({in.sentence, torch::randn({3, 5})}, 1);
    widened.words = torch::cat({in.words, torch::randn({3, 6, 7})}, 2);
    EXPECT_LT(maxAbsDiff(run(wide, widened), run(narrow, in)), 1e-5);
    // The new inputs are trainable: with their weights no longer zero they are heard.
    {
        torch::NoGradGuard noGrad;
        for (auto& p : wide->named_parameters())
            if (p.key() == "word_proj.weight")
                p.value().narrow(1, narrowConfig.wordDim, 7).fill_(0.1);
    }
    EXPECT_GT(maxAbsDiff(run(wide, widened), run(narrow, in)), 1e-4);
}
