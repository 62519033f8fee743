#pragma once
// `come train ccdit`: the cross-condition diffusion transformer on standardised MoCMAE latents.
//   latents: the frozen MoCMAE (EMA weights, eval mode) encodes each training crop on the fly;
//            per-channel mean/std measured once over the training set's centred windows
//            (LatentStats) standardise them
//   text:    the frozen text encoder (a `come train text` run or a pretrained sentence encoder
//            folder: train/stages/text_source), each caption encoded once; 10% of the clips
//            (conditionDropProbability) get the empty prompt "" instead of their caption:
//            generateBatch's unconditional branch is exactly encode("")
//   loss:    w_t * MSE(prediction, target) over valid tokens, t uniform in [0, 1000), target
//            v / eps / x0 (model.target), w_t Stable-Min-SNR (gamma, phi) expressed for that
//            target, or 1 with useStableMinSnr off; zeroTerminalSnr picks the schedule
// The text dimensions (sentenceDim, wordDim, maxWords) and latentDim / maxLatentTokens always
// come from the text encoder and MoCMAE runs, whatever the configuration says.
// Configuration: {"base": ..., "model": {CcditConfig fields}, "train": {...},
// "balance": {"by": "content", "power": 1}} (train/class_balance.hpp; off by default).
#include "model/config.hpp"
#include "runtime/model_directory.hpp"
#include "train/caption_augmentation.hpp"
#include "train/class_balance.hpp"
#include "train/stages/mocmae_stage.hpp"
#include "train/stages/motion_batches.hpp"

namespace come::stages {

struct CcditStageConfig {
    std::string base = "embedded";
    model::CcditConfig model;
    train::TrainConfig train;
    train::BalanceConfig balance;  // class-balanced sampling of the clips (off by default)
    train::CaptionAugmentationConfig augmentation;  // caption rewrites (off by default)

    nlohmann::json toJson() const;
    static CcditStageConfig fromJson(const nlohmann::json& json, const std::string& source);
    static CcditStageConfig byName(const std::string& base);
};

struct CcditRuns {
    std::filesystem::path mocmae;
    std::filesystem::path text;  // what loadTextSource reads (train/stages/text_source)
    // Optional: a packaged model whose ccDIT the new one starts from (same configuration, text
    // inputs possibly widened: the new features' weights start at zero).
    std::optional<std::filesystem::path> init;
};

// Trains, then (unless stopped early) writes RUN/weights.safetensors and the complete model
// directory RUN/model.
StageResult trainCcdit(const CcditStageConfig& config, const CcditRuns& runs,
                       const StageOptions& options);

// Per-channel statistics of the MoCMAE latents over the valid tokens of the given clips.
LatentStats measureLatentStats(model::MoCmae mocmae, const MotionClips& data, int maxFrames);

// Stable-Min-SNR weight of each clip for the chosen target (see the header comment).
torch::Tensor diffusionLossWeights(const model::CcditConfig& config, const torch::Tensor& snr);

}  // namespace come::stages
