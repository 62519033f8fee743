// The CLIP text tower against openai/CLIP's own outputs (../shared/golden/clip): the tiny random
// tower's ln_final rows and encode_text for 8 prompts, the biased variant that exercises every
// LayerNorm and attention bias, the same weights written in Hugging Face naming, the weight
// checks, and ClipTextEncoder on top.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>

#include "support/shared_dir.hpp"
#include "tensor/safetensors_torch.hpp"
#include "text/clip_text_encoder.hpp"
#include "text/clip_weights.hpp"

namespace {

using namespace come::text;

constexpr double kTolerance = 1e-5;  // README: float32 re-implementations differ by a few 1e-6

struct Golden {
    std::filesystem::path dir;
    std::filesystem::path merges;
    ClipTextConfig config;
};

std::optional<Golden> golden() {
    const auto shared = come::test::sharedDir();
    if (!shared) return std::nullopt;
    Golden g{*shared / "golden/clip", *shared / "data/clip/bpe_simple_vocab_16e6.txt.gz", {}};
    if (!std::filesystem::exists(g.dir / "text_tower_tiny.safetensors") ||
        !std::filesystem::exists(g.merges))
        return std::nullopt;
    const auto c = nlohmann::json::parse(std::ifstream(g.dir / "text_tower_tiny_config.json"));
    g.config.width = c.at("transformer_width");
    g.config.layers = c.at("transformer_layers");
    g.config.heads = c.at("transformer_heads");
    g.config.contextLength = c.at("context_length");
    g.config.vocabSize = c.at("vocab_size");
    g.config.embedDim = c.at("embed_dim");
    g.config.layerNormEps = c.at("layer_norm_eps");
    return g;
}

#define REQUIRE_GOLDEN(g)                                                       \
    const auto g##_opt = golden();                                              \
    if (!g##_opt) GTEST_SKIP() << "../shared golden/clip or data/clip missing"; \
    const Golden& g = *g##_opt

const ClipTokenizer& tokenizer(const Golden& g) {
    static const ClipTokenizer tok = ClipTokenizer::fromFile(g.merges);
    return tok;
}

torch::Tensor tokensFor(const Golden& g, const nlohmann::json& prompts) {
    std::vector<int64_t> flat;
    for (const auto& p : prompts) {
        const auto ids = tokenizer(g).tokenize(p.at("text").get<std::string>());
        EXPECT_EQ(ids, p.at("tokens_77").get<std::vector<int32_t>>()) << p.at("text");
        flat.insert(flat.end(), ids.begin(), ids.end());
    }
    return torch::tensor(flat).reshape({int64_t(prompts.size()), 77});
}

// Largest |difference| of the model's outputs against one golden outputs file.
std::pair<double, double> compare(const ClipTextOutput& out, const nlohmann::json& prompts) {
    double lnMax = 0, encMax = 0;
    for (size_t i = 0; i < prompts.size(); ++i) {
        const auto& p = prompts[i];
        const int64_t eot = p.at("eot_index");
        EXPECT_EQ(out.eotIndex[int64_t(i)].item<int64_t>(), eot);
        const auto rows = p.at("ln_final_features").get<std::vector<std::vector<float>>>();
        EXPECT_EQ(int64_t(rows.size()), eot + 1);
        for (size_t r = 0; r < rows.size(); ++r) {
            const auto expected = torch::tensor(rows[r]);
            lnMax = std::max(
                lnMax,
                (out.features[int64_t(i)][int64_t(r)] - expected).abs().max().item<double>());
        }
        const auto enc = torch::tensor(p.at("encode_text").get<std::vector<float>>());
        encMax = std::max(encMax, (out.sentence[int64_t(i)] - enc).abs().max().item<double>());
    }
    return {lnMax, encMax};
}

std::map<std::string, torch::Tensor> biasedWeights(const Golden& g) {
    auto tensors = come::loadTensors(g.dir / "text_tower_tiny.safetensors");
    const auto overrides =
        come::loadTensors(g.dir / "text_tower_tiny_biased_overrides.safetensors");
    EXPECT_EQ(overrides.size(), 14u);
    for (const auto& [name, t] : overrides) {
        EXPECT_TRUE(tensors.count(name)) << name;
        tensors[name] = t;
    }
    return tensors;
}

TEST(ClipTextTower, ParameterNamesAreOpenAIStateDictNames) {
    REQUIRE_GOLDEN(g);
    ClipTextTransformer model(g.config);
    const auto expected =
        nlohmann::json::parse(std::ifstream(g.dir / "text_tower_tiny_config.json")).at("tensors");
    const auto params = model->named_parameters();
    EXPECT_EQ(params.size(), expected.size());
    for (const auto& [name, shape] : expected.items()) {
        ASSERT_TRUE(params.contains(name)) << name;
        EXPECT_EQ(params[name].sizes().vec(), shape.get<std::vector<int64_t>>()) << name;
    }
}

TEST(ClipTextTower, ReproducesGoldenOutputs) {
    REQUIRE_GOLDEN(g);
    const auto outputs =
        nlohmann::json::parse(std::ifstream(g.dir / "text_tower_tiny_outputs.json"));
    const auto& prompts = outputs.at("prompts");
    ASSERT_EQ(prompts.size(), 8u);
    ClipTextTransformer model(g.config);
    EXPECT_EQ(loadClipTextWeights(model, g.dir / "text_tower_tiny.safetensors"),
              ClipNaming::OpenAI);
    model->eval();
    torch::NoGradGuard noGrad;
    const auto tokens = tokensFor(g, prompts);
    const auto [lnMax, encMax] = compare(model->forward(tokens), prompts);
    std::cout << "[ clip tower ] main, batch 8: max |ln_final - golden| " << lnMax
              << ", max |encode_text - golden| " << encMax << "\n";
    EXPECT_LT(lnMax, kTolerance);
    EXPECT_LT(encMax, kTolerance);
    // Batch of one, and tokens cut after the longest end token (causal: same values).
    for (int64_t i : {0, 3, 7}) {
        const auto single = model->forward(tokens.slice(0, i, i + 1));
        nlohmann::json one = nlohmann::json::array({prompts[size_t(i)]});
        const auto [ln1, enc1] = compare(single, one);
        EXPECT_LT(ln1, kTolerance) << "prompt " << i;
        EXPECT_LT(enc1, kTolerance) << "prompt " << i;
    }
    const auto shortOut = model->forward(tokens.slice(0, 0, 3).slice(1, 0, 12));
    const auto fullOut = model->forward(tokens.slice(0, 0, 3));
    EXPECT_LT((shortOut.sentence - fullOut.sentence).abs().max().item<double>(), kTolerance);
}

TEST(ClipTextTower, ReproducesBiasedVariant) {
    REQUIRE_GOLDEN(g);
    const auto outputs =
        nlohmann::json::parse(std::ifstream(g.dir / "text_tower_tiny_biased_outputs.json"));
    const auto& prompts = outputs.at("prompts");
    ClipTextTransformer model(g.config);
    loadClipTextState(model, biasedWeights(g), "biased");
    model->eval();
    torch::NoGradGuard noGrad;
    const auto [lnMax, encMax] = compare(model->forward(tokensFor(g, prompts)), prompts);
    std::cout << "[ clip tower ] biased, batch 8: max |ln_final - golden| " << lnMax
              << ", max |encode_text - golden| " << encMax << "\n";
    EXPECT_LT(lnMax, kTolerance);
    EXPECT_LT(encMax, kTolerance);
}

TEST(ClipTextTower, HuggingFaceNamingGivesIdenticalOutputs) {
    REQUIRE_GOLDEN(g);
    const auto openai = biasedWeights(g);
    const auto hf = toHuggingFaceNames(openai, g.config);
    EXPECT_TRUE(hf.count("text_model.encoder.layers.1.self_attn.v_proj.bias"));
    EXPECT_EQ(hf.at("text_projection.weight").sizes(), (std::vector<int64_t>{32, 64}));
    come::NamedTensors named(hf.begin(), hf.end());
    named.emplace_back("text_model.embeddings.position_ids", torch::arange(77).unsqueeze(0));
    named.emplace_back("vision_model.post_layernorm.weight", torch::ones({8}));  // ignored
    named.emplace_back("logit_scale", torch::tensor(2.6592f));
    const auto dir = come::test::scratchDir("hf");
    come::saveTensors(dir / "hf.safetensors", named);

    ClipTextTransformer a(g.config), b(g.config);
    loadClipTextState(a, openai, "openai");
    EXPECT_EQ(loadClipTextWeights(b, dir / "hf.safetensors"), ClipNaming::HuggingFace);
    a->eval();
    b->eval();
    torch::NoGradGuard noGrad;
    const auto outputs =
        nlohmann::json::parse(std::ifstream(g.dir / "text_tower_tiny_biased_outputs.json"));
    const auto tokens = tokensFor(g, outputs.at("prompts"));
    const auto oa = a->forward(tokens), ob = b->forward(tokens);
    EXPECT_TRUE(torch::equal(oa.features, ob.features));
    EXPECT_TRUE(torch::equal(oa.sentence, ob.sentence));
    for (const auto& item : a->named_parameters())
        EXPECT_TRUE(torch::equal(item.value(), b->named_parameters()[item.key()])) << item.key();
}

std::string loadError(const ClipTextConfig& config,
                      const std::map<std::string, torch::Tensor>& tensors) {
    ClipTextTransformer model(config);
    try {
        loadClipTextState(model, toOpenAINames(tensors, config, "w.safetensors"), "w.safetensors");
    } catch (const std::runtime_error& e) {
        return e.what();
    }
    return "";
}

TEST(ClipTextTower, WeightChecksNameTheTensor) {
    REQUIRE_GOLDEN(g);
    const auto tensors = come::loadTensors(g.dir / "text_tower_tiny.safetensors");
    auto missing = tensors;
    missing.erase("transformer.resblocks.1.mlp.c_fc.bias");
    EXPECT_NE(
        loadError(g.config, missing).find("missing tensor 'transformer.resblocks.1.mlp.c_fc.bias'"),
        std::string::npos);
    auto wide = g.config;
    wide.width = 128;
    wide.heads = 8;
    const auto wideError = loadError(wide, tensors);
    EXPECT_NE(wideError.find(
                  "'positional_embedding' has shape [77, 64], the configuration needs [77, 128]"),
              std::string::npos)
        << wideError;
    auto deeper = g.config;
    deeper.layers = 3;
    EXPECT_NE(loadError(deeper, tensors).find("missing tensor 'transformer.resblocks.2."),
              std::string::npos);
    auto shallower = g.config;
    shallower.layers = 1;
    EXPECT_NE(loadError(shallower, tensors).find("unexpected tensor 'transformer.resblocks.1."),
              std::string::npos);
    auto projection = g.config;
    projection.embedDim = 16;
    EXPECT_NE(loadError(projection, tensors).find("'text_projection' has shape [64, 32]"),
              std::string::npos);
    // Hugging Face naming: a missing q_proj is named in HF terms.
    auto hf = toHuggingFaceNames(tensors, g.config);
    hf.erase("text_model.encoder.layers.0.self_attn.q_proj.weight");
    EXPECT_NE(loadError(g.config, hf).find("'text_model.encoder.layers.0.self_attn.q_proj.weight'"),
              std::string::npos);
    EXPECT_NE(loadError(g.config, {{"foo", torch::zeros({1})}}).find("neither"), std::string::npos);
    // A failed load leaves the model as it was.
    ClipTextTransformer model(g.config);
    const auto before = model->named_parameters()["ln_final.weight"].clone();
    EXPECT_THROW(loadClipTextState(model, missing, "x"), std::runtime_error);
    EXPECT_TRUE(torch::equal(before, model->named_parameters()["ln_final.weight"]));
}

TEST(ClipTextTower, RejectsBadTokens) {
    REQUIRE_GOLDEN(g);
    ClipTextTransformer model(g.config);
    EXPECT_THROW(model->forward(torch::zeros({2, 78}, torch::kInt64)), std::runtime_error);
    EXPECT_THROW(model->forward(torch::full({1, 5}, 49408, torch::kInt64)), std::runtime_error);
    EXPECT_THROW(model->forward(torch::zeros({5}, torch::kInt64)), std::runtime_error);
    auto bad = g.config;
    bad.heads = 5;
    EXPECT_THROW(ClipTextTransformer{bad}, std::runtime_error);
}

TEST(ClipTextEncoderTest, EncodesPromptsThroughTheInterface) {
    REQUIRE_GOLDEN(g);
    const auto outputs =
        nlohmann::json::parse(std::ifstream(g.dir / "text_tower_tiny_outputs.json"));
    const auto& prompts = outputs.at("prompts");
    const auto encoder =
        ClipTextEncoder::load(g.merges, g.dir / "text_tower_tiny.safetensors", g.config);
    const TextEncoder& base = *encoder;
    EXPECT_EQ(base.sentenceDim(), 32);
    EXPECT_EQ(base.wordDim(), 64);
    EXPECT_EQ(base.maxWords(), 77);
    std::vector<std::string> texts;
    for (const auto& p : prompts) texts.push_back(p.at("text"));
    const auto enc = base.encode(texts);
    ASSERT_EQ(enc.sentence.sizes(), (std::vector<int64_t>{8, 32}));
    ASSERT_EQ(enc.words.sizes(), (std::vector<int64_t>{8, 77, 64}));  // prompt 8 reaches index 76
    ASSERT_EQ(enc.unknownWords.size(), 8u);
    double maxDiff = 0;
    for (size_t i = 0; i < 8; ++i) {
        const int64_t eot = prompts[i].at("eot_index");
        EXPECT_EQ(enc.wordMask[int64_t(i)].sum().item<int64_t>(), eot + 1);
        EXPECT_TRUE(enc.wordMask[int64_t(i)].slice(0, 0, eot + 1).all().item<bool>());
        EXPECT_TRUE(enc.unknownWords[i].empty());
        const auto rows = prompts[i].at("ln_final_features").get<std::vector<std::vector<float>>>();
        for (size_t r = 0; r < rows.size(); ++r)
            maxDiff = std::max(maxDiff, (enc.words[int64_t(i)][int64_t(r)] - torch::tensor(rows[r]))
                                            .abs()
                                            .max()
                                            .item<double>());
        if (eot + 1 < 77) {
            EXPECT_EQ(enc.words[int64_t(i)].slice(0, eot + 1).abs().max().item<float>(), 0.f);
        }
        const auto expected = torch::tensor(prompts[i].at("encode_text").get<std::vector<float>>());
        maxDiff =
            std::max(maxDiff, (enc.sentence[int64_t(i)] - expected).abs().max().item<double>());
    }
    EXPECT_LT(maxDiff, kTolerance);
    // A short batch is trimmed to its longest prompt.
    const auto small = base.encode({"a person walks", ""});
    EXPECT_EQ(small.words.size(1), 5);
    EXPECT_EQ(small.wordMask[1].sum().item<int64_t>(), 2);
    EXPECT_THROW(base.encode({}), std::runtime_error);
    EXPECT_THROW(base.encode({"bad \xff"}), std::runtime_error);
}

}  // namespace
