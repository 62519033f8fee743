#include "come/skeleton/bandai_import.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <nlohmann/json.hpp>

#include "come/skeleton/atomic_file.hpp"
#include "come/skeleton/captions.hpp"
#include "come/skeleton/dataset_split.hpp"
#include "come/skeleton/features.hpp"
#include "come/skeleton/mirror.hpp"
#include "come/skeleton/normalization.hpp"
#include "come/skeleton/npy.hpp"
#include "come/skeleton/progress.hpp"

namespace fs = std::filesystem;

namespace come {

namespace {

constexpr size_t kMaxLabelFileBytes = 64 * 1024;
constexpr size_t kMaxClipJsonBytes = 4096;
constexpr size_t kMaxSources = 100000;

std::vector<std::string> readLabelLines(const fs::path& path) {
    std::istringstream in(readFileLimited(path, kMaxLabelFileBytes));
    std::vector<std::string> lines;
    std::string line;
    int number = 0;
    while (std::getline(in, line)) {
        ++number;
        while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
        if (line.empty()) continue;
        if (line.find_first_of(" \t#/\\") != std::string::npos || line.size() > 128)
            throw std::runtime_error(path.string() + ":" + std::to_string(number) +
                                     ": a label is one word of at most 128 characters");
        lines.push_back(line);
        if (lines.size() > 1000) throw std::runtime_error(path.string() + ": too many labels");
    }
    if (lines.empty()) throw std::runtime_error(path.string() + ": no labels");
    return lines;
}

// "dataset-1_walk" -> {"dataset-1", "walk"}, checked against the folder's dataset name.
std::pair<std::string, std::string> splitLabel(const std::string& label, const fs::path& file) {
    const size_t cut = label.find('_');
    if (cut == std::string::npos || cut == 0 || cut + 1 >= label.size())
        throw std::runtime_error(file.string() + ": label \"" + label + "\" is not DATASET_NAME");
    return {label.substr(0, cut), label.substr(cut + 1)};
}

int jsonIndex(const nlohmann::json& root, const char* field, size_t count, const fs::path& file) {
    if (!root.contains(field))
        throw std::runtime_error(file.string() + ": field " + field + ": missing");
    const auto& v = root[field];
    if (!v.is_number_integer() || v.get<int64_t>() < 0 ||
        v.get<int64_t>() >= static_cast<int64_t>(count))
        throw std::runtime_error(file.string() + ": field " + field +
                                 ": must be an integer in [0, " + std::to_string(count) + ")");
    return static_cast<int>(v.get<int64_t>());
}

void addDatasetSources(const fs::path& root, std::vector<BandaiSource>& out,
                       std::vector<std::string>& problems) {
    const auto contents = readLabelLines(root / "cfg" / "content_label.txt");
    const auto styles = readLabelLines(root / "cfg" / "style_label.txt");
    const std::string dataset = splitLabel(contents[0], root / "cfg" / "content_label.txt").first;
    if (dataset.rfind("dataset-", 0) != 0 || dataset.size() < 9 || dataset.size() > 12 ||
        !std::all_of(dataset.begin() + 8, dataset.end(), ::isdigit))
        throw std::runtime_error((root / "cfg" / "content_label.txt").string() +
                                 ": labels must start with dataset-N_, found \"" + dataset + "\"");
    std::vector<fs::path> files;
    std::error_code ec;
    for (fs::directory_iterator it(root / "data", ec), end; !ec && it != end; it.increment(ec))
        if (it->path().extension() == ".bvh" && it->is_regular_file(ec))
            files.push_back(it->path());
    if (ec) throw std::runtime_error((root / "data").string() + ": cannot list: " + ec.message());
    std::sort(files.begin(), files.end());
    for (const fs::path& bvh : files) {
        try {
            if (out.size() >= kMaxSources) throw std::runtime_error("too many source files");
            BandaiSource s;
            s.bvh = bvh;
            s.labels = fs::path(bvh).replace_extension(".json");
            nlohmann::json j;
            try {
                j = nlohmann::json::parse(readFileLimited(s.labels, kMaxClipJsonBytes));
            } catch (const nlohmann::json::exception& e) {
                throw std::runtime_error(s.labels.string() + ": invalid JSON: " + e.what());
            }
            if (!j.is_object()) throw std::runtime_error(s.labels.string() + ": not an object");
            for (const auto& item : j.items())
                if (item.key() != "content" && item.key() != "style")
                    throw std::runtime_error(s.labels.string() + ": field " + item.key() +
                                             ": unknown field");
            const int c = jsonIndex(j, "content", contents.size(), s.labels);
            const int st = jsonIndex(j, "style", styles.size(), s.labels);
            const auto [cd, content] = splitLabel(contents[c], s.labels);
            const auto [sd, style] = splitLabel(styles[st], s.labels);
            if (cd != dataset || sd != dataset)
                throw std::runtime_error(s.labels.string() + ": labels of another dataset");
            // The file name repeats the labels: dataset-1_walk_normal_001.
            const std::string stem = bvh.stem().string();
            const std::string prefix = dataset + "_" + content + "_" + style + "_";
            const std::string number =
                stem.size() > prefix.size() ? stem.substr(prefix.size()) : "";
            if (stem.rfind(prefix, 0) != 0 || number.empty() || number.size() > 6 ||
                !std::all_of(number.begin(), number.end(), ::isdigit))
                throw std::runtime_error(s.labels.string() + ": labels (" + content + ", " + style +
                                         ") do not match the file name " + stem);
            s.dataset = dataset;
            s.content = content;
            s.style = style;
            s.take = std::stoi(number);
            s.id = "b" + dataset.substr(8) + "_" + content + "_" + style + "_" + number;
            out.push_back(std::move(s));
        } catch (const std::exception& e) {
            problems.push_back(std::string("skipped ") + bvh.string() + ": " + e.what());
        }
    }
}

bool isDatasetRoot(const fs::path& dir) {
    std::error_code ec;
    return fs::is_regular_file(dir / "cfg" / "content_label.txt", ec) &&
           fs::is_directory(dir / "data", ec);
}

}  // namespace

std::vector<BandaiSource> findBandaiSources(const fs::path& input,
                                            std::vector<std::string>& problems) {
    std::error_code ec;
    if (!fs::is_directory(input, ec)) throw std::runtime_error(input.string() + ": not a folder");
    // Two levels cover the archives as unpacked (dataset/Bandai-Namco-Research-Motiondataset-N/)
    // as well as a folder holding the parts or one part itself.
    std::vector<fs::path> roots;
    std::vector<fs::path> level{input};
    for (int depth = 0; depth <= 2 && roots.empty(); ++depth) {
        std::vector<fs::path> next;
        for (const fs::path& dir : level) {
            if (isDatasetRoot(dir)) {
                roots.push_back(dir);
                continue;
            }
            for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
                if (it->is_directory(ec)) next.push_back(it->path());
        }
        level = std::move(next);
    }
    std::sort(roots.begin(), roots.end());
    if (roots.empty())
        throw std::runtime_error(input.string() +
                                 ": no Bandai Namco dataset here (expected cfg/content_label.txt "
                                 "and data/, in this folder or up to two levels below)");
    std::vector<BandaiSource> sources;
    for (const fs::path& root : roots) addDatasetSources(root, sources, problems);
    std::sort(sources.begin(), sources.end(),
              [](const BandaiSource& a, const BandaiSource& b) { return a.id < b.id; });
    for (size_t i = 1; i < sources.size(); ++i)
        if (sources[i].id == sources[i - 1].id)
            throw std::runtime_error(sources[i].bvh.string() + ": id " + sources[i].id +
                                     " also used by " + sources[i - 1].bvh.string());
    return sources;
}

JointClip jointsFromBvh(const BvhClip& clip, const BoundRigMap& rig) {
    JointClip out(clip.frames);
    for (int f = 0; f < clip.frames; ++f)
        applyRigMap(rig, bvhGlobalPositions(clip, f), &out.at(f, 0));
    return out;
}

JointClip resampleJoints(const JointClip& clip, double fromFps, double toFps) {
    if (!(fromFps > 0.0) || !(toFps > 0.0) || !std::isfinite(fromFps) || !std::isfinite(toFps) ||
        fromFps > 10000.0 || toFps > 10000.0)
        throw std::invalid_argument("resampleJoints: frame rates must be in (0, 10000]");
    if (clip.frames <= 0) return {};
    const double duration = (clip.frames - 1) / fromFps;
    const int frames = static_cast<int>(std::floor(duration * toFps + 1e-6)) + 1;
    JointClip out(frames);
    for (int k = 0; k < frames; ++k) {
        const double at = k * fromFps / toFps;
        const int i = std::min(static_cast<int>(std::floor(at)), clip.frames - 1);
        const int j = std::min(i + 1, clip.frames - 1);
        const float w = static_cast<float>(at - i);
        for (int joint = 0; joint < kNumJoints; ++joint)
            out.at(k, joint) = clip.at(i, joint) + (clip.at(j, joint) - clip.at(i, joint)) * w;
    }
    return out;
}

BandaiImportReport importBandai(const BandaiImportOptions& options) {
    const RigMap rigMap = readRigMap(options.rigMap);
    const CaptionTable captions = readCaptionTable(options.captions);
    std::vector<std::string> problems;
    const std::vector<BandaiSource> sources = findBandaiSources(options.input, problems);
    std::vector<ImportTake> takes;
    for (const BandaiSource& s : sources) {  // every label must have captions before any work
        ImportTake take;
        take.id = s.id;
        take.source = s.bvh.string();
        take.sourceName = s.bvh.filename().string();
        take.dataset = s.dataset;
        take.content = s.content;
        take.style = s.style;
        take.take = s.take;
        take.stratum = s.dataset + "/" + s.content + "/" + s.style;
        take.poolStratum = s.dataset + "/" + s.content;
        for (const std::string& sentence : composeCaptions(captions, s.content, s.style, s.take))
            take.textLines.push_back(captionLine(sentence, posTags(captions, sentence)));
        takes.push_back(std::move(take));
    }
    // FK of the BVH, mapped by the rig to the 22 joints, resampled to 20 fps.
    const auto load = [&](const ImportTake& take) {
        const BvhClip bvh = readBvh(take.source);
        if (!(bvh.frameTime > 0.0) || bvh.frameTime > 1.0)
            throw std::runtime_error(take.source + ": frame time must be in (0, 1] s");
        std::vector<std::string> names;
        for (const BvhJoint& j : bvh.joints) names.push_back(j.name);
        const BoundRigMap rig = bindRigMap(rigMap, names, take.source);
        return resampleJoints(jointsFromBvh(bvh, rig), 1.0 / bvh.frameTime, kFps);
    };
    return importTakes(takes, load, options, std::move(problems));
}
}  // namespace come
