#pragma once
// The frozen text encoder a ccDIT trains against and its model directory ships, as `--text
// PATH` names it: a finished `come train text` run or a packaged model's word encoder (the
// embedded default encoder, kind "default"), a pretrained sentence encoder's folder (kind
// "sentence", e.g. the one tools/text/fetch_sentence_encoder.py writes), or a hybrid text
// file naming one of each (kind "hybrid", text/hybrid_text_encoder):
//   {"format": "come-hybrid-text", "version": 1, "words": PATH, "sentence": PATH}
// (paths relative to the file's folder). The encoders are frozen and remember each caption's
// encoding (CachingTextEncoder), so a Transformer encoder costs training what the embedded one
// costs.
#include <filesystem>
#include <memory>
#include <optional>

#include "runtime/model_directory.hpp"
#include "text/text_encoder.hpp"
#include "text/word_vocabulary.hpp"

namespace come::stages {

struct TextSource {
    std::filesystem::path path;
    TextEncoderSpec spec;  // what model.json records
    std::shared_ptr<const text::TextEncoder> encoder;
    NamedTensors weights;  // "default", "hybrid": the word encoder's tensors
    std::optional<text::WordVocabulary> vocabulary;  // "default", "hybrid"
    std::filesystem::path sentenceEncoderDir;        // "sentence", "hybrid": the folder to ship
};

// A sentence-transformers folder (modules.json, vocab.txt, model.safetensors).
bool isSentenceEncoderFolder(const std::filesystem::path& path);

// Loads any of them; errors name the path.
TextSource loadTextSource(const std::filesystem::path& path);

}  // namespace come::stages
