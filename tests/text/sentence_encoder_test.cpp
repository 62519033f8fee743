// The pretrained sentence encoder (all-MiniLM-L6-v2) against its Python reference: token ids of
// 717 strings exactly and the pooled embeddings and token states of 75 prompts to 1e-4
// (tests/text/data/sentence_encoder_golden.json, written by
// tools/text/generate_sentence_encoder_goldens.py), batches with padding, unknown words, bad
// input and bad model files. Needs the fetched weights (tools/text/fetch_sentence_encoder.py):
// skips without them, fails under CI=true.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>

#include "support/independent_checker.hpp"
#include "support/sentence_encoder_dir.hpp"
#include "support/shared_dir.hpp"
#include "tensor/safetensors_torch.hpp"
#include "text/sentence_encoder.hpp"

namespace {

namespace fs = std::filesystem;
using come::text::BertTokenizer;
using come::text::SentenceEncoder;

constexpr double kTolerance = 1e-4;

const nlohmann::json& golden() {
    static const nlohmann::json doc = nlohmann::json::parse(
        std::ifstream(come::test::sourceDir() / "tests/text/data/sentence_encoder_golden.json"));
    return doc;
}

const BertTokenizer& tokenizer(const fs::path& dir) {
    static const BertTokenizer tok = BertTokenizer::fromFile(dir / "vocab.txt");
    return tok;
}

const SentenceEncoder& encoder(const fs::path& dir) {
    static const auto enc = SentenceEncoder::load(dir);
    return *enc;
}

torch::Tensor toTensor(const nlohmann::json& values) {
    std::vector<float> flat;
    std::vector<int64_t> shape;
    if (values.at(0).is_array()) {
        shape = {int64_t(values.size()), int64_t(values.at(0).size())};
        for (const auto& row : values)
            for (const auto& v : row) flat.push_back(v.get<float>());
    } else {
        shape = {int64_t(values.size())};
        for (const auto& v : values) flat.push_back(v.get<float>());
    }
    return torch::tensor(flat).view(shape);
}

TEST(BertTokenizer, MatchesTheReferenceIdsExactly) {
    COME_REQUIRE_SENTENCE_ENCODER(dir);
    const auto& tok = tokenizer(dir);
    const size_t maxLength = golden().at("max_seq_length").get<size_t>();
    EXPECT_EQ(maxLength, 256u);
    size_t checked = 0;
    for (const char* key : {"cases", "tokenizer_cases"})
        for (const auto& c : golden().at(key)) {
            const std::string text = c.at("text");
            EXPECT_EQ(tok.tokenize(text, maxLength), c.at("ids").get<std::vector<int32_t>>())
                << nlohmann::json(text).dump();
            ++checked;
        }
    EXPECT_GE(checked, 700u);
}

TEST(BertTokenizer, SplitsAsBertDoes) {
    COME_REQUIRE_SENTENCE_ENCODER(dir);
    const auto& tok = tokenizer(dir);
    using Words = std::vector<std::string>;
    EXPECT_EQ(tok.words("Crème BRÛLÉE, s'il-vous!"),
              (Words{"creme", "brulee", ",", "s", "'", "il", "-", "vous", "!"}));
    EXPECT_EQ(tok.words("中文ab\tc\u00a0d"), (Words{"中", "文", "ab", "c", "d"}));
    EXPECT_EQ(tok.words("x[MASK]y [mask]"), (Words{"x", "[MASK]", "y", "[", "mask", "]"}));
    EXPECT_EQ(tok.words("a\x01\u200b"
                        "b\xef\xbf\xbd"),
              (Words{"ab"}));
    EXPECT_TRUE(tok.words(" \t\n ").empty());
    // Greedy longest match with "##" continuations.
    std::vector<std::string> pieces;
    for (int32_t id : tok.encode("unbelievably")) pieces.push_back(tok.tokenString(id));
    EXPECT_EQ(pieces, (Words{"un", "##bel", "##ie", "##va", "##bly"}));  // as the reference
    pieces.clear();
    for (int32_t id : tok.encode("strolls")) pieces.push_back(tok.tokenString(id));
    EXPECT_EQ(pieces, (Words{"stroll", "##s"}));
}

TEST(BertTokenizer, ReportsTheWordsThatBecameUnknown) {
    COME_REQUIRE_SENTENCE_ENCODER(dir);
    const auto& tok = tokenizer(dir);
    std::vector<std::string> unknown;
    const std::string longWord(101, 'y');
    const auto ids =
        tok.tokenize("a " + longWord + " walks \u01c5 " + std::string(100, 'x'), 256, &unknown);
    EXPECT_EQ(unknown, (std::vector<std::string>{longWord, "\u01c6"}));
    EXPECT_EQ(ids.front(), tok.clsId());
    EXPECT_EQ(ids.back(), tok.sepId());
    EXPECT_EQ(std::count(ids.begin(), ids.end(), tok.unkId()), 2);
}

TEST(BertTokenizer, TruncatesAndRefusesBadInput) {
    COME_REQUIRE_SENTENCE_ENCODER(dir);
    const auto& tok = tokenizer(dir);
    std::string words;
    for (int i = 0; i < 400; ++i) words += "walk ";
    const auto ids = tok.tokenize(words, 256);
    ASSERT_EQ(ids.size(), 256u);
    EXPECT_EQ(ids.back(), tok.sepId());
    EXPECT_EQ(tok.tokenize(words, 2), (std::vector<int32_t>{tok.clsId(), tok.sepId()}));
    EXPECT_THROW(tok.tokenize("walk", 1), std::runtime_error);
    EXPECT_THROW(tok.encode("caf\xc3"), std::runtime_error);       // truncated sequence
    EXPECT_THROW(tok.encode("\xed\xa0\x80"), std::runtime_error);  // a surrogate
    EXPECT_THROW(tok.encode("\xc0\xaf"), std::runtime_error);      // overlong
    const std::string atLimit(BertTokenizer::kMaxPromptBytes, 'w');
    EXPECT_EQ(tok.encode(atLimit), std::vector<int32_t>{tok.unkId()});
    try {
        tok.encode(atLimit + "w");
        FAIL() << "a prompt over the limit was accepted";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("exceeds the limit"), std::string::npos) << e.what();
    }
}

TEST(BertTokenizer, RefusesBadVocabularies) {
    auto message = [](const std::string& text) {
        try {
            BertTokenizer::fromVocabText(text, "vocab.txt");
        } catch (const std::runtime_error& e) {
            return std::string(e.what());
        }
        return std::string("accepted");
    };
    EXPECT_EQ(message("[PAD]\n[UNK]\n[CLS]\n[SEP]\n[MASK]\nwalk\n"), "accepted");
    EXPECT_EQ(message("[PAD]\n[UNK]\n[CLS]\n[SEP]\nwalk\n"),
              "vocab.txt: vocabulary has no [MASK] token");
    EXPECT_EQ(message("[PAD]\n\n[UNK]\n"), "vocab.txt: line 2: empty token");
    EXPECT_EQ(message("[PAD]\nw\xff\n"), "vocab.txt: line 2: not valid UTF-8");
    // A repeated token keeps its last id, as Hugging Face's load_vocab.
    const auto tok =
        BertTokenizer::fromVocabText("[PAD]\n[UNK]\n[CLS]\n[SEP]\n[MASK]\nwalk\nwalk\n", "v");
    EXPECT_EQ(tok.encode("walk"), std::vector<int32_t>{6});
}

TEST(SentenceEncoder, MatchesTheReferenceEmbeddingsInOnePaddedBatch) {
    COME_REQUIRE_SENTENCE_ENCODER(dir);
    const auto& enc = encoder(dir);
    EXPECT_EQ(enc.sentenceDim(), 384);
    EXPECT_EQ(enc.wordDim(), 384);
    EXPECT_EQ(enc.maxWords(), 256);
    std::vector<std::string> prompts;
    for (const auto& c : golden().at("cases")) prompts.push_back(c.at("text"));
    ASSERT_GE(prompts.size(), 60u);
    const auto out = enc.encode(prompts);
    ASSERT_EQ(out.sentence.sizes(), (std::vector<int64_t>{int64_t(prompts.size()), 384}));
    ASSERT_EQ(out.words.size(1), 256);  // the 2,000-character prompt reaches the maximum
    double worstSentence = 0, worstState = 0;
    size_t withStates = 0;
    for (size_t i = 0; i < prompts.size(); ++i) {
        const auto& c = golden().at("cases")[i];
        const int64_t n = int64_t(c.at("ids").size());
        EXPECT_EQ(out.wordMask[int64_t(i)].sum().item<int64_t>(), n) << prompts[i];
        const auto rows = out.words[int64_t(i)];
        EXPECT_GT(rows.slice(0, 0, n).abs().sum().item<double>(), 0) << prompts[i];
        if (n < rows.size(0)) {
            EXPECT_EQ(rows.slice(0, n).abs().max().item<double>(), 0)
                << "padding rows must be zero: " << prompts[i];
        }
        const double d =
            (out.sentence[int64_t(i)] - toTensor(c.at("embedding"))).abs().max().item<double>();
        worstSentence = std::max(worstSentence, d);
        EXPECT_LE(d, kTolerance) << nlohmann::json(prompts[i]).dump();
        EXPECT_NEAR(out.sentence[int64_t(i)].norm().item<double>(), 1.0, 1e-5);
        if (c.contains("token_states")) {
            ++withStates;
            const auto want = toTensor(c.at("token_states"));
            ASSERT_EQ(want.size(0), n);
            const double s =
                (out.words[int64_t(i)].slice(0, 0, n) - want).abs().max().item<double>();
            worstState = std::max(worstState, s);
            EXPECT_LE(s, kTolerance) << nlohmann::json(prompts[i]).dump();
        }
    }
    EXPECT_GE(withStates, 4u);
    RecordProperty("max_abs_sentence", std::to_string(worstSentence));
    RecordProperty("max_abs_token_state", std::to_string(worstState));
    std::cout << "max abs difference: sentence " << worstSentence << ", token states " << worstState
              << "\n";
}

TEST(SentenceEncoder, EachPromptIsIndependentOfItsBatch) {
    COME_REQUIRE_SENTENCE_ENCODER(dir);
    const auto& enc = encoder(dir);
    const auto alone = enc.encode({"a person walks forward"});
    const auto batch =
        enc.encode({"A man races ahead as fast as he can, then stops and looks back.",
                    "a person walks forward", "x"});
    EXPECT_EQ(alone.words.size(1), 6);
    EXPECT_LE((alone.sentence[0] - batch.sentence[1]).abs().max().item<double>(), 1e-5);
    EXPECT_LE((alone.words[0] - batch.words[1].slice(0, 0, 6)).abs().max().item<double>(), 1e-5);
    // Paraphrases lie closer than different motions.
    const auto s =
        enc.encode({"A person walks forward and turns left.",
                    "Someone strolls and curves toward their left.", "a person swims breaststroke"})
            .sentence;
    EXPECT_GT((s[0] * s[1]).sum().item<double>(), (s[0] * s[2]).sum().item<double>() + 0.1);
    EXPECT_THROW(enc.encode({}), std::runtime_error);
    EXPECT_THROW(enc.encode({"ok", "bad \xff"}), std::runtime_error);
    EXPECT_EQ(enc.encode({"ǅ a person"}).unknownWords,
              (std::vector<std::vector<std::string>>{{"\u01c6"}}));
}

// A copy of the model folder (links to the big files) with one file replaced.
fs::path variantDir(const fs::path& dir, const std::string& name) {
    const fs::path out = come::test::scratchDir(name);
    for (const char* f : {"config.json", "modules.json", "sentence_bert_config.json", "vocab.txt",
                          "model.safetensors"})
        fs::create_symlink(fs::absolute(dir / f), out / f);
    fs::create_directories(out / "1_Pooling");
    fs::create_symlink(fs::absolute(dir / "1_Pooling/config.json"), out / "1_Pooling/config.json");
    return out;
}

void replaceFile(const fs::path& path, const std::string& text) {
    fs::remove(path);
    std::ofstream(path) << text;
}

std::string loadError(const fs::path& dir) {
    try {
        SentenceEncoder::load(dir);
    } catch (const std::runtime_error& e) {
        return e.what();
    }
    return "loaded";
}

TEST(SentenceEncoder, RefusesModelFilesItCannotComputeFaithfully) {
    COME_REQUIRE_SENTENCE_ENCODER(dir);
    EXPECT_NE(loadError(come::test::scratchDir("no_encoder") / "missing").find("not found"),
              std::string::npos);
    auto d = variantDir(dir, "cls_pooling");
    replaceFile(d / "1_Pooling/config.json",
                R"({"word_embedding_dimension": 384, "pooling_mode_cls_token": true,
                    "pooling_mode_mean_tokens": false})");
    EXPECT_NE(loadError(d).find("1_Pooling/config.json: only mean pooling is supported"),
              std::string::npos)
        << loadError(d);
    d = variantDir(dir, "no_normalize");
    replaceFile(d / "modules.json",
                R"([{"type": "sentence_transformers.models.Transformer", "path": ""},
                    {"type": "sentence_transformers.models.Pooling", "path": "1_Pooling"}])");
    EXPECT_NE(loadError(d).find("modules.json: expected 3 modules"), std::string::npos)
        << loadError(d);
    d = variantDir(dir, "tanh_gelu");
    auto config = nlohmann::json::parse(std::ifstream(dir / "config.json"));
    config["hidden_act"] = "gelu_new";
    replaceFile(d / "config.json", config.dump());
    EXPECT_NE(loadError(d).find("field 'hidden_act' must be \"gelu\""), std::string::npos)
        << loadError(d);
    d = variantDir(dir, "too_long");
    replaceFile(d / "sentence_bert_config.json", R"({"max_seq_length": 513})");
    EXPECT_NE(loadError(d).find("'max_seq_length' = 513 outside 2..512"), std::string::npos)
        << loadError(d);
    // Weights: one tensor missing, one mis-shaped.
    auto tensors = come::loadTensors(dir / "model.safetensors");
    d = variantDir(dir, "missing_tensor");
    auto named = [&](const std::map<std::string, torch::Tensor>& m) {
        come::NamedTensors out(m.begin(), m.end());
        return out;
    };
    auto missing = tensors;
    missing.erase("encoder.layer.5.output.dense.weight");
    fs::remove(d / "model.safetensors");
    come::saveTensors(d / "model.safetensors", named(missing));
    EXPECT_NE(loadError(d).find("tensor 'encoder.layer.5.output.dense.weight' is missing"),
              std::string::npos)
        << loadError(d);
    auto misShaped = tensors;
    misShaped["pooler.dense.bias"] = torch::zeros({383});
    come::saveTensors(d / "model.safetensors", named(misShaped));
    EXPECT_NE(loadError(d).find("tensor 'pooler.dense.bias' has shape [383], expected [384]"),
              std::string::npos)
        << loadError(d);
}

}  // namespace
