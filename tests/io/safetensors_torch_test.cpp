// safetensors <-> LibTorch: every dtype round-trips bit-exactly, half types widen on request,
// non-contiguous tensors are stored densely, and unsupported types are refused by name.
#include <gtest/gtest.h>

#include "support/shared_dir.hpp"
#include "tensor/safetensors_torch.hpp"

namespace {

TEST(SafetensorsTorch, RoundTripsEveryDtype) {
    torch::manual_seed(3);
    const auto base = torch::randn({3, 5}, torch::kFloat64) * 100;
    come::NamedTensors tensors{
        {"f64", base},
        {"f32", base.to(torch::kFloat32)},
        {"f16", base.to(torch::kFloat16)},
        {"bf16", base.to(torch::kBFloat16)},
        {"i64", base.to(torch::kInt64)},
        {"i32", base.to(torch::kInt32)},
        {"i16", base.to(torch::kInt16)},
        {"i8", base.clamp(-128, 127).to(torch::kInt8)},
        {"u8", base.abs().clamp(0, 255).to(torch::kUInt8)},
        {"bool", base > 0},
        {"transposed", base.to(torch::kFloat32).t()},  // non-contiguous
        {"scalar", torch::tensor(2.5f).reshape({})},
        {"empty", torch::zeros({0, 4})},
    };
    const auto dir = come::test::scratchDir("torch");
    const auto path = dir / "all.safetensors";
    come::saveTensors(path, tensors, {{"format", "pt"}});

    const auto raw = come::loadTensorsWithMetadata(path, /*widenToFloat32=*/false);
    EXPECT_EQ(raw.metadata.at("format"), "pt");
    ASSERT_EQ(raw.tensors.size(), tensors.size());
    for (const auto& [name, tensor] : tensors) {
        const auto& back = raw.tensors.at(name);
        EXPECT_EQ(back.scalar_type(), tensor.scalar_type()) << name;
        EXPECT_EQ(back.sizes(), tensor.sizes()) << name;
        EXPECT_TRUE(torch::equal(back, tensor)) << name;
    }
    const auto widened = come::loadTensors(path);
    EXPECT_EQ(widened.at("f16").scalar_type(), torch::kFloat32);
    EXPECT_EQ(widened.at("bf16").scalar_type(), torch::kFloat32);
    EXPECT_EQ(widened.at("f64").scalar_type(), torch::kFloat64);
    EXPECT_TRUE(torch::equal(widened.at("f16"), tensors[2].second.to(torch::kFloat32)));
}

TEST(SafetensorsTorch, StoreHalfNarrowsOnlyFloats) {
    const auto dir = come::test::scratchDir("half");
    const auto w = torch::linspace(-2, 2, 12).reshape({3, 4});
    come::saveTensors(dir / "h.safetensors", {{"w", w}, {"ids", torch::arange(4)}}, {}, true);
    const auto file = come::io::SafetensorsFile::open(dir / "h.safetensors");
    EXPECT_EQ(file.at("w").dtype, come::io::DType::F16);
    EXPECT_EQ(file.at("ids").dtype, come::io::DType::I64);
    const auto back = come::loadTensors(dir / "h.safetensors");
    EXPECT_LT((back.at("w") - w).abs().max().item<float>(), 1e-3f);
}

TEST(SafetensorsTorch, RefusesUnsupportedAndDuplicate) {
    const auto dir = come::test::scratchDir("refuse");
    try {
        come::saveTensors(dir / "c.safetensors",
                          {{"complex", torch::zeros({2}, torch::kComplexFloat)}});
        FAIL() << "stored a complex tensor";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("complex"), std::string::npos) << e.what();
    }
    EXPECT_THROW(come::saveTensors(dir / "d.safetensors",
                                   {{"a", torch::zeros({2})}, {"a", torch::ones({2})}}),
                 std::runtime_error);
    EXPECT_THROW(come::saveTensors(dir / "u.safetensors", {{"a", torch::Tensor()}}),
                 std::runtime_error);
    EXPECT_FALSE(std::filesystem::exists(dir / "d.safetensors"));
}

}  // namespace
