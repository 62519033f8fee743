#pragma once
// A frozen text encoder with a per-prompt memory: training conditions on the same few thousand
// captions for hours, so each is encoded once and training with a pretrained Transformer
// encoder costs what it costs with the small embedded one. Each prompt's outputs do not depend
// on the rest of its batch (the TextEncoder contract), so a batch is assembled from cached rows,
// padded with zeros to its longest prompt, and equals what the wrapped encoder would return (to
// rounding: each prompt is encoded alone, so its encoding never depends on a batch).
#include <cstddef>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "text/text_encoder.hpp"

namespace come::text {

class CachingTextEncoder : public TextEncoder {
  public:
    // Holds at most `maxBytes` of encodings; prompts past that are encoded on every call.
    explicit CachingTextEncoder(std::shared_ptr<const TextEncoder> inner,
                                size_t maxBytes = size_t{1} << 30);

    TextEncoding encode(const std::vector<std::string>& prompts) const override;
    int64_t sentenceDim() const override { return inner_->sentenceDim(); }
    int64_t wordDim() const override { return inner_->wordDim(); }
    int64_t maxWords() const override { return inner_->maxWords(); }
    const TextEncoder& familiarityEncoder() const override { return inner_->familiarityEncoder(); }

    size_t cachedPrompts() const;
    const std::shared_ptr<const TextEncoder>& inner() const { return inner_; }

  private:
    struct Entry {
        torch::Tensor sentence;  // (sentenceDim,)
        torch::Tensor words;     // (length, wordDim): the prompt's real tokens only
        std::vector<std::string> unknownWords;
    };
    std::shared_ptr<const TextEncoder> inner_;
    size_t maxBytes_;
    mutable std::mutex mutex_;
    mutable std::map<std::string, Entry> cache_;
    mutable size_t bytes_ = 0;
};

}  // namespace come::text
