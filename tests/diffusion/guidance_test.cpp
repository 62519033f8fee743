// Classifier-free guidance: one batched forward per step, v = v_u + s (v_c - v_u).
#include <gtest/gtest.h>

#include "diffusion/guidance.hpp"
#include "diffusion/sampler.hpp"

using namespace come::diffusion;

namespace {
// Rows [0, B) conditional (x * 2 + 1), rows [B, 2B) unconditional (x * 3); records each call.
struct FakeModel {
    int calls = 0;
    std::vector<int64_t> batches;
    torch::Tensor operator()(const torch::Tensor& x2, const torch::Tensor& t2) {
        ++calls;
        batches.push_back(x2.size(0));
        EXPECT_EQ(t2.size(0), x2.size(0));
        const int64_t b = x2.size(0) / 2;
        EXPECT_TRUE(torch::equal(x2.narrow(0, 0, b), x2.narrow(0, b, b)));
        EXPECT_TRUE(torch::equal(t2.narrow(0, 0, b), t2.narrow(0, b, b)));
        return torch::cat({x2.narrow(0, 0, b) * 2 + 1, x2.narrow(0, b, b) * 3}, 0);
    }
};
}  // namespace

TEST(Guidance, FormulaAndOneBatchedCall) {
    auto fake = std::make_shared<FakeModel>();
    const Denoiser d = guided(
        [fake](const torch::Tensor& x, const torch::Tensor& t) { return (*fake)(x, t); }, 2.5);
    const torch::Tensor x = torch::randn({3, 4, 2}, torch::kFloat64);
    const torch::Tensor t = torch::full({3}, 500.0f);
    const torch::Tensor v = d(x, t);
    EXPECT_EQ(fake->calls, 1);
    EXPECT_EQ(fake->batches, std::vector<int64_t>{6});
    const torch::Tensor vc = x * 2 + 1, vu = x * 3;
    EXPECT_LT((v - (vu + 2.5 * (vc - vu))).abs().max().item<double>(), 1e-12);
    // Scale 1 is the conditional model, scale 0 the unconditional one.
    EXPECT_LT((guided([fake](auto& a, auto& b) { return (*fake)(a, b); }, 1.0)(x, t) - vc)
                  .abs()
                  .max()
                  .item<double>(),
              1e-12);
    EXPECT_LT((guided([fake](auto& a, auto& b) { return (*fake)(a, b); }, 0.0)(x, t) - vu)
                  .abs()
                  .max()
                  .item<double>(),
              1e-12);
}

TEST(Guidance, OneForwardPerSamplingStep) {
    auto fake = std::make_shared<FakeModel>();
    const Denoiser d = guided(
        [fake](const torch::Tensor& x, const torch::Tensor& t) { return (*fake)(x, t) * 0.1; },
        3.0);
    SamplerConfig config;  // DPM-Solver++ SDE, 10 steps
    const torch::Tensor out = sample(config, d, torch::randn({2, 5, 3}), generatorNoise(7));
    EXPECT_EQ(fake->calls, 10);
    for (int64_t b : fake->batches) EXPECT_EQ(b, 4);
    EXPECT_TRUE(torch::isfinite(out).all().item<bool>());
}

TEST(Guidance, RejectsWrongBatch) {
    const Denoiser d =
        guided([](const torch::Tensor& x, const torch::Tensor&) { return x.narrow(0, 0, 1); }, 2.0);
    EXPECT_THROW(d(torch::zeros({2, 3}), torch::zeros({2})), std::runtime_error);
    EXPECT_THROW(guided({}, 2.0), std::invalid_argument);
}
