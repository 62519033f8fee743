#include <gtest/gtest.h>

#include "train/optimizer.hpp"
#include "train/optimizer_state.hpp"
#include "train/rng_state.hpp"

using namespace come::train;

namespace {

struct Net : torch::nn::Module {
    Net() {
        a = register_module("a", torch::nn::Linear(4, 6));
        b = register_module("b", torch::nn::Linear(6, 2));
    }
    torch::Tensor forward(const torch::Tensor& x) { return b(torch::tanh(a(x))); }
    torch::nn::Linear a{nullptr}, b{nullptr};
};

void trainStep(Net& net, torch::optim::AdamW& opt, int64_t seed) {
    auto g = makeCpuGenerator(static_cast<uint64_t>(seed));
    auto x = torch::randn({8, 4}, g);
    opt.zero_grad();
    net.forward(x).pow(2).mean().backward();
    opt.step();
}

}  // namespace

TEST(Optimizer, ClipGradNormScalesToTheLimit) {
    auto a = torch::zeros({2}).requires_grad_(true);
    auto b = torch::zeros({1}).requires_grad_(true);
    a.mutable_grad() = torch::tensor({3.0f, 0.0f});
    b.mutable_grad() = torch::tensor({4.0f});
    EXPECT_DOUBLE_EQ(clipGradNorm({a, b}, 10.0), 5.0);  // under the limit: untouched
    EXPECT_FLOAT_EQ(a.grad()[0].item<float>(), 3.0f);
    EXPECT_DOUBLE_EQ(clipGradNorm({a, b}, 1.0), 5.0);
    EXPECT_NEAR(a.grad()[0].item<float>(), 0.6f, 1e-6);
    EXPECT_NEAR(b.grad()[0].item<float>(), 0.8f, 1e-6);
    EXPECT_NEAR(clipGradNorm({a, b}, 0.0), 1.0, 1e-6);  // 0: only measures
}

TEST(Optimizer, WeightDecayOnlyOnMatrices) {
    Net net;
    auto params = trainableParameters(net);
    ASSERT_EQ(params.size(), 4u);
    auto opt = makeAdamW(params, AdamWConfig{1e-3, 0.9, 0.999, 1e-8, 0.1, false});
    ASSERT_EQ(opt->param_groups().size(), 2u);
    EXPECT_EQ(opt->param_groups()[0].params().size(), 2u);
    auto& vectorOptions =
        static_cast<torch::optim::AdamWOptions&>(opt->param_groups()[1].options());
    EXPECT_EQ(vectorOptions.weight_decay(), 0.0);
    setLearningRate(*opt, 5e-4);
    EXPECT_EQ(opt->param_groups()[1].options().get_lr(), 5e-4);
    EXPECT_THROW(makeAdamW(params, AdamWConfig{1e-3, 1.0}), std::runtime_error);
}

TEST(Optimizer, StateRoundTripContinuesBitExactly) {
    torch::manual_seed(3);
    Net a;
    torch::manual_seed(3);
    Net b;
    auto pa = trainableParameters(a), pb = trainableParameters(b);
    auto oa = makeAdamW(pa, {}), ob = makeAdamW(pb, {});
    for (int s = 0; s < 5; ++s) trainStep(a, *oa, s);
    // Copy weights and exported state into b, as a resume does.
    {
        torch::NoGradGuard g;
        for (size_t i = 0; i < pa.size(); ++i) pb[i].second.copy_(pa[i].second);
    }
    auto state = exportAdamWState(*oa, pa);
    EXPECT_EQ(state.steps.size(), 4u);
    EXPECT_EQ(state.steps.at("a.weight"), 5);
    std::map<std::string, torch::Tensor> tensors;
    for (const auto& [n, t] : state.tensors) tensors[n] = t.clone();
    importAdamWState(*ob, pb, tensors, state.steps, "test");
    for (int s = 5; s < 9; ++s) {
        trainStep(a, *oa, s);
        trainStep(b, *ob, s);
    }
    for (size_t i = 0; i < pa.size(); ++i)
        EXPECT_TRUE(torch::equal(pa[i].second, pb[i].second)) << pa[i].first;
}

TEST(Optimizer, StateImportRejectsMismatches) {
    Net net;
    auto params = trainableParameters(net);
    auto opt = makeAdamW(params, {});
    trainStep(net, *opt, 1);
    auto state = exportAdamWState(*opt, params);
    std::map<std::string, torch::Tensor> tensors;
    for (const auto& [n, t] : state.tensors) tensors[n] = t;
    auto bad = tensors;
    bad["exp_avg.a.weight"] = torch::zeros({1});
    EXPECT_THROW(importAdamWState(*opt, params, bad, state.steps, "ckpt"), std::runtime_error);
    bad = tensors;
    bad.erase("exp_avg_sq.b.bias");
    EXPECT_THROW(importAdamWState(*opt, params, bad, state.steps, "ckpt"), std::runtime_error);
    auto steps = state.steps;
    steps["c.weight"] = 1;
    EXPECT_THROW(importAdamWState(*opt, params, tensors, steps, "ckpt"), std::runtime_error);
    bad = tensors;
    bad["exp_avg.zzz"] = torch::zeros({1});
    EXPECT_THROW(importAdamWState(*opt, params, bad, state.steps, "ckpt"), std::runtime_error);
}
