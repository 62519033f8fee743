// The training schedule and the inference grids, from facts that hold without reference files.
#include <gtest/gtest.h>

#include <cmath>

#include "diffusion/loss_weighting.hpp"
#include "diffusion/noise_schedule.hpp"
#include "diffusion/timestep_spacing.hpp"

using namespace come::diffusion;

TEST(NoiseSchedule, ZeroTerminalSnrDefault) {
    const NoiseSchedule s;
    ASSERT_EQ(s.size(), 1000);
    EXPECT_EQ(s.betas().scalar_type(), torch::kFloat32);
    EXPECT_EQ(s.betas()[999].item<float>(), 1.0f);
    EXPECT_EQ(s.alphas()[999].item<float>(), 0.0f);
    EXPECT_EQ(s.alphaBar(999), 0.0f);
    EXPECT_EQ(s.snr(999), 0.0);
    EXPECT_EQ(s.alphasCumprodTerminalFloor()[999].item<float>(), std::ldexp(1.0f, -24));
    // The rescale keeps the first alpha_bar: 1 - beta_start.
    EXPECT_NEAR(s.alphaBar(0), 1.0 - 0.00085, 1e-6);
    EXPECT_NEAR(s.snr(0), 1175.44, 0.01);
    for (int64_t t = 1; t < 1000; ++t) ASSERT_LT(s.alphaBar(t), s.alphaBar(t - 1)) << t;
    EXPECT_NEAR(s.alpha(500) * s.alpha(500) + s.sigma(500) * s.sigma(500), 1.0, 1e-12);
    EXPECT_FLOAT_EQ(s.trainSigmas()[999], 4095.999755859375f);
    EXPECT_FLOAT_EQ(s.trainSigmas()[0], 0.029167532920837402f);
    EXPECT_THROW(s.alphaBar(1000), std::out_of_range);
    EXPECT_THROW(s.alphaBar(-1), std::out_of_range);
}

TEST(NoiseSchedule, WithoutRescaleKeepsScaledLinearBetas) {
    NoiseScheduleConfig c;
    c.zeroTerminalSnr = false;
    const NoiseSchedule s(c);
    EXPECT_TRUE(torch::equal(s.betas(), s.betasBeforeRescale()));
    EXPECT_NEAR(s.betas()[0].item<float>(), 0.00085, 1e-9);
    EXPECT_NEAR(s.betas()[999].item<float>(), 0.012, 1e-8);
    EXPECT_GT(s.alphaBar(999), 0.0f);
    EXPECT_TRUE(torch::equal(s.alphasCumprod(), s.alphasCumprodTerminalFloor()));
    c.betaSchedule = BetaSchedule::Linear;
    c.numTrainTimesteps = 10;
    const NoiseSchedule linear(c);
    EXPECT_NEAR(linear.betas()[9].item<float>() - linear.betas()[8].item<float>(),
                (0.012 - 0.00085) / 9, 1e-8);
}

TEST(NoiseSchedule, RejectsBadConfig) {
    NoiseScheduleConfig c;
    c.betaStart = 0.0;
    EXPECT_THROW(NoiseSchedule{c}, std::invalid_argument);
    c = {};
    c.betaEnd = 1.5;
    EXPECT_THROW(NoiseSchedule{c}, std::invalid_argument);
    c = {};
    c.numTrainTimesteps = 1;
    EXPECT_THROW(NoiseSchedule{c}, std::invalid_argument);
    EXPECT_THROW(parseBetaSchedule("cosine"), std::invalid_argument);
}

TEST(LossWeighting, StableMinSnrByHand) {
    const LossWeightConfig stable;  // gamma 4, phi 2
    EXPECT_EQ(lossWeight(stable, 0.0), 0.0);
    EXPECT_DOUBLE_EQ(lossWeight(stable, 1.0), 1.0 / 3.0);
    EXPECT_DOUBLE_EQ(lossWeight(stable, 4.0), 4.0 / 6.0);
    EXPECT_DOUBLE_EQ(lossWeight(stable, 10.0), 4.0 / 12.0);
    LossWeightConfig minSnr{LossWeighting::MinSnr, 4.0, 2.0};
    EXPECT_EQ(lossWeight(minSnr, 0.0), 1.0);
    EXPECT_EQ(lossWeight(minSnr, 2.0), 1.0);
    EXPECT_DOUBLE_EQ(lossWeight(minSnr, 8.0), 0.5);
    EXPECT_EQ(lossWeight({LossWeighting::Uniform, 4.0, 2.0}, 123.0), 1.0);
    EXPECT_THROW(lossWeight(stable, -1.0), std::invalid_argument);
    EXPECT_THROW((LossWeightConfig{LossWeighting::StableMinSnr, 4.0, 0.0}.validate()),
                 std::invalid_argument);
    EXPECT_EQ(parseLossWeighting("stable-min-snr"), LossWeighting::StableMinSnr);
    EXPECT_THROW(parseLossWeighting("snr"), std::invalid_argument);
}

TEST(LossWeighting, TableIsFiniteAtTheZeroSnrEnd) {
    const NoiseSchedule s;
    for (const auto kind :
         {LossWeighting::Uniform, LossWeighting::MinSnr, LossWeighting::StableMinSnr}) {
        const LossWeightConfig c{kind, 4.0, 2.0};
        const torch::Tensor w = lossWeights(c, s.snrTable());
        ASSERT_TRUE(torch::isfinite(w).all().item<bool>()) << lossWeightingName(kind);
        for (int64_t t : {0, 1, 250, 500, 998, 999})
            EXPECT_DOUBLE_EQ(w[t].item<double>(), lossWeight(c, s.snr(t))) << t;
    }
    const torch::Tensor w = lossWeights(LossWeightConfig{}, s.snrTable());
    EXPECT_EQ(w[999].item<double>(), 0.0);
    EXPECT_NEAR(w[0].item<double>(), 4.0 / (s.snr(0) + 2.0), 1e-15);
}

TEST(TimestepSpacing, GridsOfTheReference) {
    const std::vector<int64_t> trailing = discreteTimesteps(TimestepSpacing::Trailing, 1000, 10, 0);
    EXPECT_EQ(trailing, (std::vector<int64_t>{999, 899, 799, 699, 599, 499, 399, 299, 199, 99}));
    const std::vector<int64_t> leading = discreteTimesteps(TimestepSpacing::Leading, 1000, 50, 0);
    ASSERT_EQ(leading.size(), 50u);
    EXPECT_EQ(leading.front(), 980);
    EXPECT_EQ(leading.back(), 0);
    EXPECT_EQ(discreteTimesteps(TimestepSpacing::Leading, 1000, 50, 1).front(), 981);
    const std::vector<int64_t> linspace = discreteTimesteps(TimestepSpacing::Linspace, 1000, 4, 0);
    EXPECT_EQ(linspace, (std::vector<int64_t>{999, 666, 333, 0}));
    EXPECT_EQ(discreteTimesteps(TimestepSpacing::Trailing, 1000, 1000, 0).back(), 0);
    for (int64_t n = 1; n <= 1000; ++n) {
        for (auto spacing :
             {TimestepSpacing::Linspace, TimestepSpacing::Leading, TimestepSpacing::Trailing}) {
            const auto grid = discreteTimesteps(spacing, 1000, n, 0);
            ASSERT_EQ(static_cast<int64_t>(grid.size()), n);
            for (size_t i = 1; i < grid.size(); ++i) ASSERT_LT(grid[i], grid[i - 1]) << n;
        }
    }
    EXPECT_THROW(discreteTimesteps(TimestepSpacing::Leading, 1000, 10, 200), std::invalid_argument);
    EXPECT_THROW(discreteTimesteps(TimestepSpacing::Trailing, 1000, 0, 0), std::invalid_argument);
    EXPECT_THROW(parseTimestepSpacing("uniform"), std::invalid_argument);
}

TEST(TimestepSpacing, KarrasGridAndInverse) {
    const NoiseSchedule s;
    const auto& table = s.trainSigmas();
    const auto k = karrasSigmas(table.front(), table.back(), 10);
    ASSERT_EQ(k.size(), 10u);
    // (max^(1/rho))^rho: the reference's formula, exact to rounding (1e-12 relative), not bit
    // for bit on every libm.
    EXPECT_NEAR(k.front(), table.back(), 1e-12 * table.back());
    EXPECT_NEAR(k.back(), table.front(), 1e-15);
    std::vector<int64_t> t;
    for (double sigma : k)
        t.push_back(
            static_cast<int64_t>(std::nearbyint(sigmaToTimestep(sigma, s.trainLogSigmas()))));
    // The 10-step grid the reference documents (README of golden/diffusion).
    EXPECT_EQ(t, (std::vector<int64_t>{999, 998, 997, 994, 986, 964, 892, 669, 153, 0}));
    // The inverse interpolates: a training sigma maps back to its own timestep.
    for (int64_t i : {0, 1, 17, 500, 998, 999})
        EXPECT_NEAR(sigmaToTimestep(table[static_cast<size_t>(i)], s.trainLogSigmas()), i, 1e-3)
            << i;
    EXPECT_EQ(sigmaToTimestep(1e-6, s.trainLogSigmas()), 0.0);
    EXPECT_EQ(sigmaToTimestep(1e9, s.trainLogSigmas()), 999.0);
}
