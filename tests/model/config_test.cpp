#include "model/config.hpp"

#include "come/skeleton/atomic_file.hpp"
#include "support/shared_dir.hpp"

#include <gtest/gtest.h>

#include <fstream>

using namespace come::model;

namespace {

// Runs f and returns the std::runtime_error message (fails the test when nothing is thrown).
template <class F>
std::string errorOf(F&& f) {
    try {
        f();
    } catch (const std::runtime_error& e) {
        return e.what();
    }
    ADD_FAILURE() << "expected std::runtime_error";
    return {};
}

}  // namespace

TEST(ModelConfig, PaperDefaultsAreThePapersNumbers) {
    const ModelConfig c = modelConfigByName("paper");
    EXPECT_EQ(c.mocmae.inputDim, 263);
    EXPECT_EQ(c.mocmae.downsampleLayers, 2);  // x4
    EXPECT_EQ(c.mocmae.encoderTransformerLayers, 4);
    EXPECT_EQ(c.mocmae.decoderTransformerLayers, 0);
    EXPECT_DOUBLE_EQ(c.mocmae.maskRatio, 0.5);
    EXPECT_DOUBLE_EQ(c.mocmae.contrastiveWeight, 0.1);
    EXPECT_DOUBLE_EQ(c.mocmae.temperature, 0.1);
    EXPECT_DOUBLE_EQ(c.mocmae.velocityWeight, 0.5);
    EXPECT_EQ(c.ccdit.depth, 10);
    EXPECT_EQ(c.ccdit.width, 512);
    EXPECT_EQ(c.ccdit.heads, 8);
    EXPECT_EQ(c.ccdit.target, "v");
    EXPECT_DOUBLE_EQ(c.ccdit.minSnrGamma, 4.0);
    EXPECT_DOUBLE_EQ(c.ccdit.minSnrPhi, 2.0);
    EXPECT_DOUBLE_EQ(c.ccdit.conditionDropProbability, 0.1);
    EXPECT_DOUBLE_EQ(c.ccdit.guidanceScale, 2.5);
    EXPECT_TRUE(c.ccdit.zeroTerminalSnr && c.ccdit.useStableMinSnr && c.ccdit.useSkip);
    const ModelConfig e = modelConfigByName("embedded");
    EXPECT_EQ(e.ccdit.width, 256);
    EXPECT_EQ(e.ccdit.depth, 8);
    EXPECT_EQ(e.ccdit.latentDim, e.mocmae.latentDim);
}

TEST(ModelConfig, JsonRoundTripKeepsEveryField) {
    for (const char* name : {"paper", "embedded", "tiny"}) {
        ModelConfig c = modelConfigByName(name);
        // Non-default values everywhere a type allows, so a field lost in either direction shows.
        c.mocmae.variational = true;
        c.mocmae.klWeight = 3e-3;
        c.mocmae.maskRatio = 0.3;
        c.ccdit.positionEmbedding = "learned";
        c.ccdit.blockType = "dit";
        c.ccdit.target = "eps";
        c.ccdit.minSnrPhi = 0.5;
        c.ccdit.guidanceInput = true;
        c.controlnet.controlScale = 0.75;
        const nlohmann::json j = toJson(c);
        const ModelConfig back = modelConfigFromJson(nlohmann::json::parse(j.dump()));
        EXPECT_EQ(toJson(back), j) << name;
        EXPECT_EQ(back.ccdit.blockType, "dit");
        EXPECT_DOUBLE_EQ(back.mocmae.klWeight, 3e-3);
        EXPECT_EQ(j["mocmae"].size(), 22u);
        EXPECT_TRUE(back.ccdit.guidanceInput);
        EXPECT_EQ(j["ccdit"].size(), 25u);
        EXPECT_EQ(j["controlnet"].size(), 4u);
    }
}

TEST(ModelConfig, MissingFieldsKeepDefaults) {
    const CcditConfig c = ccditConfigFromJson(nlohmann::json{{"depth", 6}});
    EXPECT_EQ(c.depth, 6);
    EXPECT_EQ(c.width, CcditConfig{}.width);
    // Integral floats are accepted as integers.
    EXPECT_EQ(ccditConfigFromJson(nlohmann::json{{"depth", 6.0}}).depth, 6);
}

TEST(ModelConfig, RejectsUnknownFieldsNamingThem) {
    const std::string e1 = errorOf([] { ccditConfigFromJson(nlohmann::json{{"dpeth", 6}}); });
    EXPECT_NE(e1.find("ccdit.dpeth"), std::string::npos) << e1;
    EXPECT_NE(e1.find("unknown"), std::string::npos) << e1;
    const std::string e2 = errorOf([] {
        modelConfigFromJson(nlohmann::json{{"mocmae", {{"widht", 3}}}});
    });
    EXPECT_NE(e2.find("model.mocmae.widht"), std::string::npos) << e2;
    const std::string e3 = errorOf([] { modelConfigFromJson(nlohmann::json{{"vae", {}}}); });
    EXPECT_NE(e3.find("model.vae"), std::string::npos) << e3;
}

TEST(ModelConfig, RejectsMistypedFieldsNamingThem) {
    const std::string e1 = errorOf([] { ccditConfigFromJson(nlohmann::json{{"width", "512"}}); });
    EXPECT_NE(e1.find("ccdit.width"), std::string::npos) << e1;
    EXPECT_NE(e1.find("integer"), std::string::npos) << e1;
    const std::string e2 = errorOf([] { ccditConfigFromJson(nlohmann::json{{"depth", 2.5}}); });
    EXPECT_NE(e2.find("ccdit.depth"), std::string::npos) << e2;
    const std::string e3 = errorOf([] { moCmaeConfigFromJson(nlohmann::json{{"useMasking", 1}}); });
    EXPECT_NE(e3.find("mocmae.useMasking"), std::string::npos) << e3;
    const std::string e4 = errorOf([] {
        moCmaeConfigFromJson(nlohmann::json{{"maskRatio", "half"}});
    });
    EXPECT_NE(e4.find("mocmae.maskRatio"), std::string::npos) << e4;
    const std::string e5 = errorOf([] { ccditConfigFromJson(nlohmann::json{{"target", 3}}); });
    EXPECT_NE(e5.find("ccdit.target"), std::string::npos) << e5;
    EXPECT_FALSE(errorOf([] { ccditConfigFromJson(nlohmann::json::array()); }).empty());
}

TEST(ModelConfig, RejectsOutOfRangeValuesNamingThem) {
    const auto check = [](const nlohmann::json& j, const std::string& field) {
        const std::string e = errorOf([&] { modelConfigFromJson(j); });
        EXPECT_NE(e.find(field), std::string::npos) << field << ": " << e;
    };
    check({{"ccdit", {{"width", 500}}}}, "ccdit.heads");  // 500 % 8 != 0
    check({{"ccdit", {{"depth", 0}}}}, "ccdit.depth");
    check({{"ccdit", {{"target", "score"}}}}, "ccdit.target");
    check({{"ccdit", {{"blockType", "mmdit"}}}}, "ccdit.blockType");
    check({{"ccdit", {{"positionEmbedding", "rope"}}}}, "ccdit.positionEmbedding");
    check({{"ccdit", {{"minSnrPhi", 0.0}}}}, "ccdit.minSnrPhi");
    check({{"mocmae", {{"maskRatio", 1.0}}}}, "mocmae.maskRatio");
    check({{"mocmae", {{"temperature", 0.0}}}}, "mocmae.temperature");
    check({{"mocmae", {{"dilationGrowth", 16}, {"resBlocksPerStage", 8}}}},
          "mocmae.dilationGrowth");
    check({{"mocmae", {{"width", -1}}}}, "mocmae.width");
    check({{"controlnet", {{"downsampleLayers", 3}}}}, "controlnet.downsampleLayers");
    // Cross-config constraint.
    check({{"mocmae", {{"latentDim", 16}}}}, "latentDim");
    check({{"ccdit", {{"maxLatentTokens", 10}}}}, "maxLatentTokens");
}

TEST(ModelConfig, UnknownNameListsTheKnownOnes) {
    const std::string e = errorOf([] { modelConfigByName("huge"); });
    EXPECT_NE(e.find("huge"), std::string::npos);
    EXPECT_NE(e.find("embedded"), std::string::npos);
}

TEST(ModelConfig, FileRoundTripAndFileErrorsNameTheFile) {
    const auto dir = come::test::scratchDir("model_config");
    const auto path = dir / "config.json";
    const ModelConfig c = modelConfigByName("embedded");
    saveModelConfig(path, c);
    EXPECT_EQ(toJson(loadModelConfig(path)), toJson(c));

    const auto bad = dir / "bad.json";
    come::writeFileAtomically(bad, std::string("{\"ccdit\": {\"depth\": }"));
    const std::string e1 = errorOf([&] { loadModelConfig(bad); });
    EXPECT_NE(e1.find("bad.json"), std::string::npos) << e1;

    const auto deep = dir / "deep.json";
    come::writeFileAtomically(deep, std::string(5000, '[') + std::string(5000, ']'));
    const std::string e2 = errorOf([&] { loadModelConfig(deep); });
    EXPECT_NE(e2.find("deep.json"), std::string::npos) << e2;

    const auto wrongField = dir / "field.json";
    come::writeFileAtomically(wrongField, std::string("{\"ccdit\": {\"heads\": true}}"));
    const std::string e3 = errorOf([&] { loadModelConfig(wrongField); });
    EXPECT_NE(e3.find("field.json"), std::string::npos) << e3;
    EXPECT_NE(e3.find("ccdit.heads"), std::string::npos) << e3;

    EXPECT_FALSE(errorOf([&] { loadModelConfig(dir / "missing.json"); }).empty());
}
