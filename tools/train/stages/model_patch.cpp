#include "train/stages/model_patch.hpp"

#include "come/skeleton/atomic_file.hpp"
#include "io/safetensors.hpp"
#include "train/stages/stage_config.hpp"

namespace come::stages {

namespace fs = std::filesystem;

ModelManifest readModelManifest(const fs::path& modelDir) {
    const fs::path path = modelDir / "model.json";
    return manifestFromJson(readJsonFile(path), path.string());
}

bool storedAsHalf(const fs::path& safetensorsFile) {
    const auto file = io::SafetensorsFile::open(safetensorsFile);
    for (const auto& t : file.tensors())
        if (t.dtype == io::DType::F16) return true;
    return false;
}

void writePatchedModel(const fs::path& modelDir, const fs::path& outDir,
                       const std::set<std::string>& replaced,
                       const std::function<void(const fs::path&)>& writeReplacements) {
    if (!fs::is_directory(modelDir))
        throw std::runtime_error(modelDir.string() + ": not a model directory");
    replaceDirectoryAtomically(outDir, [&](const fs::path& tmp) {
        // Folders too: a sentence encoder travels with the model in its own folder.
        for (const auto& entry : fs::directory_iterator(modelDir)) {
            if (replaced.count(entry.path().filename().string())) continue;
            if (entry.is_regular_file())
                fs::copy_file(entry.path(), tmp / entry.path().filename());
            else if (entry.is_directory())
                fs::copy(entry.path(), tmp / entry.path().filename(), fs::copy_options::recursive);
        }
        if (writeReplacements) writeReplacements(tmp);
    });
}

}  // namespace come::stages
