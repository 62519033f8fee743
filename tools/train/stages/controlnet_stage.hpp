#pragma once
// `come train controlnet`: COME-ControlNet on a packaged model directory (MoCMAE, text encoder
// and ccDIT frozen). The branch starts as a copy of the ccDIT trunk with zero output layers, so
// training starts from the uncontrolled model. Each clip's control is its own ground-truth
// pelvis path under one of three masks (dense: every frame; sparse: a few random keyframes;
// end: the last frame only). Loss: the ccDIT's weighted diffusion loss plus
// controlLossWeight x the squared pelvis error (m^2) on constrained frames of the decoded clean
// prediction (latent x0 -> MoCMAE decoder -> features -> rootPositionsFromFeatures), measured
// against control_target: "path", the clip's own pelvis path (the control signal itself), or
// "decoded", the path the decoder gives for the clip's own latent. The decoder drifts from the
// real path (decimetres over a clip), so against "path" the control loss pulls low-noise
// predictions off the clean latent the diffusion loss asks for; "decoded" asks for the same
// latent as the diffusion loss, and the drift that remains is the root path fit's to remove.
// Writes RUN/weights.safetensors and RUN/model (the input model with the ControlNet added).
// Configuration: {"base": ..., "model": {ControlNetConfig fields}, "train": {...},
// "control_loss_weight": 1.0, "control_target": "path", "dense_fraction": 0.34,
// "sparse_fraction": 0.33, "balance": {...}, "init": "trunk"} (train/class_balance.hpp; off by
// default). init "model" continues the model's own ControlNet (its configuration kept) instead
// of a fresh copy of the trunk: a fine-tuned ccDIT's ControlNet refreshed on the new data.
// "path_warp" (train/path_warp.hpp) bends training clips' paths into turns the data lacks
// before they are encoded; validation stays on the clips' own paths.
#include <filesystem>

#include "model/config.hpp"
#include "train/class_balance.hpp"
#include "train/path_warp.hpp"
#include "train/stages/mocmae_stage.hpp"

namespace come::stages {

struct ControlNetStageConfig {
    std::string base = "embedded";
    model::ControlNetConfig model;
    train::TrainConfig train;
    train::BalanceConfig balance;  // class-balanced sampling of the clips (off by default)
    double controlLossWeight = 1.0;
    std::string controlTarget = "path";  // "path" | "decoded"
    double denseFraction = 0.34;         // the rest after sparse is end-point only
    double sparseFraction = 0.33;
    std::string init = "trunk";      // "trunk" | "model"
    train::PathWarpConfig pathWarp;  // training clips' paths bent where users draw (off by default)

    nlohmann::json toJson() const;
    static ControlNetStageConfig fromJson(const nlohmann::json& json, const std::string& source);
    static ControlNetStageConfig byName(const std::string& base);
};

StageResult trainControlNet(const ControlNetStageConfig& config,
                            const std::filesystem::path& modelDir, const StageOptions& options);

// Copies the model directory `modelDir` to `outDir` (atomically) with the ControlNet of the
// finished run `controlnetRun` added.
void addControlNetToModel(const std::filesystem::path& modelDir,
                          const std::filesystem::path& controlnetRun,
                          const std::filesystem::path& outDir);

}  // namespace come::stages
