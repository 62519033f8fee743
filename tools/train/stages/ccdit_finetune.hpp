#pragma once
// The ccDIT phase of `come train finetune`: a packaged model's ccDIT trained further on another
// dataset (a studio's own takes imported with `come import`), the rest of the model frozen as it
// ships: its MoCMAE, its text encoder, its latent statistics, and its feature statistics (the new
// clips are normalised by the model's Mean/Std, so the decoder and a kept ControlNet still fit).
// The weights start from the model's and the EMA from them, so a short run moves the model toward
// the new data instead of starting over. Writes RUN/weights.safetensors and RUN/model: the model
// with the new ccDIT, the dataset's frequent captions as its examples, and its training captions
// the model's followed by the dataset's new ones (the nearest-caption hints know both).
// Configuration: {"base": "embedded", "train": {...}, "balance": {...}}.
#include <filesystem>
#include <string>
#include <vector>

#include "runtime/model_directory.hpp"
#include "train/class_balance.hpp"
#include "train/stages/mocmae_stage.hpp"
#include "train/stages/motion_batches.hpp"

namespace come::stages {

struct CcditFinetuneConfig {
    std::string base = "embedded";
    train::TrainConfig train;
    train::BalanceConfig balance;

    nlohmann::json toJson() const;
    static CcditFinetuneConfig fromJson(const nlohmann::json& json, const std::string& source);
    static CcditFinetuneConfig byName(const std::string& base);
};

// How much of a dataset's caption text a model's text encoder hears: the embedded encoder
// drops words outside its vocabulary, so a fine-tune cannot teach them (`come train finetune`
// warns before training and lists them in the card).
struct CaptionCoverage {
    int64_t captions = 0, words = 0, unknownWords = 0;
    std::vector<std::pair<std::string, int64_t>> mostFrequentUnknown;  // at most 10
    double knownShare() const { return words ? 1.0 - double(unknownWords) / double(words) : 1.0; }
};
CaptionCoverage captionCoverage(const text::TextEncoder& encoder, const MotionClips& data);

StageResult fineTuneCcdit(const CcditFinetuneConfig& config, const std::filesystem::path& modelDir,
                          const StageOptions& options);

// The model's held-out diffusion loss on `data` (normalised by the model's statistics): the same
// fixed draws for every model, so a base model and its fine-tune compare directly.
train::Values heldOutDiffusionLoss(const LoadedModel& model, const MotionClips& data);

}  // namespace come::stages
