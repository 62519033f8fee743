// CLIP's tokenizer against the golden cases recorded from openai/CLIP (../shared/golden/clip):
// cleaned text, regex pieces, BPE ids and token strings, decode, the 77-long arrays and the
// end-of-text index must all match exactly.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "support/shared_dir.hpp"
#include "text/clip_tokenizer.hpp"

namespace {

using come::text::ClipTokenizer;

std::string fromHex(const std::string& hex) {
    std::string out;
    for (size_t i = 0; i + 1 < hex.size(); i += 2)
        out.push_back(char(std::stoi(hex.substr(i, 2), nullptr, 16)));
    return out;
}

class ClipTokenizerGolden : public ::testing::Test {
  protected:
    static void SetUpTestSuite() {
        const auto shared = come::test::sharedDir();
        if (!shared) return;
        const auto merges = *shared / "data/clip/bpe_simple_vocab_16e6.txt.gz";
        const auto golden = *shared / "golden/clip/tokenizer.json";
        if (!std::filesystem::exists(merges) || !std::filesystem::exists(golden)) return;
        tokenizer_ = new ClipTokenizer(ClipTokenizer::fromFile(merges));
        golden_ = new nlohmann::json(nlohmann::json::parse(std::ifstream(golden)));
    }
    static void TearDownTestSuite() {
        delete tokenizer_;
        delete golden_;
        tokenizer_ = nullptr;
        golden_ = nullptr;
    }
    void SetUp() override {
        if (!tokenizer_) GTEST_SKIP() << "../shared/data/clip or golden/clip missing; skipping";
    }
    static ClipTokenizer* tokenizer_;
    static nlohmann::json* golden_;
};
ClipTokenizer* ClipTokenizerGolden::tokenizer_ = nullptr;
nlohmann::json* ClipTokenizerGolden::golden_ = nullptr;

TEST_F(ClipTokenizerGolden, VocabularyLayout) {
    const auto& g = *golden_;
    EXPECT_EQ(tokenizer_->vocabSize(), g.at("vocab_size").get<int>());
    EXPECT_EQ(tokenizer_->sotToken(), g.at("sot_token").get<int>());
    EXPECT_EQ(tokenizer_->eotToken(), g.at("eot_token").get<int>());
    for (const auto& check : g.at("vocab_spot_checks"))
        EXPECT_EQ(tokenizer_->tokenString(check[0].get<int>()), check[1].get<std::string>())
            << "id " << check[0];
    const auto table = come::text::clipBytesToUnicode();
    const auto& order = g.at("byte_encoder").at("order_of_bytes");
    const auto& cps = g.at("byte_encoder").at("codepoints");
    ASSERT_EQ(order.size(), 256u);
    for (size_t i = 0; i < 256; ++i)
        EXPECT_EQ(uint32_t(table[order[i].get<size_t>()]), cps[i].get<uint32_t>())
            << "byte " << order[i];
    EXPECT_THROW(tokenizer_->tokenString(49408), std::runtime_error);
    EXPECT_THROW(tokenizer_->tokenString(-1), std::runtime_error);
}

TEST_F(ClipTokenizerGolden, EveryCaseMatchesExactly) {
    const auto& cases = golden_->at("cases");
    ASSERT_EQ(cases.size(), 43u);
    for (const auto& c : cases) {
        const std::string text = fromHex(c.at("text_utf8_hex").get<std::string>());
        ASSERT_EQ(text, c.at("text").get<std::string>());
        SCOPED_TRACE("case " + std::to_string(c.at("index").get<int>()) + " (" +
                     c.at("category").get<std::string>() + "): " + text);
        const std::string cleaned = tokenizer_->cleanText(text);
        EXPECT_EQ(cleaned, c.at("cleaned_text").get<std::string>());
        EXPECT_EQ(tokenizer_->preTokenize(cleaned),
                  c.at("pre_tokens").get<std::vector<std::string>>());
        const auto ids = tokenizer_->encode(text);
        EXPECT_EQ(ids, c.at("bpe_ids").get<std::vector<int32_t>>());
        std::vector<std::string> strings;
        for (int32_t id : ids) strings.push_back(tokenizer_->tokenString(id));
        EXPECT_EQ(strings, c.at("bpe_tokens").get<std::vector<std::string>>());
        EXPECT_EQ(tokenizer_->decode(ids), c.at("decoded").get<std::string>());
        const auto tokens = tokenizer_->tokenize(text, 77, true);
        EXPECT_EQ(tokens, c.at("tokens_77").get<std::vector<int32_t>>());
        const auto eot = std::max_element(tokens.begin(), tokens.end()) - tokens.begin();
        EXPECT_EQ(eot, c.at("eot_index").get<int64_t>());
        if (c.at("raises_without_truncate").get<bool>()) {
            EXPECT_THROW(tokenizer_->tokenize(text, 77, false), std::runtime_error);
        } else {
            EXPECT_EQ(tokenizer_->tokenize(text, 77, false), tokens);
        }
    }
}

TEST_F(ClipTokenizerGolden, RejectsInvalidInput) {
    EXPECT_THROW(tokenizer_->encode("bad \xff utf8"), std::runtime_error);
    EXPECT_THROW(tokenizer_->encode(std::string(ClipTokenizer::kMaxPromptBytes + 1, 'a')),
                 std::runtime_error);
    EXPECT_THROW(tokenizer_->tokenize("a", 1), std::runtime_error);
    EXPECT_THROW(tokenizer_->decode({50000}), std::runtime_error);
    // Long but bounded input encodes (a single long "word" exercises many merge rounds).
    const auto ids = tokenizer_->encode(std::string(4000, 'x') + " walks");
    EXPECT_FALSE(ids.empty());
}

TEST_F(ClipTokenizerGolden, BehaviourBeyondTheGoldenCases) {
    // Python str.lower() details: final sigma, dotted capital I (two code points).
    EXPECT_EQ(tokenizer_->cleanText("ΟΔΟΣ ΣΑ"), "οδος σα");
    EXPECT_EQ(tokenizer_->cleanText("İ"), "i\xcc\x87");
    // html.unescape twice, longest legacy prefix, numeric references (Windows-1252 remap, invalid
    // code points dropped, out of range -> U+FFFD).
    EXPECT_EQ(tokenizer_->cleanText("&amp;lt;b&amp;gt;"), "<b>");
    EXPECT_EQ(tokenizer_->cleanText("&copyright; &#x80; &#1; &#99999999;"),
              "\xc2\xa9right; \xe2\x82\xac \xef\xbf\xbd");
    EXPECT_EQ(tokenizer_->cleanText("&notit; &#65;&#x42;&#X43"), "\xc2\xacit; abc");
    EXPECT_EQ(tokenizer_->cleanText("&unknownentity; &#; &"), "&unknownentity; &#; &");
    // \s collapses (NBSP, ideographic space), str.strip() also removes U+001C..U+001F.
    EXPECT_EQ(tokenizer_->cleanText("\x1f a\xc2\xa0\xc2\xa0"
                                    "b\xe3\x80\x80"
                                    "c \x1c"),
              "a b c");
    // IGNORECASE: long s matches the 's contraction.
    EXPECT_EQ(tokenizer_->preTokenize("'\xc5\xbftop"),
              (std::vector<std::string>{"'\xc5\xbf", "top"}));
    EXPECT_EQ(tokenizer_->preTokenize("wow!'s x2"),
              (std::vector<std::string>{"wow", "!'", "s", "x", "2"}));
    // Decode replaces invalid UTF-8 from partial byte tokens with U+FFFD.
    const auto ids = tokenizer_->encode("走");
    ASSERT_GE(ids.size(), 2u);
    EXPECT_NE(tokenizer_->decode({ids[0]}).find("\xef\xbf\xbd"), std::string::npos);
}

TEST(ClipTokenizerFile, RejectsMalformedMergesFiles) {
    EXPECT_THROW(ClipTokenizer::fromMergesText("header\na b\n", "short.txt", 5),
                 std::runtime_error);
    try {
        ClipTokenizer::fromMergesText("header\na b\nc d e\n", "bad.txt", 2);
        FAIL() << "accepted a three-symbol merge line";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("bad.txt: line 3"), std::string::npos) << e.what();
    }
    EXPECT_THROW(ClipTokenizer::fromMergesText("header\n\xff\xfe x\n", "utf.txt", 1),
                 std::runtime_error);
    const auto dir = come::test::scratchDir("merges");
    std::ofstream(dir / "corrupt.gz", std::ios::binary)
        << std::string("\x1f\x8b\x08\x00garbage", 12);
    EXPECT_THROW(ClipTokenizer::fromFile(dir / "corrupt.gz"), std::runtime_error);
    EXPECT_THROW(ClipTokenizer::fromFile(dir / "missing.gz"), std::runtime_error);
    // A tiny hand-made vocabulary: ranks decide the merge order.
    const auto tok = ClipTokenizer::fromMergesText("#version\nl o\nlo w</w>\n", "tiny.txt", 2);
    EXPECT_EQ(tok.vocabSize(), 512 + 2 + 2);
    EXPECT_EQ(tok.encode("low"), (std::vector<int32_t>{513}));
    EXPECT_EQ(tok.tokenString(513), "low</w>");
    EXPECT_EQ(tok.decode(tok.encode("low lo")), "low lo ");
}

}  // namespace

namespace {

// Random strings of exotic characters, cleaned and pre-tokenised by CPython + the regex module
// (tools/text/generate_pretokenize_cases.py): the C++ cleaning and regex must agree on each.
TEST_F(ClipTokenizerGolden, MatchesPythonOnRandomExoticText) {
    const auto path = come::test::sourceDir() / "tests/text/data/clip_pretokenize_cases.json";
    const auto doc = nlohmann::json::parse(std::ifstream(path));
    const auto& cases = doc.at("cases");
    ASSERT_GE(cases.size(), 400u);
    size_t mismatches = 0;
    for (const auto& c : cases) {
        const std::string text = c.at("text");
        const std::string cleaned = tokenizer_->cleanText(text);
        const auto pieces = tokenizer_->preTokenize(c.at("cleaned").get<std::string>());
        if (cleaned != c.at("cleaned").get<std::string>() ||
            pieces != c.at("pieces").get<std::vector<std::string>>()) {
            ++mismatches;
            ADD_FAILURE() << "text " << nlohmann::json(text).dump() << ": cleaned "
                          << nlohmann::json(cleaned).dump() << " vs " << c.at("cleaned").dump()
                          << ", pieces " << nlohmann::json(pieces).dump() << " vs "
                          << c.at("pieces").dump();
        }
        EXPECT_NO_THROW(tokenizer_->tokenize(text));
    }
    EXPECT_EQ(mismatches, 0u);
}

}  // namespace
