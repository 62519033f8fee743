#pragma once
// The one interface every text encoder implements (CLIP, the embedded default, the sentence
// encoder and the hybrid of the last two): a batch of
// prompts in, a sentence vector and masked per-word vectors out.
#include <torch/torch.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace come::text {

// The most prompts one encode() call takes: bounds the memory of a batch.
inline constexpr size_t kMaxPromptsPerBatch = 4096;

struct TextEncoding {
    torch::Tensor sentence;  // (B, sentenceDim) float32, on the encoder's device
    torch::Tensor words;     // (B, L, wordDim) float32, L <= maxWords (longest prompt of the batch)
    torch::Tensor wordMask;  // (B, L) bool, true = real token
    // Per prompt, the words the encoder does not know (in order of appearance; empty for
    // encoders with an open vocabulary such as CLIP's byte-level BPE).
    std::vector<std::vector<std::string>> unknownWords;
};

class TextEncoder {
  public:
    virtual ~TextEncoder() = default;
    // Encodes a batch; each prompt's outputs do not depend on the other prompts of the batch.
    virtual TextEncoding encode(const std::vector<std::string>& prompts) const = 0;
    virtual int64_t sentenceDim() const = 0;
    virtual int64_t wordDim() const = 0;
    virtual int64_t maxWords() const = 0;
    // The encoder whose sentence vectors say how alike two prompts are (the nearest-caption
    // hints): itself, or for a combination of encoders the one whose space is calibrated.
    virtual const TextEncoder& familiarityEncoder() const { return *this; }
};

}  // namespace come::text
