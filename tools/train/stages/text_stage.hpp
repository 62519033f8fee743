#pragma once
// `come train text`: the embedded default text encoder (paper appendix A.2's text-to-motion
// retrieval use). The WordVocabulary is built from the training captions; DefaultTextModel's
// sentence vector is aligned by symmetric InfoNCE with the frozen MoCMAE's pooled latent of the
// captioned clip (through a small trainable motion head, dropped afterwards). Clips sharing a
// caption are not counted as each other's negatives.
// Configuration: {"base": ..., "text": {DefaultTextConfig fields but vocab_size},
// "train": {...}, "temperature": 0.07, "min_word_count": 1, "motion_head_width": 256}.
#include <filesystem>
#include <memory>

#include "text/default_text_encoder.hpp"
#include "train/stages/mocmae_stage.hpp"

namespace come::stages {

struct TextStageConfig {
    std::string base = "embedded";
    text::DefaultTextConfig text;  // vocabSize is set from the vocabulary
    train::TrainConfig train;
    double temperature = 0.07;
    int64_t minWordCount = 1;
    int64_t motionHeadWidth = 256;

    nlohmann::json toJson() const;
    static TextStageConfig fromJson(const nlohmann::json& json, const std::string& source);
    static TextStageConfig byName(const std::string& base);
};

StageResult trainTextEncoder(const TextStageConfig& config, const std::filesystem::path& mocmaeRun,
                             const StageOptions& options);

// The frozen text encoder of a finished run.
struct FrozenTextEncoder {
    text::DefaultTextConfig config;
    std::shared_ptr<text::DefaultTextEncoder> encoder;
    NamedTensors weights;  // the text model's tensors (for packaging)
};
FrozenTextEncoder loadTextRun(const std::filesystem::path& runDir);

}  // namespace come::stages
