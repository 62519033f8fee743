#pragma once
// The embedded default text encoder behind the TextEncoder interface: WordVocabulary ids
// (<bos> first, then one id per word) through DefaultTextModel. Unknown words map to <unk> and
// are reported per prompt; prompts longer than maxWords - 1 words are cut (and the cut words
// reported as unknown too, so nothing is dropped silently).
#include <memory>

#include "text/default_text_model.hpp"
#include "text/text_encoder.hpp"
#include "text/word_vocabulary.hpp"

namespace come::text {

struct DefaultTextBatch {
    torch::Tensor ids;   // (B, L) int64, <bos> first, kPad after the words
    torch::Tensor mask;  // (B, L) bool
    std::vector<std::vector<std::string>> unknownWords;
};

class DefaultTextEncoder : public TextEncoder {
  public:
    // The model's vocabSize must equal the vocabulary's size.
    DefaultTextEncoder(WordVocabulary vocabulary, DefaultTextModel model);

    // Ids and mask for a batch, L = the longest prompt's length (training uses this directly).
    DefaultTextBatch prepare(const std::vector<std::string>& prompts) const;
    // Runs in eval mode without gradients.
    TextEncoding encode(const std::vector<std::string>& prompts) const override;
    int64_t sentenceDim() const override { return model_->config().sentenceDim; }
    int64_t wordDim() const override { return model_->config().width; }
    int64_t maxWords() const override { return model_->config().maxWords; }

    const WordVocabulary& vocabulary() const { return vocabulary_; }
    DefaultTextModel& model() { return model_; }
    const DefaultTextModel& model() const { return model_; }

  private:
    WordVocabulary vocabulary_;
    DefaultTextModel model_;
};

}  // namespace come::text
