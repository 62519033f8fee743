#pragma once
// What a model was trained to do, in its own words: the distinct training captions of a model
// directory with their sentence vectors, and for a prompt the captions closest to it by cosine.
// Users see what the model knows instead of a list of unknown words, and a warning when a
// prompt is far from everything it was trained on.
//
//   training_captions.json         {"format": "come-training-captions", "version": 1,
//                                   "familiar_similarity": 0.55, "captions": ["...", ...]}
//   training_captions.safetensors  "embeddings": (captions, D) float16, unit rows, made by the
//                                   model's own text encoder's familiarityEncoder() when it
//                                   was packaged (D: that encoder's sentenceDim)
//
// `familiar_similarity` is the encoder's threshold below which a prompt counts as unlike the
// training data (each encoder's sentence space has its own scale; the packager writes it).
// Embedding the captions when packaging keeps queries cheap: one prompt is encoded per query.
#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "runtime/prompt_familiarity.hpp"
#include "text/text_encoder.hpp"

namespace come {

class CaptionIndex {
  public:
    // Embeds `captions` with `encoder`, which must be the model's own.
    static std::shared_ptr<const CaptionIndex> build(const text::TextEncoder& encoder,
                                                     std::vector<std::string> captions,
                                                     float familiarSimilarity);
    // The model directory's two files, or null when training_captions.json is absent (models
    // packaged before they existed). Malformed files are errors naming the file and the field.
    static std::shared_ptr<const CaptionIndex> load(const std::filesystem::path& modelDir,
                                                    int64_t sentenceDim);  // the D above
    // Writes both files into `modelDir` (each atomically).
    void save(const std::filesystem::path& modelDir) const;

    // The `count` captions nearest to `prompt`, encoded with the model's `encoder`.
    PromptFamiliarity familiarity(const text::TextEncoder& encoder, const std::string& prompt,
                                  size_t count) const;

    const std::vector<std::string>& captions() const { return captions_; }
    float familiarSimilarity() const { return familiarSimilarity_; }

  private:
    CaptionIndex(std::vector<std::string> captions, float familiarSimilarity,
                 torch::Tensor embeddings);

    std::vector<std::string> captions_;
    float familiarSimilarity_;
    torch::Tensor embeddings_;  // (N, sentenceDim) float32, unit rows
};

// The threshold the packager writes for a text encoder kind ("default", "sentence", "hybrid",
// "clip"),
// calibrated on the Bandai training captions (the numbers are in caption_index.cpp).
float defaultFamiliarSimilarity(const std::string& textEncoderKind);

}  // namespace come
