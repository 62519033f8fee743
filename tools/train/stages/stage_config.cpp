#include "train/stages/stage_config.hpp"

#include <stdexcept>

#include "come/skeleton/atomic_file.hpp"

namespace come::stages {

namespace fs = std::filesystem;

nlohmann::json readJsonFile(const fs::path& path) {
    const std::string text = readFileLimited(path, size_t{4} << 20);
    try {
        return nlohmann::json::parse(text,
                                     [](int depth, nlohmann::json::parse_event_t, nlohmann::json&) {
                                         if (depth > 16)
                                             throw std::runtime_error("nesting deeper than 16");
                                         return true;
                                     });
    } catch (const std::exception& e) {
        throw std::runtime_error(path.string() + ": invalid JSON: " + e.what());
    }
}

nlohmann::json mergeOverrides(const nlohmann::json& base, const nlohmann::json& overrides,
                              const std::string& where) {
    if (overrides.is_null()) return base;
    if (!overrides.is_object()) throw std::runtime_error(where + ": must be a JSON object");
    nlohmann::json merged = base;
    merged.merge_patch(overrides);
    return merged;
}

void requireKnownKeys(const nlohmann::json& json, std::initializer_list<const char*> allowed,
                      const std::string& where) {
    if (!json.is_object()) throw std::runtime_error(where + ": must be a JSON object");
    for (const auto& item : json.items()) {
        bool known = false;
        for (const char* key : allowed) known = known || item.key() == key;
        if (!known) {
            std::string list;
            for (const char* key : allowed) list += std::string(list.empty() ? "" : ", ") + key;
            throw std::runtime_error(where + ": unknown field \"" + item.key() +
                                     "\" (known: " + list + ")");
        }
    }
}

nlohmann::json readRunStage(const fs::path& runDir, const std::string& expectedStage) {
    const fs::path path = runDir / "config.json";
    if (!fs::exists(path))
        throw std::runtime_error(runDir.string() + ": not a training run folder (no config.json)");
    const nlohmann::json doc = readJsonFile(path);
    if (!doc.is_object() || !doc.contains("stage") || !doc["stage"].is_object())
        throw std::runtime_error(path.string() + ": has no stage object");
    const nlohmann::json& stage = doc["stage"];
    if (!stage.contains("stage") || !stage["stage"].is_string() ||
        stage["stage"].get<std::string>() != expectedStage)
        throw std::runtime_error(path.string() + ": is not a \"" + expectedStage + "\" run");
    if (!fs::exists(runWeightsPath(runDir)))
        throw std::runtime_error(runDir.string() +
                                 ": the run has not finished (no weights.safetensors); "
                                 "complete it with --resume");
    return stage;
}

std::map<std::string, torch::Tensor> loadRunWeights(const fs::path& runDir) {
    return loadTensors(runWeightsPath(runDir));
}

NamedTensors withoutPrefix(const NamedTensors& tensors, const std::string& prefix) {
    NamedTensors out;
    for (const auto& [name, tensor] : tensors)
        if (name.compare(0, prefix.size(), prefix) == 0)
            out.emplace_back(name.substr(prefix.size()), tensor);
    return out;
}

std::string stageBase(const nlohmann::json& json, const std::string& stage,
                      const std::string& source) {
    if (json.contains("stage") && json["stage"] != stage)
        throw std::runtime_error(source + ": stage: must be \"" + stage + "\"");
    if (!json.contains("base")) return "embedded";
    if (!json["base"].is_string()) throw std::runtime_error(source + ": base: not a string");
    return json["base"].get<std::string>();
}

train::TrainConfig mergedTrainConfig(const train::TrainConfig& defaults, const nlohmann::json& json,
                                     const std::string& source) {
    train::TrainConfig t = train::TrainConfig::fromJson(
        mergeOverrides(defaults.toJson(), json.value("train", nlohmann::json()),
                       source + ": train"),
        source + ": train");
    t.validate();
    return t;
}

}  // namespace come::stages
