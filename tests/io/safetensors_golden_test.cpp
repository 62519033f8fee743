// The hand-written golden CLIP tiny text tower file (../shared/golden/clip) parses with exactly the
// tensor names, shapes and dtype its configuration lists, and its data region is covered exactly.
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

#include "io/safetensors.hpp"
#include "support/shared_dir.hpp"

namespace {

TEST(SafetensorsGolden, TinyTowerMatchesItsConfig) {
    COME_REQUIRE_SHARED(weights, "golden/clip/text_tower_tiny.safetensors");
    COME_REQUIRE_SHARED(configPath, "golden/clip/text_tower_tiny_config.json");
    const auto config = nlohmann::json::parse(std::ifstream(configPath));
    const auto file = come::io::SafetensorsFile::open(weights);

    const auto& expected = config.at("tensors");
    ASSERT_EQ(file.tensors().size(), expected.size());
    size_t total = 0;
    for (const auto& [name, shape] : expected.items()) {
        const auto* view = file.find(name);
        ASSERT_NE(view, nullptr) << name;
        EXPECT_EQ(view->dtype, come::io::DType::F32) << name;
        EXPECT_EQ(view->shape, shape.get<std::vector<int64_t>>()) << name;
        total += view->bytes;
    }
    EXPECT_EQ(total + 8 + 3296, std::filesystem::file_size(weights));
    // Storage order is the state_dict order, starting with the token embedding.
    EXPECT_EQ(file.tensors().front().name, "token_embedding.weight");
    EXPECT_EQ(file.tensors().back().name, "text_projection");

    EXPECT_EQ(file.metadata().at("format"), "pt");
    EXPECT_NE(file.metadata().at("source").find("openai/CLIP"), std::string::npos);
    const auto embedded = nlohmann::json::parse(file.metadata().at("config"));
    EXPECT_EQ(embedded.at("transformer_width"), 64);

    // LayerNorm weights of the main file are exactly 1 (initialize_parameters leaves them).
    const auto& ln = file.at("ln_final.weight");
    for (size_t i = 0; i < 64; ++i) {
        float v;
        std::memcpy(&v, ln.data + 4 * i, 4);
        EXPECT_EQ(v, 1.0f);
    }
}

TEST(SafetensorsGolden, BiasedOverridesParse) {
    COME_REQUIRE_SHARED(path, "golden/clip/text_tower_tiny_biased_overrides.safetensors");
    const auto file = come::io::SafetensorsFile::open(path);
    EXPECT_EQ(file.tensors().size(), 14u);
    EXPECT_EQ(file.at("transformer.resblocks.1.attn.in_proj_bias").shape,
              std::vector<int64_t>{192});
    EXPECT_EQ(file.metadata().at("base"), "text_tower_tiny.safetensors");
}

}  // namespace
