// The hybrid text encoder (text/hybrid_text_encoder): each prompt's word-encoder tokens then its
// sentence-encoder tokens, packed at the front of its row and block-separated in the features,
// both pooled vectors (word encoder's first), independent of the batch, and familiarity
// judged by the sentence encoder alone. Needs the fetched sentence encoder: skips without it,
// fails under CI=true.
#include <gtest/gtest.h>

#include "support/sentence_encoder_dir.hpp"
#include "text/default_text_encoder.hpp"
#include "text/hybrid_text_encoder.hpp"
#include "text/sentence_encoder.hpp"

namespace {

using namespace come::text;

std::shared_ptr<const DefaultTextEncoder> wordEncoder() {
    torch::manual_seed(3);
    DefaultTextConfig c;
    const auto vocabulary = WordVocabulary::build(
        {"A person walks forward.", "A person raises the right hand.", "Someone bows."});
    c.vocabSize = vocabulary.size();
    c.width = 32;
    c.layers = 1;
    c.heads = 4;
    c.mlpWidth = 64;
    c.maxWords = 16;
    c.sentenceDim = 24;
    DefaultTextModel model(c);
    model->eval();
    return std::make_shared<DefaultTextEncoder>(vocabulary, model);
}

TEST(HybridTextEncoder, PacksBothEncodersTokensAndVectors) {
    COME_REQUIRE_SENTENCE_ENCODER(dir);
    const auto words = wordEncoder();
    const std::shared_ptr<const TextEncoder> sentence = SentenceEncoder::load(dir);
    const HybridTextEncoder hybrid(words, sentence);
    EXPECT_EQ(hybrid.wordDim(), 32 + 384);
    EXPECT_EQ(hybrid.sentenceDim(), 24 + 384);
    EXPECT_EQ(hybrid.maxWords(), 16 + sentence->maxWords());
    EXPECT_EQ(&hybrid.familiarityEncoder(), sentence.get());

    const std::vector<std::string> prompts = {
        "A person strolls forward.", "Someone bows deeply and then raises the right hand.", ""};
    const auto h = hybrid.encode(prompts);
    const auto w = words->encode(prompts), s = sentence->encode(prompts);
    ASSERT_EQ(h.words.size(0), 3);
    for (int64_t i = 0; i < 3; ++i) {
        const int64_t la = w.wordMask[i].sum().item<int64_t>();
        const int64_t lb = s.wordMask[i].sum().item<int64_t>();
        ASSERT_EQ(h.wordMask[i].sum().item<int64_t>(), la + lb) << i;
        EXPECT_TRUE(h.wordMask[i].narrow(0, 0, la + lb).all().item<bool>()) << i;
        const auto row = h.words[i];
        EXPECT_TRUE(
            torch::equal(row.narrow(0, 0, la).narrow(1, 0, 32), w.words[i].narrow(0, 0, la)));
        EXPECT_EQ(row.narrow(0, 0, la).narrow(1, 32, 384).abs().max().item<float>(), 0.f);
        EXPECT_TRUE(
            torch::equal(row.narrow(0, la, lb).narrow(1, 32, 384), s.words[i].narrow(0, 0, lb)));
        EXPECT_EQ(row.narrow(0, la, lb).narrow(1, 0, 32).abs().max().item<float>(), 0.f);
        EXPECT_EQ(row.narrow(0, la + lb, row.size(0) - la - lb).abs().sum().item<float>(), 0.f);
    }
    EXPECT_TRUE(torch::equal(h.sentence, torch::cat({w.sentence, s.sentence}, 1)));
    // The sentence encoder reads "strolls" (the word encoder drops it): nothing is unknown.
    EXPECT_TRUE(h.unknownWords[0].empty());
    EXPECT_FALSE(w.unknownWords[0].empty());

    // A prompt's encoding does not depend on its batch.
    const auto alone = hybrid.encode({prompts[0]});
    const int64_t n = alone.words.size(1);
    EXPECT_LT((alone.words[0] - h.words[0].narrow(0, 0, n)).abs().max().item<float>(), 1e-5f);
    EXPECT_LT((alone.sentence[0] - h.sentence[0]).abs().max().item<float>(), 1e-5f);
    EXPECT_THROW(HybridTextEncoder(nullptr, sentence), std::invalid_argument);
}

}  // namespace
