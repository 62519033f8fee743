#include <gtest/gtest.h>

#include <cmath>

#include "train/lr_schedule.hpp"

using come::train::learningRate;
using come::train::LrSchedule;

TEST(LrSchedule, LinearWarmupReachesThePeak) {
    const LrSchedule s{1e-4, 100, 1000, 0.01};
    EXPECT_DOUBLE_EQ(learningRate(s, 0), 1e-6);  // (0 + 1) / 100 of the peak, never 0
    EXPECT_DOUBLE_EQ(learningRate(s, 49), 0.5e-4);
    EXPECT_DOUBLE_EQ(learningRate(s, 99), 1e-4);
    for (int64_t i = 1; i < 100; ++i) EXPECT_GT(learningRate(s, i), learningRate(s, i - 1));
}

TEST(LrSchedule, CosineDecaysToTheFloor) {
    const LrSchedule s{1e-4, 100, 1100, 0.01};
    const double floor = 1e-6;
    EXPECT_DOUBLE_EQ(learningRate(s, 100), 1e-4);  // cosine starts at the peak
    // Half-way through the decay: the mean of peak and floor.
    EXPECT_NEAR(learningRate(s, 600), floor + 0.5 * (1e-4 - floor), 1e-15);
    // A quarter of the way: floor + (peak - floor) * (1 + cos(pi/4)) / 2.
    EXPECT_NEAR(learningRate(s, 350), floor + (1e-4 - floor) * (1 + std::sqrt(0.5)) / 2, 1e-15);
    EXPECT_DOUBLE_EQ(learningRate(s, 1100), floor);
    EXPECT_DOUBLE_EQ(learningRate(s, 5000), floor);  // past the end the floor holds
    for (int64_t i = 101; i <= 1100; ++i) EXPECT_LE(learningRate(s, i), learningRate(s, i - 1));
}

TEST(LrSchedule, NoWarmupAndZeroFloor) {
    const LrSchedule s{2e-3, 0, 10, 0.0};
    EXPECT_DOUBLE_EQ(learningRate(s, 0), 2e-3);
    EXPECT_NEAR(learningRate(s, 5), 1e-3, 1e-18);
    EXPECT_NEAR(learningRate(s, 10), 0.0, 1e-18);
}

TEST(LrSchedule, RejectsBadValues) {
    EXPECT_THROW((LrSchedule{0.0, 10, 100, 0.1}.validate()), std::runtime_error);
    EXPECT_THROW((LrSchedule{NAN, 10, 100, 0.1}.validate()), std::runtime_error);
    EXPECT_THROW((LrSchedule{1e-4, -1, 100, 0.1}.validate()), std::runtime_error);
    EXPECT_THROW((LrSchedule{1e-4, 10, 0, 0.1}.validate()), std::runtime_error);
    EXPECT_THROW((LrSchedule{1e-4, 10, 100, 1.5}.validate()), std::runtime_error);
    EXPECT_NO_THROW((LrSchedule{1e-4, 10, 100, 0.1}.validate()));
}
