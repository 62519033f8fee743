// Multistep consistency sampling (diffusion/lcm): the grid and the steps chosen from it, the
// boundary coefficients, one step's clean estimate and its re-noising, and refusals.
#include <gtest/gtest.h>

#include <cmath>

#include "diffusion/lcm.hpp"
#include "diffusion/sampler.hpp"

using namespace come::diffusion;

namespace {

SamplerConfig lcmConfig(int64_t steps, int64_t interval = 100) {
    SamplerConfig c;
    c.kind = SamplerKind::Lcm;
    c.steps = steps;
    c.consistencyInterval = interval;
    return c;
}

// The exact v-prediction for data concentrated on x0: v = (alpha x_t - x0) / sigma.
Denoiser pointMassModel(const torch::Tensor& x0, int* calls) {
    auto schedule = std::make_shared<NoiseSchedule>();
    return [schedule, x0, calls](const torch::Tensor& x, const torch::Tensor& t) {
        ++*calls;
        const auto step = static_cast<int64_t>(t[0].item<double>());
        return (x * schedule->alpha(step) - x0) / schedule->sigma(step);
    };
}

}  // namespace

TEST(Lcm, StepsAreGridPointsEvenlyFromTheTop) {
    EXPECT_EQ(consistencyGrid(1000, 100),
              (std::vector<int64_t>{99, 199, 299, 399, 499, 599, 699, 799, 899, 999}));
    EXPECT_EQ(consistencyGrid(1000, 1000), (std::vector<int64_t>{999}));
    const auto timesteps = [](int64_t steps) {
        return makeScheduler(lcmConfig(steps))->timesteps();
    };
    EXPECT_EQ(timesteps(1), (std::vector<double>{999}));
    EXPECT_EQ(timesteps(2), (std::vector<double>{999, 499}));
    EXPECT_EQ(timesteps(3), (std::vector<double>{999, 699, 399}));
    EXPECT_EQ(timesteps(4), (std::vector<double>{999, 799, 499, 299}));
    EXPECT_EQ(timesteps(10),
              (std::vector<double>{999, 899, 799, 699, 599, 499, 399, 299, 199, 99}));
    EXPECT_EQ(makeScheduler(lcmConfig(3, 50))->timesteps(), (std::vector<double>{999, 699, 349}));
}

TEST(Lcm, BoundaryCoefficientsMeetTheDataAtZero) {
    const ConsistencyBoundary zero = consistencyBoundary(0.0);
    EXPECT_DOUBLE_EQ(zero.skip, 1.0);
    EXPECT_DOUBLE_EQ(zero.out, 0.0);
    const ConsistencyBoundary low = consistencyBoundary(99.0);
    EXPECT_LT(low.skip, 3e-7);
    EXPECT_GT(low.out, 1.0 - 1e-6);
    // sigma_data^2 / (s^2 + sigma_data^2) with s = 10 t: 0.5 at t = 0.05.
    EXPECT_NEAR(consistencyBoundary(0.05).skip, 0.5, 1e-12);
}

TEST(Lcm, EachStepTakesTheCleanEstimateAndNoisesItToTheNextTimestep) {
    const torch::Tensor x0 =
        0.5 * torch::sin(torch::arange(24, torch::kFloat32)).reshape({2, 3, 4});
    const NoiseSchedule schedule;
    int calls = 0;
    Trace trace;
    const torch::Tensor noise = torch::randn({2, 3, 4});
    const torch::Tensor out =
        sample(lcmConfig(3), pointMassModel(x0, &calls), noise, generatorNoise(7), {}, &trace);
    EXPECT_EQ(calls, 3);
    ASSERT_EQ(trace.steps.size(), 3u);
    const int64_t next[] = {699, 399};
    for (size_t i = 0; i < 3; ++i) {
        const TraceStep& s = trace.steps[i];
        const ConsistencyBoundary c = consistencyBoundary(s.timestep);
        // f = c_skip x + c_out x0: the data, up to c_skip's 1e-7 share of the sample.
        EXPECT_TRUE(torch::allclose(s.x0Pred, s.modelInput * c.skip + x0 * c.out, 1e-5, 1e-6));
        EXPECT_LT((s.x0Pred - x0).abs().max().item<double>(), 1e-4);
        if (i < 2) {
            ASSERT_EQ(s.noise.size(), 1u);  // fresh noise, not the sample's own
            const torch::Tensor expected =
                s.x0Pred * schedule.alpha(next[i]) + s.noise[0] * schedule.sigma(next[i]);
            EXPECT_TRUE(torch::allclose(s.prevSample, expected, 1e-6, 1e-6)) << i;
        } else {
            EXPECT_TRUE(s.noise.empty());
            EXPECT_TRUE(torch::equal(s.prevSample, s.x0Pred));
        }
    }
    EXPECT_TRUE(torch::equal(out, trace.steps.back().prevSample));
    // The same seed gives the same sample; another seed other re-noising.
    int again = 0;
    EXPECT_TRUE(torch::equal(
        out, sample(lcmConfig(3), pointMassModel(x0, &again), noise, generatorNoise(7))));
    Trace other;
    sample(lcmConfig(3), pointMassModel(x0, &again), noise, generatorNoise(8), {}, &other);
    EXPECT_FALSE(torch::equal(other.steps[0].prevSample, trace.steps[0].prevSample));
}

TEST(Lcm, OneStepDrawsNoNoise) {
    EXPECT_FALSE(lcmConfig(1).stochastic());
    EXPECT_TRUE(lcmConfig(2).stochastic());
    const torch::Tensor x0 = torch::full({1, 2, 3}, 0.25);
    int calls = 0;
    // No noise source: a one-step sample needs none.
    const torch::Tensor out =
        sample(lcmConfig(1), pointMassModel(x0, &calls), torch::randn({1, 2, 3}));
    EXPECT_LT((out - x0).abs().max().item<double>(), 1e-5);
}

TEST(Lcm, RefusesStepsPastItsGridAndIntervalsThatDoNotDivideTheSchedule) {
    EXPECT_THROW(makeScheduler(lcmConfig(11)), std::invalid_argument);
    EXPECT_THROW(makeScheduler(lcmConfig(2, 300)), std::invalid_argument);
    EXPECT_THROW(makeScheduler(lcmConfig(2, 0)), std::invalid_argument);
    EXPECT_THROW(consistencyGrid(1000, 1001), std::invalid_argument);
    EXPECT_EQ(parseSamplerKind("lcm"), SamplerKind::Lcm);
    EXPECT_EQ(samplerKindName(SamplerKind::Lcm), "lcm");
}
