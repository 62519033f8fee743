#pragma once
// Two frozen encoders read side by side: the embedded word-vocabulary encoder, which keeps the
// words the model was trained on exact (sides, body parts, counts), and a pretrained sentence
// encoder, which carries the meaning of words no training caption uses. The ccDIT cross-attends
// to both token sets and takes both pooled vectors into AdaLN:
//   words    per prompt, the word encoder's real tokens then the sentence encoder's, packed at
//            the front (padding after both); the features are block-separated, so a token says
//            which encoder it came from: word tokens (w, 0), sentence tokens (0, s);
//   sentence (word encoder's vector, sentence encoder's vector);
//   unknownWords the sentence encoder's (what neither encoder can read).
// The word encoder's features come first in both, so a ccDIT trained on the word encoder alone
// can start one for this encoder: its weights, the new inputs' at zero (copyWideningState).
// The nearest-caption hints judge familiarity in the sentence encoder's space alone
// (familiarityEncoder), which is calibrated; the word encoder's pooled space is not.
#include <memory>

#include "text/text_encoder.hpp"

namespace come::text {

class HybridTextEncoder : public TextEncoder {
  public:
    HybridTextEncoder(std::shared_ptr<const TextEncoder> words,
                      std::shared_ptr<const TextEncoder> sentence);

    TextEncoding encode(const std::vector<std::string>& prompts) const override;
    int64_t sentenceDim() const override;
    int64_t wordDim() const override;
    int64_t maxWords() const override;
    const TextEncoder& familiarityEncoder() const override { return *sentence_; }

    const TextEncoder& wordEncoder() const { return *words_; }
    const TextEncoder& sentenceEncoder() const { return *sentence_; }

  private:
    std::shared_ptr<const TextEncoder> words_, sentence_;
};

}  // namespace come::text
