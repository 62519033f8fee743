#pragma once
// `come train decoder`: fine-tunes the MoCMAE decoder of a packaged model directory with its
// encoder frozen. The latent space stays exactly the one the ccDIT and ControlNet were trained
// in (the encoder does not change), so a model whose autoencoder stopped short of converging
// can be given a better decoder afterwards without retraining the diffusion stages. Each step
// encodes real clips (posterior mean, no masking), decodes them and minimises the MoCMAE
// reconstruction loss (SmoothL1 on features + alpha x SmoothL1 on frame differences), plus,
// with root_position_weight > 0, that weight x the mean distance (metres) between the pelvis
// paths the decoded and the real features integrate to (lower drift, at some pose error: the
// default model's card measures both).
// Writes RUN/weights.safetensors (the whole MoCMAE, EMA) and RUN/model (the input model with
// that MoCMAE, stored as the input stored it).
// Configuration: {"base": ..., "train": {...}, "root_position_weight": 0}.
#include <filesystem>

#include "train/stages/mocmae_stage.hpp"

namespace come::stages {

struct DecoderStageConfig {
    std::string base = "embedded";
    train::TrainConfig train;
    double rootPositionWeight = 0.0;

    nlohmann::json toJson() const;
    static DecoderStageConfig fromJson(const nlohmann::json& json, const std::string& source);
    static DecoderStageConfig byName(const std::string& base);
};

StageResult trainDecoder(const DecoderStageConfig& config, const std::filesystem::path& modelDir,
                         const StageOptions& options);

// Copies the model directory `modelDir` to `outDir` (atomically) with the MoCMAE weights of the
// finished decoder run `decoderRun`.
void replaceMocmaeInModel(const std::filesystem::path& modelDir,
                          const std::filesystem::path& decoderRun,
                          const std::filesystem::path& outDir);

}  // namespace come::stages
