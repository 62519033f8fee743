// The embedded default text encoder's text side: word normalisation, unknown-word reporting,
// the vocabulary file, and the compact transformer behind the TextEncoder interface.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "support/shared_dir.hpp"
#include "tensor/safetensors_torch.hpp"
#include "text/caching_text_encoder.hpp"
#include "text/default_text_encoder.hpp"

namespace {

using come::text::DefaultTextConfig;
using come::text::DefaultTextEncoder;
using come::text::DefaultTextModel;
using come::text::SentencePooling;
using come::text::WordVocabulary;

// Captions in the style the project writes for the Bandai Namco clips (content x style labels).
const std::vector<std::string> kCaptions = {
    "A person walks forward happily.",
    "Someone is walking backwards, looking tired.",
    "The man walked to the left and then turned right.",
    "A woman runs forward and waves with her right hand.",
    "A person raises both hands above the head.",
    "An old man is raising his left hand slowly.",
    "A person kicks with the right leg, then punches.",
    "The person waves both hands while walking.",
    "A child dances energetically.",
    "Someone dashes forward and stops.",
    "A person bows politely.",
    "The figure jogs in place.",
    "A person doesn't move their arms.",
};

WordVocabulary vocabulary() {
    return WordVocabulary::build(kCaptions);
}

TEST(WordVocabularyTest, InflectionsCollapse) {
    const std::vector<std::pair<std::vector<std::string>, std::string>> groups = {
        {{"walk", "walks", "walking", "walked"}, "walk"},
        {{"hand", "hands"}, "hand"},
        {{"wave", "waves", "waving", "waved"}, ""},
        {{"run", "runs", "running", "ran"}, "run"},
        {{"jog", "jogs", "jogging", "jogged"}, "jog"},
        {{"dance", "dances", "dancing", "danced"}, ""},
        {{"raise", "raises", "raising", "raised"}, ""},
        {{"rotate", "rotates", "rotating", "rotated"}, ""},
        {{"step", "steps", "stepping", "stepped"}, "step"},
        {{"carry", "carries", "carrying", "carried"}, ""},
        {{"kick", "kicks", "kicking", "kicked"}, "kick"},
        {{"slide", "slides", "sliding", "slid"}, ""},
        {{"foot", "feet"}, "foot"},
        {{"swing", "swings", "swinging", "swung"}, "swing"},
        {{"be", "is", "are", "was", "were"}, "be"},
    };
    for (const auto& [forms, expected] : groups) {
        const std::string key = WordVocabulary::normalizeWord(forms[0]);
        if (!expected.empty()) {
            EXPECT_EQ(key, expected);
        }
        for (const auto& f : forms) EXPECT_EQ(WordVocabulary::normalizeWord(f), key) << f;
        EXPECT_EQ(WordVocabulary::normalizeWord(key), key) << "not idempotent: " << key;
    }
    // Words that must not be damaged.
    for (const char* w : {"this", "his", "left", "knee", "need", "cross", "bus", "as", "90"})
        EXPECT_EQ(WordVocabulary::normalizeWord(w), w);
    EXPECT_NE(WordVocabulary::normalizeWord("walk"), WordVocabulary::normalizeWord("wave"));
}

TEST(WordVocabularyTest, CasePunctuationAndContractions) {
    EXPECT_EQ(WordVocabulary::splitWords("A PERSON, walks!  (fast)"),
              (std::vector<std::string>{"a", "person", "walks", "fast"}));
    EXPECT_EQ(WordVocabulary::splitWords("the person's arm doesn't move; 'stop' ... rock'n'roll"),
              (std::vector<std::string>{"the", "person", "arm", "does", "not", "move", "stop",
                                        "rock'n'roll"}));
    EXPECT_EQ(WordVocabulary::splitWords("turn 90 degrees, CAFÉ-style can't"),
              (std::vector<std::string>{"turn", "90", "degrees", "café", "style", "can", "not"}));
    EXPECT_EQ(WordVocabulary::splitWords("they’re"), (std::vector<std::string>{"they", "are"}));
    EXPECT_TRUE(WordVocabulary::splitWords(" ... !! ").empty());
    EXPECT_THROW(WordVocabulary::splitWords("bad \xff"), std::runtime_error);
    const auto v = vocabulary();
    EXPECT_EQ(v.encode("A PERSON, walks!").ids, v.encode("a person walk").ids);
    EXPECT_EQ(v.encode("Walking...").ids, v.encode("walked").ids);
}

TEST(WordVocabularyTest, UnknownWordsAreReported) {
    const auto v = vocabulary();
    const auto e = v.encode("A person moonwalks and juggles, then walks.");
    ASSERT_EQ(e.words.size(), 7u);
    EXPECT_EQ(e.unknown, (std::vector<std::string>{"moonwalks", "juggles"}));
    EXPECT_EQ(e.ids[2], WordVocabulary::kUnk);
    EXPECT_EQ(e.ids[4], WordVocabulary::kUnk);
    EXPECT_NE(e.ids[6], WordVocabulary::kUnk);
    EXPECT_EQ(v.token(e.ids[6]), "walk");
    // Specials are not reachable from text.
    EXPECT_EQ(v.encode("<unk> <pad>").ids,
              (std::vector<int32_t>{WordVocabulary::kUnk, WordVocabulary::kUnk}));
    // The most frequent key comes first; minCount drops rare ones.
    EXPECT_EQ(v.token(WordVocabulary::kNumSpecial), "a");
    const auto frequent = WordVocabulary::build(kCaptions, 3);
    EXPECT_LT(frequent.size(), v.size());
    EXPECT_NE(frequent.idOf("walk"), WordVocabulary::kUnk);
    EXPECT_EQ(frequent.idOf("bow"), WordVocabulary::kUnk);
}

TEST(WordVocabularyTest, JsonRoundTrip) {
    const auto v = vocabulary();
    const auto dir = come::test::scratchDir("vocab");
    v.save(dir / "vocab.json");
    const auto back = WordVocabulary::load(dir / "vocab.json");
    EXPECT_EQ(back.tokens(), v.tokens());
    EXPECT_EQ(back.toJson(), v.toJson());
    for (const auto& c : kCaptions) EXPECT_EQ(back.encode(c).ids, v.encode(c).ids);
}

std::string loadError(const std::string& text) {
    const auto dir = come::test::scratchDir("bad");
    std::ofstream(dir / "v.json") << text;
    try {
        WordVocabulary::load(dir / "v.json");
    } catch (const std::runtime_error& e) {
        const std::string message = e.what();
        EXPECT_NE(message.find("v.json"), std::string::npos) << message;
        return message;
    }
    return "";
}

TEST(WordVocabularyTest, MalformedJsonIsRejected) {
    const std::string head =
        R"({"format":"come-word-vocabulary","version":1,"specials":["<pad>","<unk>","<bos>"],)";
    EXPECT_EQ(loadError(head + R"("words":[{"word":"walk","count":3}]})"), "");
    EXPECT_NE(loadError("{").find("not valid JSON"), std::string::npos);
    EXPECT_NE(loadError("[1]").find("expected a JSON object"), std::string::npos);
    EXPECT_NE(loadError(R"({"format":"x"})").find("'format'"), std::string::npos);
    EXPECT_NE(loadError(head + R"("words":{}})").find("'words'"), std::string::npos);
    EXPECT_NE(loadError(head + R"("words":[{"word":"walk","count":-1}]})").find("'count'"),
              std::string::npos);
    EXPECT_NE(loadError(head + R"("words":[{"word":3,"count":1}]})").find("'word'"),
              std::string::npos);
    EXPECT_NE(loadError(head + R"("words":[{"word":"walk","count":1},{"word":"walk","count":1}]})")
                  .find("listed twice"),
              std::string::npos);
    EXPECT_NE(
        loadError(head + R"("words":[{"word":"walks","count":1}]})").find("not a normalised word"),
        std::string::npos);
    EXPECT_NE(loadError(head + R"("words":[{"word":"two words","count":1}]})")
                  .find("not a normalised word"),
              std::string::npos);
    EXPECT_NE(loadError(head + R"("words":[{"word":"","count":1}]})").find("empty"),
              std::string::npos);
    EXPECT_NE(loadError(R"({"format":"come-word-vocabulary","version":2})").find("'version'"),
              std::string::npos);
    EXPECT_NE(
        loadError(
            R"({"format":"come-word-vocabulary","version":1,"specials":["<unk>","<pad>","<bos>"],"words":[]})")
            .find("'specials'"),
        std::string::npos);
    EXPECT_NE(loadError(head + R"("words":[[[[[[1]]]]]]})").find("too deeply"), std::string::npos);
    EXPECT_THROW(WordVocabulary::load("/nonexistent/v.json"), std::runtime_error);
}

DefaultTextConfig smallConfig(int64_t vocabSize, SentencePooling pooling) {
    DefaultTextConfig c;
    c.vocabSize = vocabSize;
    c.width = 32;
    c.layers = 2;
    c.heads = 4;
    c.mlpWidth = 64;
    c.maxWords = 16;
    c.sentenceDim = 24;
    c.pooling = pooling;
    return c;
}

TEST(DefaultTextEncoderTest, PaddingDoesNotChangeOutputs) {
    for (auto pooling : {SentencePooling::MaskedMean, SentencePooling::Bos}) {
        torch::manual_seed(7);
        const auto v = vocabulary();
        DefaultTextEncoder encoder(v, DefaultTextModel(smallConfig(v.size(), pooling)));
        const come::text::TextEncoder& base = encoder;
        EXPECT_EQ(base.sentenceDim(), 24);
        EXPECT_EQ(base.wordDim(), 32);
        EXPECT_EQ(base.maxWords(), 16);
        const std::string shortPrompt = "a person walks";
        const auto alone = base.encode({shortPrompt});
        const auto padded = base.encode(
            {shortPrompt, "the old man walked to the left and then turned right slowly", ""});
        ASSERT_EQ(alone.words.sizes(), (std::vector<int64_t>{1, 4, 32}));
        ASSERT_EQ(padded.words.size(1), 13);
        EXPECT_LT((alone.sentence[0] - padded.sentence[0]).abs().max().item<double>(), 1e-5);
        EXPECT_LT((alone.words[0] - padded.words[0].slice(0, 0, 4)).abs().max().item<double>(),
                  1e-5);
        EXPECT_EQ(padded.words[0].slice(0, 4).abs().max().item<float>(), 0.f);
        EXPECT_TRUE(torch::equal(padded.wordMask.sum(1), torch::tensor({4, 13, 1}, torch::kInt64)));
        EXPECT_TRUE(
            torch::isfinite(padded.sentence).all().item<bool>());  // empty prompt: <bos> only
        EXPECT_TRUE(padded.unknownWords[1].empty());
    }
}

TEST(DefaultTextEncoderTest, ReportsUnknownAndCutWords) {
    const auto v = vocabulary();
    DefaultTextEncoder encoder(
        v, DefaultTextModel(smallConfig(v.size(), SentencePooling::MaskedMean)));
    const auto enc =
        encoder.encode({"a person moonwalks", std::string(20, 'x').insert(0, "walk ")});
    EXPECT_EQ(enc.unknownWords[0], (std::vector<std::string>{"moonwalks"}));
    std::string longPrompt;
    for (int i = 0; i < 10; ++i) longPrompt += "walks ";
    for (int i = 0; i < 10; ++i) longPrompt += "zzz" + std::string(size_t(i + 1), 'a') + " ";
    const auto cut = encoder.encode({longPrompt});
    EXPECT_EQ(cut.words.size(1), 16);
    // 20 words, 15 fit (<bos> takes a position): 5 unknown words inside, 5 cut words reported.
    ASSERT_EQ(cut.unknownWords[0].size(), 10u);
    EXPECT_EQ(cut.unknownWords[0][0], "zzza");
    EXPECT_EQ(cut.unknownWords[0][9], "zzzaaaaaaaaaa");
    EXPECT_THROW(encoder.encode({}), std::runtime_error);
    EXPECT_THROW(
        DefaultTextEncoder(v, DefaultTextModel(smallConfig(v.size() + 1, SentencePooling::Bos))),
        std::runtime_error);
}

TEST(DefaultTextEncoderTest, StateRoundTripAndStableNames) {
    torch::manual_seed(3);
    const auto v = vocabulary();
    const auto config = smallConfig(v.size(), SentencePooling::MaskedMean);
    DefaultTextModel a(config), b(config);
    const auto params = a->named_parameters();
    for (const char* name :
         {"word_embedding.weight", "position_embedding", "layers.0.ln_1.weight",
          "layers.1.attn.in_proj_weight", "layers.1.attn.out_proj.bias", "layers.0.mlp.fc1.weight",
          "layers.1.mlp.fc2.bias", "ln_final.bias", "sentence_projection.weight"})
        EXPECT_TRUE(params.contains(name)) << name;
    EXPECT_EQ(params.size(), size_t(2 + 2 * 12 + 2 + 2));
    come::NamedTensors named;
    for (const auto& item : params) named.emplace_back(item.key(), item.value());
    const auto dir = come::test::scratchDir("state");
    come::saveTensors(dir / "m.safetensors", named, {{"config", config.toJson().dump()}});
    const auto loaded = come::loadTensorsWithMetadata(dir / "m.safetensors");
    const auto config2 =
        DefaultTextConfig::fromJson(nlohmann::json::parse(loaded.metadata.at("config")), "m");
    EXPECT_EQ(config2.toJson(), config.toJson());
    come::text::loadDefaultTextState(b, loaded.tensors, "m.safetensors");
    DefaultTextEncoder ea(v, a), eb(v, b);
    const std::vector<std::string> prompts = {"a person walks", "someone jogs in place"};
    EXPECT_TRUE(torch::equal(ea.encode(prompts).sentence, eb.encode(prompts).sentence));

    auto wrong = loaded.tensors;
    wrong["ln_final.bias"] = torch::zeros({7});
    try {
        come::text::loadDefaultTextState(b, wrong, "m.safetensors");
        FAIL();
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("'ln_final.bias' has shape [7]"), std::string::npos)
            << e.what();
    }
    wrong = loaded.tensors;
    wrong.erase("layers.1.mlp.fc2.bias");
    EXPECT_THROW(come::text::loadDefaultTextState(b, wrong, "m"), std::runtime_error);
    wrong = loaded.tensors;
    wrong["extra"] = torch::zeros({1});
    EXPECT_THROW(come::text::loadDefaultTextState(b, wrong, "m"), std::runtime_error);
    auto badConfig = config.toJson();
    badConfig["heads"] = 5;
    EXPECT_THROW(DefaultTextConfig::fromJson(badConfig, "c"), std::runtime_error);
    badConfig = config.toJson();
    badConfig["pooling"] = "max";
    EXPECT_THROW(DefaultTextConfig::fromJson(badConfig, "c"), std::runtime_error);
}

TEST(DefaultTextEncoderTest, TrainsThroughPrepare) {
    // Gradients flow from the sentence vector to the embeddings (the training path).
    torch::manual_seed(5);
    const auto v = vocabulary();
    DefaultTextEncoder encoder(
        v, DefaultTextModel(smallConfig(v.size(), SentencePooling::MaskedMean)));
    auto batch = encoder.prepare({"a person walks", "a child dances"});
    auto& model = encoder.model();
    model->train();
    const auto out = model->forward(batch.ids, batch.mask);
    out.sentence.pow(2).sum().backward();
    const auto grad = model->named_parameters()["word_embedding.weight"].grad();
    ASSERT_TRUE(grad.defined());
    EXPECT_GT(grad.abs().sum().item<float>(), 0.f);
    // Rows of words no prompt uses get no gradient.
    EXPECT_EQ(grad[v.idOf("bow")].abs().sum().item<float>(), 0.f);
}

}  // namespace

TEST(CachingTextEncoderTest, EqualsTheWrappedEncoderAndEncodesEachPromptOnce) {
    torch::manual_seed(5);
    const auto v = vocabulary();
    auto inner = std::make_shared<DefaultTextEncoder>(
        v, DefaultTextModel(smallConfig(v.size(), SentencePooling::MaskedMean)));
    come::text::CachingTextEncoder cached(inner);
    EXPECT_EQ(cached.sentenceDim(), inner->sentenceDim());
    EXPECT_EQ(cached.wordDim(), inner->wordDim());
    const std::vector<std::string> first = {"a person walks", "", "a person moonwalks"};
    const std::vector<std::string> second = {"the old man walked to the left slowly",
                                             "a person walks", "a person walks", ""};
    // A cached prompt was encoded in another batch than the one compared against: matrix
    // products block differently by batch size, so the values agree to float32 rounding of
    // activations of magnitude ~10 (1.2e-6 seen), not bit for bit.
    const double tolerance = 1e-5;
    for (const auto* batch : {&first, &second, &first}) {
        const auto want = inner->encode(*batch);
        const auto got = cached.encode(*batch);
        ASSERT_EQ(got.words.sizes(), want.words.sizes());
        EXPECT_TRUE(torch::equal(got.wordMask, want.wordMask));
        EXPECT_LT((got.sentence - want.sentence).abs().max().item<double>(), tolerance);
        EXPECT_LT((got.words - want.words).abs().max().item<double>(), tolerance);
        EXPECT_EQ(got.unknownWords, want.unknownWords);
    }
    EXPECT_EQ(cached.cachedPrompts(), 4u) << "each distinct prompt is kept once";

    come::text::CachingTextEncoder tiny(inner, /*maxBytes=*/1);  // nothing fits: still correct
    const auto want = inner->encode(second);
    EXPECT_LT((tiny.encode(second).words - want.words).abs().max().item<double>(), tolerance);
    EXPECT_EQ(tiny.cachedPrompts(), 0u);
    EXPECT_THROW(cached.encode({}), std::runtime_error);
}
