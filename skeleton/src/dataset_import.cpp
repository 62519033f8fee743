#include "come/skeleton/dataset_import.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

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

struct LoadedTake {
    JointClip joints;  // 20 fps, whole take
};

struct WrittenClip {
    std::string id;
    size_t source = 0;
    int start = 0, end = 0;  // window of the take, 20 fps frames
    int frames = 0;          // feature frames written
    Split split = Split::Train;
    bool ok = false;
    std::vector<FeatureClip> trainFeatures;  // the clip and its mirror, for the statistics
};

}  // namespace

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

ImportReport importTakes(const std::vector<ImportTake>& sources, const TakeLoader& load,
                         const ImportOptions& options, std::vector<std::string> problemsFound,
                         const std::vector<std::string>& notes) {
    const auto started = std::chrono::steady_clock::now();
    if (options.minFrames < 2 || options.windowFrames < options.minFrames ||
        options.longTakeFrames < options.windowFrames)
        throw std::invalid_argument(
            "import: need 2 <= min frames <= window frames <= long-take frames");
    const int jobs = options.jobs > 0
                         ? options.jobs
                         : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
    ImportReport report;
    report.sources = static_cast<int>(sources.size()) + static_cast<int>(problemsFound.size());
    report.failed = static_cast<int>(problemsFound.size());
    report.problems = notes;
    report.problems.insert(report.problems.end(), problemsFound.begin(), problemsFound.end());
    std::set<std::string> ids;
    for (const ImportTake& s : sources)
        if (s.id.empty() || s.id[0] == 'M' || !ids.insert(s.id).second)
            throw std::invalid_argument("import: take id '" + s.id +
                                        "' is empty, starts with M or is not unique");
    prepareOutput(options.output, options.overwrite);

    // Phase 1: read, FK, map, resample every take (nothing is written).
    std::vector<std::optional<LoadedTake>> loaded(sources.size());
    std::vector<std::string> problems(sources.size());
    std::vector<char> tooShort(sources.size(), 0);
    parallelFor(sources.size(), jobs, "read takes", options.progress, [&](size_t i) {
        try {
            LoadedTake l{load(sources[i])};
            if (l.joints.frames < options.minFrames) {
                tooShort[i] = 1;
                problems[i] = "skipped " + sources[i].source + ": " +
                              std::to_string(l.joints.frames) + " frames at 20 fps (< " +
                              std::to_string(options.minFrames) + ")";
                return;
            }
            loaded[i] = std::move(l);
        } catch (const std::exception& e) {
            problems[i] = std::string("failed ") + sources[i].source + ": " + e.what();
        }
    });

    // The split, by take, over the takes that loaded (pinned takes keep theirs).
    std::vector<SplitTake> takes;
    for (size_t i = 0; i < sources.size(); ++i)
        if (loaded[i] && !sources[i].split)
            takes.push_back({sources[i].id, sources[i].stratum, sources[i].poolStratum});
    SplitOptions splitOptions;
    splitOptions.seed = options.seed;
    splitOptions.valFraction = options.valFraction;
    splitOptions.testFraction = options.testFraction;
    const std::map<std::string, Split> splitOf = splitTakes(takes, splitOptions);

    // Phase 2: features, mirrors, captions, files; one work item per window.
    std::vector<WrittenClip> items;
    for (size_t i = 0; i < sources.size(); ++i) {
        if (!loaded[i]) continue;
        const bool timed = std::any_of(sources[i].textLines.begin(), sources[i].textLines.end(),
                                       [](const std::string& l) { return isTimedCaptionLine(l); });
        const auto windows = timed ? std::vector<std::pair<int, int>>{{0, loaded[i]->joints.frames}}
                                   : takeWindows(loaded[i]->joints.frames, options.longTakeFrames,
                                                 options.windowFrames);
        for (size_t w = 0; w < windows.size(); ++w) {
            WrittenClip item;
            item.source = i;
            item.id = sources[i].id;
            if (windows.size() > 1) {
                char suffix[32];
                std::snprintf(suffix, sizeof suffix, "_w%02zu", w);
                item.id += suffix;
            }
            item.split = sources[i].split ? *sources[i].split : splitOf.at(sources[i].id);
            item.start = windows[w].first;
            item.end = windows[w].second;
            items.push_back(std::move(item));
        }
    }
    std::mutex problemMutex;
    std::vector<std::string> writeProblems;
    const fs::path& out = options.output;
    parallelFor(items.size(), jobs, "features", options.progress, [&](size_t k) {
        WrittenClip& item = items[k];
        const ImportTake& src = sources[item.source];
        std::vector<fs::path> written;
        try {
            const JointClip joints = sliceFrames(loaded[item.source]->joints, item.start, item.end);
            const std::vector<std::string>& lines = src.textLines;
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
            writeProblems.push_back("failed " + src.source + " (" + item.id + "): " + e.what());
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
    for (const WrittenClip& item : items) {
        if (!item.ok) continue;
        const ImportTake& src = sources[item.source];
        const auto row = [&](const std::string& id, int frames) {
            labels += id + "\t" + src.dataset + "\t" + src.content + "\t" + src.style + "\t" +
                      std::to_string(src.take) + "\t" + splitName(item.split) + "\t" +
                      src.sourceName + "\t" + std::to_string(frames) + "\n";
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
