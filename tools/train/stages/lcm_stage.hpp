#pragma once
// `come train lcm`: a packaged model's ccDIT distilled into a few-step student
// (train/stages/consistency_distillation), which then ships beside it: RUN/model is the model
// with lcm.safetensors and model.json's "student" (sampler "lcm"). The student starts as a copy
// of the ccDIT (its guidance input zero-initialised, so it starts as the teacher's conditional
// branch); everything else of the model stays as it is, the ControlNet included (its residuals
// feed the student's blocks as they feed the teacher's).
// Configuration: {"base": "embedded"|"paper"|"tiny", "train": {...}, "consistency_interval",
// "guidance_range": [min, max], "default_steps", "storage": "int8"|"half"}.
#include <filesystem>
#include <string>

#include "train/stages/consistency_distillation.hpp"
#include "train/stages/mocmae_stage.hpp"

namespace come::stages {

struct LcmStageConfig {
    std::string base = "embedded";
    train::TrainConfig train;
    StudentSpec student;  // its grid, guidance range and default steps, as model.json states them
    // How lcm.safetensors is stored: int8 with a scale per row (as the shipped ControlNet) or
    // float16.
    std::string storage = "int8";

    nlohmann::json toJson() const;
    static LcmStageConfig fromJson(const nlohmann::json& json, const std::string& source);
    static LcmStageConfig byName(const std::string& base);
};

StageResult distillStudent(const LcmStageConfig& config, const std::filesystem::path& modelDir,
                           const StageOptions& options);

}  // namespace come::stages
