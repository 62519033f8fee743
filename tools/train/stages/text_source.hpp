#pragma once
// The frozen text encoder a ccDIT trains against and its model directory ships, as `--text
// PATH` names it: a finished `come train text` run (the embedded default encoder, kind
// "default"), or a pretrained sentence encoder's folder (kind "sentence", e.g. the one
// tools/text/fetch_sentence_encoder.py writes), used as it is. Either way the encoder is frozen
// and remembers each caption's encoding (CachingTextEncoder), so a Transformer encoder costs
// training what the embedded one costs.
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
    NamedTensors weights;                            // kind "default": the text model's tensors
    std::optional<text::WordVocabulary> vocabulary;  // kind "default"
    std::filesystem::path sentenceEncoderDir;        // kind "sentence": the folder to ship
};

// A sentence-transformers folder (modules.json, vocab.txt, model.safetensors).
bool isSentenceEncoderFolder(const std::filesystem::path& path);

// Loads either kind; errors name the path.
TextSource loadTextSource(const std::filesystem::path& path);

}  // namespace come::stages
