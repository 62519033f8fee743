// q_sample, the training targets and the prediction conversions are consistent with each other.
#include <gtest/gtest.h>

#include "diffusion/forward_process.hpp"

using namespace come::diffusion;

namespace {
double maxAbs(const torch::Tensor& a, const torch::Tensor& b) {
    return (a - b).abs().max().item<double>();
}
}  // namespace

TEST(ForwardProcess, QSampleAndVelocityRecoverX0AndNoise) {
    const NoiseSchedule schedule;
    torch::manual_seed(3);
    const auto opts = torch::TensorOptions().dtype(torch::kFloat64);
    const torch::Tensor x0 = torch::randn({6, 4, 5}, opts);
    const torch::Tensor eps = torch::randn({6, 4, 5}, opts);
    const torch::Tensor t = torch::tensor(std::vector<int64_t>{0, 1, 250, 500, 998, 999});
    const torch::Tensor xt = qSample(schedule, x0, eps, t);
    const torch::Tensor v = velocity(schedule, x0, eps, t);
    const AlphaSigma c = alphaSigma(schedule, t, x0);
    // By hand for one sample.
    const double a = std::sqrt(static_cast<double>(schedule.alphaBar(250)));
    const double s = std::sqrt(1.0 - static_cast<double>(schedule.alphaBar(250)));
    EXPECT_LT(maxAbs(xt[2], a * x0[2] + s * eps[2]), 1e-6);
    EXPECT_LT(maxAbs(v[2], a * eps[2] - s * x0[2]), 1e-6);
    // At the zero-SNR end x_t is pure noise and v = -x0.
    EXPECT_LT(maxAbs(xt[5], eps[5]), 1e-15);
    EXPECT_LT(maxAbs(v[5], -x0[5]), 1e-15);

    EXPECT_LT(maxAbs(convertPrediction(PredictionType::V, PredictionType::Sample, v, xt, c), x0),
              1e-12);
    EXPECT_LT(maxAbs(convertPrediction(PredictionType::V, PredictionType::Epsilon, v, xt, c), eps),
              1e-12);
    EXPECT_TRUE(torch::equal(trainingTarget(PredictionType::V, schedule, x0, eps, t), v));
    EXPECT_TRUE(torch::equal(trainingTarget(PredictionType::Epsilon, schedule, x0, eps, t), eps));
    EXPECT_TRUE(torch::equal(trainingTarget(PredictionType::Sample, schedule, x0, eps, t), x0));

    // Round trips away from the zero-SNR end (epsilon -> x0 divides by alpha_t).
    const torch::Tensor t2 = torch::tensor(std::vector<int64_t>{0, 1, 250, 500, 900, 998});
    const torch::Tensor xt2 = qSample(schedule, x0, eps, t2);
    const AlphaSigma c2 = alphaSigma(schedule, t2, x0);
    const torch::Tensor v2 = velocity(schedule, x0, eps, t2);
    EXPECT_LT(
        maxAbs(convertPrediction(PredictionType::Epsilon, PredictionType::V, eps, xt2, c2), v2),
        1e-9);
    EXPECT_LT(maxAbs(convertPrediction(PredictionType::Sample, PredictionType::V, x0, xt2, c2), v2),
              1e-9);
    EXPECT_LT(
        maxAbs(convertPrediction(PredictionType::Sample, PredictionType::Epsilon, x0, xt2, c2),
               eps),
        1e-9);
    EXPECT_LT(
        maxAbs(convertPrediction(PredictionType::Epsilon, PredictionType::Sample, eps, xt2, c2),
               x0),
        1e-9);
}

TEST(ForwardProcess, ValidatesInputs) {
    const NoiseSchedule schedule;
    const torch::Tensor x0 = torch::zeros({2, 3});
    EXPECT_THROW(
        qSample(schedule, x0, torch::zeros({2, 4}), torch::tensor(std::vector<int64_t>{1, 2})),
        std::invalid_argument);
    EXPECT_THROW(qSample(schedule, x0, x0, torch::tensor(std::vector<int64_t>{1, 1000})),
                 std::out_of_range);
    EXPECT_THROW(qSample(schedule, x0, x0, torch::tensor(std::vector<int64_t>{1})),
                 std::invalid_argument);
    EXPECT_THROW(qSample(schedule, x0, x0, torch::tensor(std::vector<float>{1.f, 2.f})),
                 std::invalid_argument);
    EXPECT_EQ(parsePredictionType("v_prediction"), PredictionType::V);
    EXPECT_EQ(parsePredictionType("x0"), PredictionType::Sample);
    EXPECT_THROW(parsePredictionType("noise"), std::invalid_argument);
    // float32 in, float32 out.
    EXPECT_EQ(qSample(schedule, x0, x0, torch::tensor(std::vector<int64_t>{1, 2})).scalar_type(),
              torch::kFloat32);
}
