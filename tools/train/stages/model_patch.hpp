#pragma once
// Patching a packaged model directory: a copy of it with some files replaced, written
// atomically. The stages that extend a model (ControlNet, decoder fine-tune) and
// `come package --base-model` share it.
#include <filesystem>
#include <functional>
#include <set>
#include <string>

#include "runtime/model_directory.hpp"

namespace come::stages {

// DIR/model.json alone (the weights are not read).
ModelManifest readModelManifest(const std::filesystem::path& modelDir);

// Whether a safetensors file stores float16 tensors (a model packaged with --half).
bool storedAsHalf(const std::filesystem::path& safetensorsFile);

// Writes `outDir` as a copy of `modelDir`'s files except those named in `replaced`, then calls
// `writeReplacements` with the temporary folder to add the new ones; `outDir` is replaced only
// by a complete folder (it may be `modelDir` itself).
void writePatchedModel(const std::filesystem::path& modelDir, const std::filesystem::path& outDir,
                       const std::set<std::string>& replaced,
                       const std::function<void(const std::filesystem::path&)>& writeReplacements);

}  // namespace come::stages
