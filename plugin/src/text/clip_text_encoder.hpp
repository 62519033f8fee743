#pragma once
// CLIP as a TextEncoder: the tokenizer plus the text tower. sentence = the projected end-of-text
// feature (encode_text, not normalised); words = the ln_final features of tokens 0..EOT (start
// and end tokens included), masked, trimmed to the longest prompt of the batch.
#include <filesystem>
#include <memory>

#include "text/clip_text_model.hpp"
#include "text/clip_tokenizer.hpp"
#include "text/text_encoder.hpp"

namespace come::text {

class ClipTextEncoder : public TextEncoder {
  public:
    ClipTextEncoder(ClipTokenizer tokenizer, ClipTextTransformer model);
    // Tokenizer from the merges file, tower built from `config` and loaded from a safetensors
    // file in OpenAI or Hugging Face naming.
    static std::unique_ptr<ClipTextEncoder> load(
        const std::filesystem::path& mergesFile, const std::filesystem::path& weights,
        const ClipTextConfig& config = ClipTextConfig::vitB32());

    TextEncoding encode(const std::vector<std::string>& prompts) const override;
    int64_t sentenceDim() const override { return model_->config().embedDim; }
    int64_t wordDim() const override { return model_->config().width; }
    int64_t maxWords() const override { return model_->config().contextLength; }

    // (B, contextLength) int64 ids as clip.tokenize(prompts, truncate=True).
    torch::Tensor tokenize(const std::vector<std::string>& prompts) const;
    const ClipTokenizer& tokenizer() const { return tokenizer_; }
    const ClipTextTransformer& model() const { return model_; }

  private:
    ClipTokenizer tokenizer_;
    ClipTextTransformer model_;
};

}  // namespace come::text
