#pragma once
// `come train mocmae`: the masked contrastive motion autoencoder on a dataset split.
// Configuration file: {"base": "paper"|"embedded"|"tiny", "model": {MoCmaeConfig fields},
// "train": {TrainConfig fields}}; every field defaults to the base's value.
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "model/config.hpp"
#include "model/mocmae.hpp"
#include "train/trainer.hpp"

namespace come::stages {

struct MocmaeStageConfig {
    std::string base = "embedded";
    model::MoCmaeConfig model;
    train::TrainConfig train;

    nlohmann::json toJson() const;
    // Strict; `source` names the file in errors.
    static MocmaeStageConfig fromJson(const nlohmann::json& json, const std::string& source);
    static MocmaeStageConfig byName(const std::string& base);
};

struct StageOptions {
    std::filesystem::path data, out;
    bool resume = false;
    int64_t steps = -1;  // overrides train.steps when >= 0
    int threads = -1;    // overrides train.threads when >= 0
    std::string device;  // overrides train.device when not empty ("cpu", "cuda", "cuda:N")
    int64_t maxStepsThisRun = -1;
};

struct StageResult {
    train::RunResult run;
    int64_t clips = 0;  // training clips in the split
};

StageResult trainMocmae(const MocmaeStageConfig& config, const StageOptions& options);

// The frozen MoCMAE of a finished run (EMA weights, eval mode), with its configuration.
struct FrozenMocmae {
    model::MoCmaeConfig config;
    model::MoCmae net{nullptr};
};
// A finished `come train mocmae` run, or a packaged model directory's MoCMAE.
FrozenMocmae loadMocmaeRun(const std::filesystem::path& runDir);

// Applies the options' step/thread overrides and prepares the run folder.
void applyOverrides(train::TrainConfig& train, const StageOptions& options);

}  // namespace come::stages
