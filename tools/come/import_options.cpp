#include "come/import_options.hpp"

#include <algorithm>
#include <cstdio>
#include <thread>

#include "come/skeleton/progress.hpp"

namespace come::cli {

std::set<std::string> withImportOptions(std::set<std::string> valued) {
    valued.insert(
        {"out", "jobs", "seed", "val", "test", "min-frames", "long-take-frames", "window-frames"});
    return valued;
}

std::set<std::string> withImportFlags(std::set<std::string> flags) {
    flags.insert({"no-mirror", "overwrite", "quiet"});
    return flags;
}

void readImportOptions(const Args& args, ImportOptions& options) {
    options.output = args.str("out");
    const int64_t jobs = args.integer("jobs", std::max(1u, std::thread::hardware_concurrency()));
    if (jobs < 1 || jobs > 256) throw UsageError("option --jobs must be in 1..256");
    options.jobs = static_cast<int>(jobs);
    const int64_t seed = args.integer("seed", 1234);
    if (seed < 0) throw UsageError("option --seed must be >= 0");
    options.seed = static_cast<uint64_t>(seed);
    options.valFraction = args.number("val", 0.05);
    options.testFraction = args.number("test", 0.15);
    const auto frames = [&](const char* name, int fallback) {
        const int64_t v = args.integer(name, fallback);
        if (v < 2 || v > 100000)
            throw UsageError(std::string("option --") + name + " must be in 2..100000");
        return static_cast<int>(v);
    };
    options.minFrames = frames("min-frames", kMinFrames);
    options.windowFrames = frames("window-frames", kMaxFrames);
    options.longTakeFrames = frames("long-take-frames", 2 * kMaxFrames);
    options.mirror = !args.has("no-mirror");
    options.overwrite = args.has("overwrite");
    options.progress = !args.has("quiet");
}

int printImportReport(const ImportReport& r, const ImportOptions& options) {
    for (const auto& p : r.problems) std::fprintf(stderr, "%s\n", p.c_str());
    std::printf(
        "imported %d clips (%lld frames at 20 fps) from %d files in %s: train %d (+%d mirrored), "
        "val %d, test %d; skipped %d short, %d failed -> %s\n",
        r.clips, static_cast<long long>(r.frames), r.sources, formatDuration(r.seconds).c_str(),
        r.train, r.mirrored, r.val, r.test, r.skippedShort, r.failed, options.output.c_str());
    return 0;
}

}  // namespace come::cli
