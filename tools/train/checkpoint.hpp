#pragma once
// Crash-safe checkpoints in a run directory:
//   RUN/checkpoints/step-0001000/{model,ema,optimizer}.safetensors + state.json
//   RUN/checkpoints/latest          one line: the name of the newest complete checkpoint
// A checkpoint is written into a temporary folder, every file fsynced, the folder renamed into
// place, and only then is `latest` replaced (atomically). A process killed at any moment leaves
// the previous checkpoint intact and `latest` pointing at a complete one. The newest K are kept.
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tensor/safetensors_torch.hpp"

namespace come::train {

struct Checkpoint {
    int64_t step = 0;
    // One safetensors file per entry: "model" -> model.safetensors. Names are [a-z0-9_]+.
    std::map<std::string, NamedTensors> tensorFiles;
    // Everything that is not a tensor (optimizer step counts, RNG states, ...), in state.json.
    nlohmann::json state = nlohmann::json::object();
};

struct LoadedCheckpoint {
    int64_t step = 0;
    std::filesystem::path dir;
    std::map<std::string, std::map<std::string, torch::Tensor>> tensorFiles;
    nlohmann::json state;
};

class CheckpointStore {
  public:
    // `dir` is RUN/checkpoints (created on the first save); `keep` >= 1 checkpoints are kept.
    CheckpointStore(std::filesystem::path dir, int keep);

    const std::filesystem::path& dir() const { return dir_; }
    // Writes the checkpoint as described above and returns its folder. Saving a step that is
    // already the latest checkpoint is a no-op (the step determines the state).
    std::filesystem::path save(const Checkpoint& checkpoint);
    // The folder `latest` names, or, when there is no pointer yet, the highest complete step
    // folder; nullopt when there is no checkpoint at all. A pointer naming a missing or
    // malformed folder is an error.
    std::optional<std::filesystem::path> latest() const;
    std::optional<LoadedCheckpoint> loadLatest() const;
    // Loads one checkpoint folder, validating state.json and every listed tensor file.
    static LoadedCheckpoint load(const std::filesystem::path& checkpointDir);
    // The complete checkpoints present, ascending by step.
    std::vector<std::pair<int64_t, std::filesystem::path>> list() const;

    static std::string folderName(int64_t step);  // "step-0001000"

  private:
    void prune(const std::filesystem::path& keepAlways) const;
    std::filesystem::path dir_;
    int keep_;
};

// fsync a folder so that renames inside it survive a power loss (best effort on other errors).
void syncDirectory(const std::filesystem::path& dir);

}  // namespace come::train
