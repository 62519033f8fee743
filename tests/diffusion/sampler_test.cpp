// The sampling loop: every sampler reaches the data with an exact denoiser, progress and
// cancellation between steps, reproducibility, and input validation.
#include <gtest/gtest.h>

#include <cmath>

#include "diffusion/sampler.hpp"

using namespace come::diffusion;

namespace {

// The exact v-prediction for data concentrated on one point x0: v = (alpha x_t - x0) / sigma,
// with alpha, sigma of the (rounded) timestep on the training schedule.
Denoiser pointMassModel(const torch::Tensor& x0, int* calls = nullptr) {
    auto schedule = std::make_shared<NoiseSchedule>();
    return [schedule, x0, calls](const torch::Tensor& x, const torch::Tensor& t) {
        if (calls) ++*calls;
        const auto step = static_cast<int64_t>(std::nearbyint(t[0].item<double>()));
        const double alphaBar = std::max<double>(schedule->alphaBar(step), std::ldexp(1.0, -24));
        const double a = std::sqrt(alphaBar), s = std::sqrt(1.0 - alphaBar);
        return (x * a - x0.to(x.scalar_type())) / s;
    };
}

SamplerConfig configFor(SamplerKind kind, int64_t steps = 10) {
    SamplerConfig c;
    c.kind = kind;
    c.steps = steps;
    return c;
}

}  // namespace

TEST(Sampler, EverySamplerDenoisesAPointMass) {
    const torch::Tensor x0 =
        0.5 * torch::sin(torch::arange(24, torch::kFloat32)).reshape({2, 3, 4});
    for (SamplerKind kind : {SamplerKind::DpmppSde, SamplerKind::DpmppOde, SamplerKind::Ddim,
                             SamplerKind::Ddpm, SamplerKind::Euler}) {
        for (int64_t steps : {10, 25}) {
            int calls = 0;
            const torch::Tensor noise = torch::randn({2, 3, 4});
            const torch::Tensor out = sample(configFor(kind, steps), pointMassModel(x0, &calls),
                                             noise, generatorNoise(5));
            EXPECT_EQ(calls, steps);
            EXPECT_EQ(out.scalar_type(), torch::kFloat32);
            EXPECT_LT((out - x0).abs().max().item<double>(), 1e-4)
                << samplerKindName(kind) << " " << steps;
        }
    }
}

TEST(Sampler, TraceRecordsEveryStep) {
    const torch::Tensor x0 = torch::full({1, 2, 3}, 0.25);
    Trace trace;
    const torch::Tensor out = sample(configFor(SamplerKind::DpmppSde), pointMassModel(x0),
                                     torch::randn({1, 2, 3}), generatorNoise(1), {}, &trace);
    ASSERT_EQ(trace.steps.size(), 10u);
    EXPECT_EQ(trace.timesteps,
              (std::vector<double>{999, 998, 997, 994, 986, 964, 892, 669, 153, 0}));
    ASSERT_EQ(trace.sigmas.size(), 11u);
    EXPECT_EQ(trace.sigmas.back(), 0.0f);
    EXPECT_EQ(trace.steps[0].solverOrder, 1);
    EXPECT_EQ(trace.steps[5].solverOrder, 2);
    EXPECT_EQ(trace.steps[9].solverOrder, 1);
    for (const auto& s : trace.steps) {
        ASSERT_EQ(s.noise.size(), 1u);
        EXPECT_EQ(s.noise[0].scalar_type(), torch::kFloat32);
    }
    // With a zero final sigma the last step lands exactly on the data prediction.
    EXPECT_TRUE(
        torch::equal(trace.steps.back().prevSample, trace.steps.back().x0Pred.to(torch::kFloat32)));
    EXPECT_TRUE(torch::equal(out, trace.steps.back().prevSample));
}

TEST(Sampler, CancellationStopsBetweenSteps) {
    const torch::Tensor x0 = torch::zeros({1, 4});
    int calls = 0;
    std::vector<int> seen;
    const StepCallback stopAfterThree = [&](int done, int steps) {
        seen.push_back(done);
        EXPECT_EQ(steps, 10);
        return done < 3;
    };
    EXPECT_THROW(sample(configFor(SamplerKind::DpmppOde), pointMassModel(x0, &calls),
                        torch::randn({1, 4}), {}, stopAfterThree),
                 Cancelled);
    EXPECT_EQ(calls, 3);
    EXPECT_EQ(seen, (std::vector<int>{0, 1, 2, 3}));
    calls = 0;
    EXPECT_THROW(sample(configFor(SamplerKind::Ddim), pointMassModel(x0, &calls),
                        torch::randn({1, 4}), {}, [](int, int) { return false; }),
                 Cancelled);
    EXPECT_EQ(calls, 0);
    // A callback that always continues sees 0..steps.
    seen.clear();
    sample(configFor(SamplerKind::Ddim, 4), pointMassModel(x0), torch::randn({1, 4}), {},
           [&](int done, int) {
               seen.push_back(done);
               return true;
           });
    EXPECT_EQ(seen, (std::vector<int>{0, 1, 2, 3, 4}));
}

TEST(Sampler, SameSeedSameSample) {
    const torch::Tensor x0 = torch::zeros({2, 3});
    const torch::Tensor noise = torch::randn({2, 3});
    const Denoiser model = [](const torch::Tensor& x, const torch::Tensor& t) { return 0.3 * x; };
    for (SamplerKind kind : {SamplerKind::DpmppSde, SamplerKind::Ddpm}) {
        const torch::Tensor a = sample(configFor(kind), model, noise, generatorNoise(11));
        const torch::Tensor b = sample(configFor(kind), model, noise, generatorNoise(11));
        const torch::Tensor c = sample(configFor(kind), model, noise, generatorNoise(12));
        EXPECT_TRUE(torch::equal(a, b)) << samplerKindName(kind);
        EXPECT_FALSE(torch::equal(a, c)) << samplerKindName(kind);
    }
}

TEST(Sampler, Validation) {
    const Denoiser model = [](const torch::Tensor& x, const torch::Tensor&) { return x; };
    // Stochastic samplers need noise.
    EXPECT_THROW(sample(configFor(SamplerKind::DpmppSde), model, torch::randn({1, 3})),
                 std::invalid_argument);
    EXPECT_THROW(sample(configFor(SamplerKind::Ddpm), model, torch::randn({1, 3})),
                 std::invalid_argument);
    // A model returning the wrong shape.
    const Denoiser bad = [](const torch::Tensor& x, const torch::Tensor&) { return x.flatten(); };
    EXPECT_THROW(sample(configFor(SamplerKind::Ddim), bad, torch::randn({2, 3})),
                 std::runtime_error);
    EXPECT_THROW(sample(configFor(SamplerKind::Ddim), model, torch::Tensor()),
                 std::invalid_argument);
    SamplerConfig c = configFor(SamplerKind::Ddim, 0);
    EXPECT_THROW(sample(c, model, torch::randn({1, 3})), std::invalid_argument);
    c = configFor(SamplerKind::DpmppOde);
    c.solverOrder = 3;
    EXPECT_THROW(makeScheduler(c), std::invalid_argument);
    // Steps must be taken in order.
    auto scheduler = makeScheduler(configFor(SamplerKind::Ddim));
    const torch::Tensor x = torch::zeros({1, 3});
    EXPECT_THROW(scheduler->step(1, x, x, {}), std::logic_error);
    scheduler->step(0, x, x, {});
    EXPECT_THROW(scheduler->step(0, x, x, {}), std::logic_error);
    EXPECT_EQ(parseSamplerKind("dpmpp-sde"), SamplerKind::DpmppSde);
    EXPECT_EQ(parseSamplerKind("euler"), SamplerKind::Euler);
    EXPECT_THROW(parseSamplerKind("pndm"), std::invalid_argument);
    for (SamplerKind k : {SamplerKind::DpmppSde, SamplerKind::DpmppOde, SamplerKind::Ddim,
                          SamplerKind::Ddpm, SamplerKind::Euler})
        EXPECT_EQ(parseSamplerKind(samplerKindName(k)), k);
}
