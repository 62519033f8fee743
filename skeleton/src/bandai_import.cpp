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

// Runs fn(i) for i in [0, count) on `jobs` threads while the calling thread draws progress.
void parallelFor(size_t count, int jobs, const std::string& label, bool progress,
                 const std::function<void(size_t)>& fn) {
    std::atomic<size_t> next{0}, done{0};
    const int threads =
        std::max(1, std::min<int>(jobs, static_cast<int>(std::max<size_t>(count, 1))));
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t)
        pool.emplace_back([&] {
            for (size_t i = next++; i < count; i = next++) {
                fn(i);
                ++done;
            }
        });
    std::optional<ProgressBar> bar;
    if (progress) bar.emplace(label, static_cast<int64_t>(count));
    while (done.load() < count) {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        if (bar) bar->update(static_cast<int64_t>(done.load()));
    }
    for (auto& t : pool) t.join();
    if (bar) bar->finish();
}

JointClip sliceFrames(const JointClip& clip, int start, int end) {
    JointClip out(end - start);
    std::copy(clip.positions.begin() + static_cast<ptrdiff_t>(start) * kNumJoints,
              clip.positions.begin() + static_cast<ptrdiff_t>(end) * kNumJoints,
              out.positions.begin());
    return out;
}

std::string joinLines(const std::vector<std::string>& lines) {
    std::string text;
    for (const auto& l : lines) text += l + "\n";
    return text;
}

void prepareOutput(const fs::path& out, bool overwrite) {
    std::error_code ec;
    if (fs::exists(out, ec) && !fs::is_empty(out, ec)) {
        const bool previous =
            fs::exists(out / "labels.tsv", ec) || fs::exists(out / "train.txt", ec);
        if (!overwrite || !previous)
            throw std::runtime_error(out.string() +
                                     ": output folder is not empty (pass --overwrite to replace a "
                                     "previous import; other folders are never cleared)");
        // Remove only what an import writes.
        for (const char* name : {"train.txt", "val.txt", "test.txt", "all.txt", "Mean.npy",
                                 "Std.npy", "labels.tsv", "import_report.txt"})
            fs::remove(out / name, ec);
        for (const char* dir : {"new_joints", "new_joint_vecs", "texts"})
            fs::remove_all(out / dir, ec);
    }
    for (const char* dir : {"new_joints", "new_joint_vecs", "texts"}) {
        fs::create_directories(out / dir, ec);
        if (ec) throw std::runtime_error((out / dir).string() + ": cannot create: " + ec.message());
    }
}

struct Loaded {
    JointClip joints;  // 20 fps, whole take
};

struct Written {
    std::string id;
    size_t source = 0;
    int start = 0, end = 0;  // window of the take, 20 fps frames
    int frames = 0;          // feature frames written
    Split split = Split::Train;
    bool ok = false;
    std::vector<FeatureClip> trainFeatures;  // the clip and its mirror, for the statistics
};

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

std::vector<std::pair<int, int>> takeWindows(int frames, int longTakeFrames, int windowFrames) {
    if (frames <= 0) return {};
    if (frames <= longTakeFrames || windowFrames <= 0) return {{0, frames}};
    const int count = (frames + windowFrames - 1) / windowFrames;
    std::vector<std::pair<int, int>> out;
    for (int k = 0; k < count; ++k)
        out.emplace_back(static_cast<int>(static_cast<int64_t>(frames) * k / count),
                         static_cast<int>(static_cast<int64_t>(frames) * (k + 1) / count));
    return out;
}

BandaiImportReport importBandai(const BandaiImportOptions& options) {
    const auto started = std::chrono::steady_clock::now();
    if (options.minFrames < 2 || options.windowFrames < options.minFrames ||
        options.longTakeFrames < options.windowFrames)
        throw std::invalid_argument(
            "import: need 2 <= min frames <= window frames <= long-take frames");
    const RigMap rigMap = readRigMap(options.rigMap);
    const CaptionTable captions = readCaptionTable(options.captions);
    const int jobs = options.jobs > 0
                         ? options.jobs
                         : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
    BandaiImportReport report;
    std::vector<BandaiSource> sources = findBandaiSources(options.input, report.problems);
    report.sources = static_cast<int>(sources.size()) + static_cast<int>(report.problems.size());
    report.failed = static_cast<int>(report.problems.size());
    for (const BandaiSource& s : sources) {  // every label must have captions before any work
        composeCaptions(captions, s.content, s.style, s.take);
    }
    prepareOutput(options.output, options.overwrite);

    // Phase 1: read, FK, map, resample every take (nothing is written).
    std::vector<std::optional<Loaded>> loaded(sources.size());
    std::vector<std::string> problems(sources.size());
    std::vector<char> tooShort(sources.size(), 0);
    parallelFor(sources.size(), jobs, "read BVH", options.progress, [&](size_t i) {
        try {
            const BvhClip bvh = readBvh(sources[i].bvh);
            if (!(bvh.frameTime > 0.0) || bvh.frameTime > 1.0)
                throw std::runtime_error(sources[i].bvh.string() +
                                         ": frame time must be in (0, 1] s");
            std::vector<std::string> names;
            for (const BvhJoint& j : bvh.joints) names.push_back(j.name);
            const BoundRigMap rig = bindRigMap(rigMap, names, sources[i].bvh.string());
            Loaded l{resampleJoints(jointsFromBvh(bvh, rig), 1.0 / bvh.frameTime, kFps)};
            if (l.joints.frames < options.minFrames) {
                tooShort[i] = 1;
                problems[i] = "skipped " + sources[i].bvh.string() + ": " +
                              std::to_string(l.joints.frames) + " frames at 20 fps (< " +
                              std::to_string(options.minFrames) + ")";
                return;
            }
            loaded[i] = std::move(l);
        } catch (const std::exception& e) {
            problems[i] = std::string("failed ") + sources[i].bvh.string() + ": " + e.what();
        }
    });

    // The split, by take, over the takes that loaded.
    std::vector<SplitTake> takes;
    for (size_t i = 0; i < sources.size(); ++i)
        if (loaded[i])
            takes.push_back({sources[i].id,
                             sources[i].dataset + "/" + sources[i].content + "/" + sources[i].style,
                             sources[i].dataset + "/" + sources[i].content});
    SplitOptions splitOptions;
    splitOptions.seed = options.seed;
    splitOptions.valFraction = options.valFraction;
    splitOptions.testFraction = options.testFraction;
    const std::map<std::string, Split> splitOf = splitTakes(takes, splitOptions);

    // Phase 2: features, mirrors, captions, files; one work item per window.
    std::vector<Written> items;
    for (size_t i = 0; i < sources.size(); ++i) {
        if (!loaded[i]) continue;
        const auto windows =
            takeWindows(loaded[i]->joints.frames, options.longTakeFrames, options.windowFrames);
        for (size_t w = 0; w < windows.size(); ++w) {
            Written item;
            item.source = i;
            item.id = sources[i].id;
            if (windows.size() > 1) {
                char suffix[32];
                std::snprintf(suffix, sizeof suffix, "_w%02zu", w);
                item.id += suffix;
            }
            item.split = splitOf.at(sources[i].id);
            item.start = windows[w].first;
            item.end = windows[w].second;
            items.push_back(std::move(item));
        }
    }
    std::mutex problemMutex;
    std::vector<std::string> writeProblems;
    const fs::path& out = options.output;
    parallelFor(items.size(), jobs, "features", options.progress, [&](size_t k) {
        Written& item = items[k];
        const BandaiSource& src = sources[item.source];
        std::vector<fs::path> written;
        try {
            const JointClip joints = sliceFrames(loaded[item.source]->joints, item.start, item.end);
            std::vector<std::string> lines;
            for (const std::string& sentence :
                 composeCaptions(captions, src.content, src.style, src.take))
                lines.push_back(captionLine(sentence, posTags(captions, sentence)));
            const auto emit = [&](const std::string& id, const JointClip& j,
                                  const std::vector<std::string>& text) {
                FeatureClip features = featuresFromJoints(j);
                const JointClip recovered = jointsFromFeatures(features);
                written.push_back(out / "new_joint_vecs" / (id + ".npy"));
                writeFeatureClip(written.back(), features);
                written.push_back(out / "new_joints" / (id + ".npy"));
                writeJointClip(written.back(), recovered);
                written.push_back(out / "texts" / (id + ".txt"));
                writeFileAtomically(written.back(), joinLines(text));
                return features;
            };
            FeatureClip features = emit(item.id, joints, lines);
            item.frames = features.frames;
            if (item.split == Split::Train) {
                item.trainFeatures.push_back(std::move(features));
                if (options.mirror) {
                    std::vector<std::string> mirrored;
                    for (const auto& l : lines) mirrored.push_back(mirrorCaption(l));
                    item.trainFeatures.push_back(
                        emit("M" + item.id, mirrorJoints(joints), mirrored));
                }
            }
            item.ok = true;
        } catch (const std::exception& e) {
            std::error_code ec;
            for (const auto& p : written) fs::remove(p, ec);
            item.trainFeatures.clear();
            std::lock_guard<std::mutex> lock(problemMutex);
            writeProblems.push_back("failed " + src.bvh.string() + " (" + item.id +
                                    "): " + e.what());
        }
    });
    loaded.clear();

    for (size_t i = 0; i < sources.size(); ++i) {
        if (problems[i].empty()) continue;
        report.problems.push_back(problems[i]);
        (tooShort[i] ? report.skippedShort : report.failed)++;
    }
    std::sort(writeProblems.begin(), writeProblems.end());
    for (auto& p : writeProblems) report.problems.push_back(p);
    report.failed += static_cast<int>(writeProblems.size());

    // Last: labels, statistics, split lists (train.txt at the very end marks completion).
    std::vector<std::string> train, val, test, all;
    std::vector<const FeatureClip*> statsClips;
    std::string labels = "id\tdataset\tcontent\tstyle\ttake\tsplit\tsource\tframes\n";
    for (const Written& item : items) {
        if (!item.ok) continue;
        const BandaiSource& src = sources[item.source];
        const auto row = [&](const std::string& id, int frames) {
            labels += id + "\t" + src.dataset + "\t" + src.content + "\t" + src.style + "\t" +
                      std::to_string(src.take) + "\t" + splitName(item.split) + "\t" +
                      src.bvh.filename().string() + "\t" + std::to_string(frames) + "\n";
        };
        row(item.id, item.frames);
        all.push_back(item.id);
        ++report.clips;
        report.frames += item.frames;
        if (item.split == Split::Train) {
            train.push_back(item.id);
            ++report.train;
            if (item.trainFeatures.size() > 1) {
                train.push_back("M" + item.id);
                all.push_back("M" + item.id);
                row("M" + item.id, item.trainFeatures[1].frames);
                ++report.mirrored;
            }
        } else {
            (item.split == Split::Val ? val : test).push_back(item.id);
            (item.split == Split::Val ? report.val : report.test)++;
        }
        for (const FeatureClip& f : item.trainFeatures) statsClips.push_back(&f);
    }
    if (train.empty()) throw std::runtime_error("import: no training clips were produced");
    writeFileAtomically(out / "labels.tsv", labels);
    saveNormalizationStats(computeNormalizationStats(statsClips), out);
    writeFileAtomically(out / "val.txt", joinLines(val));
    writeFileAtomically(out / "test.txt", joinLines(test));
    writeFileAtomically(out / "all.txt", joinLines(all));
    report.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    std::ostringstream summary;
    summary << "sources " << report.sources << ", clips " << report.clips << " (train "
            << report.train << ", val " << report.val << ", test " << report.test << "), mirrored "
            << report.mirrored << ", skipped short " << report.skippedShort << ", failed "
            << report.failed << ", feature frames " << report.frames << ", seconds "
            << report.seconds << "\n";
    for (const auto& p : report.problems) summary << p << "\n";
    writeFileAtomically(out / "import_report.txt", summary.str());
    writeFileAtomically(out / "train.txt", joinLines(train));
    return report;
}

}  // namespace come
