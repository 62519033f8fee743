#pragma once
// Configuration plumbing shared by the stage trainers: a stage configuration file is JSON
//   {"base": "embedded", "model": {...overrides...}, "train": {...overrides...}, ...}
// where "base" names a built-in configuration (paper, embedded, tiny) whose every field the
// overrides may change; unknown fields are errors naming the file and the field.
// A finished stage run folder holds RUN/config.json (written by the Trainer: {"train", "stage"}),
// RUN/weights.safetensors (the EMA weights to ship) and RUN/Mean.npy, RUN/Std.npy.
#include <filesystem>
#include <map>
#include <string>

#include <torch/torch.h>
#include <nlohmann/json.hpp>

#include "tensor/safetensors_torch.hpp"
#include "train/train_config.hpp"

namespace come::stages {

// Reads a small JSON file (bounded size and depth); errors name the file.
nlohmann::json readJsonFile(const std::filesystem::path& path);

// `base` merged with `overrides` (RFC 7386 merge patch; overrides must be an object or null).
nlohmann::json mergeOverrides(const nlohmann::json& base, const nlohmann::json& overrides,
                              const std::string& where);

// Throws naming `where` when `json` has keys outside `allowed`.
void requireKnownKeys(const nlohmann::json& json, std::initializer_list<const char*> allowed,
                      const std::string& where);

// The "base" of a stage configuration file (default "embedded"), after checking that its
// optional "stage" field names `stage`.
std::string stageBase(const nlohmann::json& json, const std::string& stage,
                      const std::string& source);
// `defaults` with the file's "train" overrides applied, validated.
train::TrainConfig mergedTrainConfig(const train::TrainConfig& defaults, const nlohmann::json& json,
                                     const std::string& source);

// The "stage" object of RUN/config.json, checked to be of `expectedStage` ("mocmae", ...).
nlohmann::json readRunStage(const std::filesystem::path& runDir, const std::string& expectedStage);

inline std::filesystem::path runWeightsPath(const std::filesystem::path& runDir) {
    return runDir / "weights.safetensors";
}
std::map<std::string, torch::Tensor> loadRunWeights(const std::filesystem::path& runDir);

// Tensors whose names start with `prefix`, with the prefix removed.
NamedTensors withoutPrefix(const NamedTensors& tensors, const std::string& prefix);

}  // namespace come::stages
