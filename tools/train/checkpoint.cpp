#include "train/checkpoint.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <random>
#include <stdexcept>

#include "come/skeleton/atomic_file.hpp"

namespace come::train {

namespace fs = std::filesystem;

namespace {

constexpr const char* kFormat = "come-checkpoint";
constexpr int kVersion = 1;
constexpr size_t kMaxCheckpointStateBytes = size_t(64) << 20;
constexpr size_t kMaxPointerBytes = 4096;
constexpr size_t kMaxFiles = 64;

// "step-0001000" -> 1000; nullopt for anything else (temporaries, trash, stray files).
std::optional<int64_t> parseFolderName(const std::string& name) {
    if (name.size() < 6 || name.size() > 5 + 18 || name.compare(0, 5, "step-") != 0)
        return std::nullopt;
    int64_t step = 0;
    for (size_t i = 5; i < name.size(); ++i) {
        if (name[i] < '0' || name[i] > '9') return std::nullopt;
        step = step * 10 + (name[i] - '0');
    }
    return step;
}

bool validFileName(const std::string& name) {
    if (name.empty() || name.size() > 64 || name == "state") return false;
    return std::all_of(name.begin(), name.end(), [](char c) {
        return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
    });
}

std::string uniqueSuffix() {
    static std::atomic<unsigned> counter{0};
    std::random_device rd;
    return std::to_string(::getpid()) + "-" + std::to_string(counter++) + "-" +
           std::to_string(rd() & 0xffff);
}

// Renames a folder out of the way before deleting it, so that a kill half-way through the
// deletion never leaves something that looks like a checkpoint.
void discard(const fs::path& dir) {
    std::error_code ec;
    const auto trash =
        dir.parent_path() / (".trash-" + dir.filename().string() + "-" + uniqueSuffix());
    fs::rename(dir, trash, ec);
    fs::remove_all(ec ? dir : trash, ec);
}

}  // namespace

void syncDirectory(const fs::path& dir) {
    const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
    if (fd < 0) return;
    ::fsync(fd);
    ::close(fd);
}

CheckpointStore::CheckpointStore(fs::path dir, int keep) : dir_(std::move(dir)), keep_(keep) {
    if (keep < 1) throw std::runtime_error("checkpoints: keep must be >= 1");
}

std::string CheckpointStore::folderName(int64_t step) {
    if (step < 0) throw std::runtime_error("checkpoints: negative step");
    std::string digits = std::to_string(step);
    if (digits.size() < 7) digits.insert(0, 7 - digits.size(), '0');
    return "step-" + digits;
}

std::vector<std::pair<int64_t, fs::path>> CheckpointStore::list() const {
    std::vector<std::pair<int64_t, fs::path>> out;
    std::error_code ec;
    if (!fs::is_directory(dir_, ec)) return out;
    for (const auto& entry : fs::directory_iterator(dir_, ec)) {
        if (!entry.is_directory(ec)) continue;
        if (auto step = parseFolderName(entry.path().filename().string()))
            out.emplace_back(*step, entry.path());
    }
    std::sort(out.begin(), out.end());
    return out;
}

std::optional<fs::path> CheckpointStore::latest() const {
    const auto pointer = dir_ / "latest";
    std::error_code ec;
    if (!fs::exists(pointer, ec)) {
        auto all = list();
        if (all.empty()) return std::nullopt;
        return all.back().second;
    }
    std::string name = readFileLimited(pointer, kMaxPointerBytes);
    while (!name.empty() && (name.back() == '\n' || name.back() == '\r' || name.back() == ' '))
        name.pop_back();
    if (!parseFolderName(name))
        throw std::runtime_error(pointer.string() + ": does not name a checkpoint folder ('" +
                                 name.substr(0, 64) + "')");
    const auto folder = dir_ / name;
    if (!fs::is_directory(folder, ec))
        throw std::runtime_error(pointer.string() + ": names " + name + ", which does not exist");
    return folder;
}

std::optional<LoadedCheckpoint> CheckpointStore::loadLatest() const {
    auto folder = latest();
    if (!folder) return std::nullopt;
    return load(*folder);
}

LoadedCheckpoint CheckpointStore::load(const fs::path& folder) {
    const auto statePath = folder / "state.json";
    const std::string where = statePath.string();
    nlohmann::json doc;
    try {
        doc = nlohmann::json::parse(readFileLimited(statePath, kMaxCheckpointStateBytes));
    } catch (const nlohmann::json::exception& e) {
        throw std::runtime_error(where + ": not valid JSON: " + e.what());
    }
    if (!doc.is_object() || doc.value("format", "") != kFormat)
        throw std::runtime_error(where + ": not a COME checkpoint (format field)");
    if (!doc.contains("version") || !doc["version"].is_number_integer() ||
        doc["version"].get<int>() != kVersion)
        throw std::runtime_error(where + ": unsupported checkpoint version");
    if (!doc.contains("step") || !doc["step"].is_number_integer() || doc["step"].get<int64_t>() < 0)
        throw std::runtime_error(where + ": step is missing or not a non-negative integer");
    LoadedCheckpoint out;
    out.dir = folder;
    out.step = doc["step"].get<int64_t>();
    if (auto named = parseFolderName(folder.filename().string()); named && *named != out.step)
        throw std::runtime_error(where + ": step " + std::to_string(out.step) +
                                 " does not match the folder name");
    if (!doc.contains("files") || !doc["files"].is_array() || doc["files"].size() > kMaxFiles)
        throw std::runtime_error(where + ": files is missing or not a short array");
    for (const auto& f : doc["files"]) {
        if (!f.is_string() || !validFileName(f.get<std::string>()))
            throw std::runtime_error(where + ": files holds an invalid name");
        const auto name = f.get<std::string>();
        if (out.tensorFiles.count(name))
            throw std::runtime_error(where + ": files lists " + name + " twice");
        out.tensorFiles[name] = loadTensors(folder / (name + ".safetensors"), false);
    }
    out.state = doc.contains("state") ? doc["state"] : nlohmann::json::object();
    if (!out.state.is_object()) throw std::runtime_error(where + ": state is not an object");
    return out;
}

fs::path CheckpointStore::save(const Checkpoint& checkpoint) {
    for (const auto& [name, tensors] : checkpoint.tensorFiles)
        if (!validFileName(name))
            throw std::runtime_error("checkpoints: invalid tensor file name '" + name + "'");
    fs::create_directories(dir_);
    const auto name = folderName(checkpoint.step);
    const auto target = dir_ / name;
    std::error_code ec;
    if (fs::exists(dir_ / "latest", ec)) {
        if (auto current = latest(); current && current->filename() == name) return target;
    }
    // Leftovers of a writer that was killed: never complete, never pointed at.
    for (const auto& entry : fs::directory_iterator(dir_)) {
        const auto n = entry.path().filename().string();
        if (entry.is_directory(ec) && (n.rfind(".tmp-", 0) == 0 || n.rfind(".trash-", 0) == 0))
            fs::remove_all(entry.path(), ec);
    }

    const auto tmp = dir_ / (".tmp-" + name + "-" + uniqueSuffix());
    fs::create_directory(tmp);
    try {
        nlohmann::json files = nlohmann::json::array();
        for (const auto& [file, tensors] : checkpoint.tensorFiles) {
            saveTensors(tmp / (file + ".safetensors"), tensors);  // fsynced by writeFileAtomically
            files.push_back(file);
        }
        const nlohmann::json doc = {{"format", kFormat},
                                    {"version", kVersion},
                                    {"step", checkpoint.step},
                                    {"files", files},
                                    {"state", checkpoint.state}};
        writeFileAtomically(tmp / "state.json", doc.dump(1));
        syncDirectory(tmp);
        // An orphan of a run killed between this rename and the pointer update.
        if (fs::exists(target, ec)) discard(target);
        fs::rename(tmp, target);
        syncDirectory(dir_);
        writeFileAtomically(dir_ / "latest", name + "\n");
        syncDirectory(dir_);
    } catch (const std::exception& e) {
        fs::remove_all(tmp, ec);
        throw std::runtime_error("checkpoint " + target.string() + ": " + e.what());
    }
    prune(target);
    return target;
}

void CheckpointStore::prune(const fs::path& keepAlways) const {
    auto all = list();
    int others = 0;  // besides keepAlways, the newest keep - 1 stay
    for (auto it = all.rbegin(); it != all.rend(); ++it) {
        if (it->second == keepAlways) continue;
        if (++others < keep_) continue;
        discard(it->second);
    }
}

}  // namespace come::train
