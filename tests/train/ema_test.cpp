#include <gtest/gtest.h>

#include <cmath>

#include "train/ema.hpp"

using come::NamedTensors;
using come::train::Ema;

TEST(Ema, FollowsTheClosedForm) {
    auto w = torch::full({3}, 2.0, torch::kDouble).requires_grad_(true);
    const NamedTensors params{{"w", w}};
    Ema ema(params, 0.999);
    {
        torch::NoGradGuard g;
        w.fill_(5.0);
    }
    // shadow_k = c + (s0 - c) * d^k for a parameter held at c.
    for (int k = 1; k <= 50; ++k) ema.update();
    const double expected = 5.0 + (2.0 - 5.0) * std::pow(0.999, 50);
    EXPECT_NEAR(ema.shadow()[0].second[0].item<double>(), expected, 1e-12);
}

TEST(Ema, MatchesAManualAverageOfAMovingParameter) {
    auto w = torch::zeros({2, 2}, torch::kDouble).requires_grad_(true);
    Ema ema({{"w", w}}, 0.9);
    double manual = 0.0;
    for (int k = 1; k <= 20; ++k) {
        {
            torch::NoGradGuard g;
            w.fill_(static_cast<double>(k));
        }
        ema.update();
        manual = 0.9 * manual + 0.1 * k;
    }
    EXPECT_NEAR(ema.shadow()[0].second[1][1].item<double>(), manual, 1e-12);
}

TEST(Ema, AppliedSwapsInAndRestoresEvenOnErrors) {
    auto w = torch::full({4}, 1.0).requires_grad_(true);
    Ema ema({{"w", w}}, 0.5);
    {
        torch::NoGradGuard g;
        w.fill_(3.0);
    }
    ema.update();  // shadow = 2
    {
        Ema::Applied applied(ema);
        EXPECT_FLOAT_EQ(w[0].item<float>(), 2.0f);
    }
    EXPECT_FLOAT_EQ(w[0].item<float>(), 3.0f);
    try {
        Ema::Applied applied(ema);
        throw std::runtime_error("evaluation failed");
    } catch (const std::runtime_error&) {
    }
    EXPECT_FLOAT_EQ(w[0].item<float>(), 3.0f);
    EXPECT_TRUE(w.requires_grad());
}

TEST(Ema, LoadChecksNamesAndShapes) {
    auto w = torch::zeros({2});
    Ema ema({{"w", w}}, 0.9);
    EXPECT_THROW(ema.load({{"w", torch::zeros({3})}}, "ckpt"), std::runtime_error);
    EXPECT_THROW(ema.load({{"v", torch::zeros({2})}}, "ckpt"), std::runtime_error);
    EXPECT_THROW(ema.load({}, "ckpt"), std::runtime_error);
    ema.load({{"w", torch::full({2}, 7.0)}}, "ckpt");
    EXPECT_FLOAT_EQ(ema.shadow()[0].second[1].item<float>(), 7.0f);
    EXPECT_THROW(Ema({{"w", w}}, 1.0), std::runtime_error);
}
