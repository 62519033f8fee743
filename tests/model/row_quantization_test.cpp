// int8 row-scaled storage of the shipped ControlNet: a safetensors round trip widens back to
// float32 within half a quantisation step per row; small and integer tensors are untouched;
// broken scale pairs are named errors.
#include <gtest/gtest.h>

#include "support/shared_dir.hpp"
#include "tensor/row_quantization.hpp"

using namespace come;

TEST(RowQuantization, RoundTripThroughSafetensorsWithinHalfAStep) {
    torch::manual_seed(3);
    const auto w = torch::randn({64, 128}) * torch::linspace(0.01, 3.0, 64).unsqueeze(1);
    const auto bias = torch::randn({64});
    const auto steps = torch::arange(10, torch::kLong);
    const auto path = test::scratchDir("row_quantization") / "q.safetensors";
    saveTensors(path, quantizeRows({{"w", w}, {"bias", bias}, {"steps", steps}}));
    const auto raw = loadTensors(path, false);
    EXPECT_EQ(raw.at("w").scalar_type(), torch::kInt8);
    EXPECT_EQ(raw.at("bias").scalar_type(), torch::kHalf);
    const auto back = dequantizeRows(loadTensors(path), path.string());
    EXPECT_EQ(back.size(), 3u);
    EXPECT_EQ(back.count(std::string("w") + kRowScaleSuffix), 0u);
    const auto rowMax = w.abs().amax(1, true);
    const auto err = (back.at("w") - w).abs() / rowMax;
    EXPECT_LE(err.max().item<float>(), 0.5f / 127.0f + 1e-6f);
    EXPECT_TRUE(torch::allclose(back.at("bias"), bias, 1e-3, 1e-3));
    EXPECT_TRUE(torch::equal(back.at("steps"), steps));
}

TEST(RowQuantization, RejectsBrokenScalePairs) {
    std::map<std::string, torch::Tensor> orphan{{std::string("w") + kRowScaleSuffix,
                                                 torch::ones({4})}};
    EXPECT_THROW(dequantizeRows(orphan, "f"), std::runtime_error);
    std::map<std::string, torch::Tensor> wrongRows{
        {"w", torch::zeros({4, 3}, torch::kInt8)},
        {std::string("w") + kRowScaleSuffix, torch::ones({5})}};
    EXPECT_THROW(dequantizeRows(wrongRows, "f"), std::runtime_error);
    std::map<std::string, torch::Tensor> notInt8{
        {"w", torch::zeros({4, 3})}, {std::string("w") + kRowScaleSuffix, torch::ones({4})}};
    EXPECT_THROW(dequantizeRows(notInt8, "f"), std::runtime_error);
    std::map<std::string, torch::Tensor> nan{
        {"w", torch::zeros({2, 3}, torch::kInt8)},
        {std::string("w") + kRowScaleSuffix, torch::tensor({1.0f, NAN})}};
    EXPECT_THROW(dequantizeRows(nan, "f"), std::runtime_error);
}
