// `come import-bvh`: the Bandai Namco BVH datasets -> a HumanML3D-format text-to-motion dataset.
#include <cstdio>
#include <thread>

#include "come/args.hpp"
#include "come/command.hpp"
#include "come/skeleton/bandai_import.hpp"
#include "come/skeleton/progress.hpp"

namespace {

int runImportBvh(const std::vector<std::string>& argv) {
    const come::cli::Args args(argv,
                               {"input", "rig", "captions", "out", "jobs", "seed", "val", "test",
                                "min-frames", "long-take-frames", "window-frames"},
                               {"no-mirror", "overwrite", "quiet"});
    if (!args.positional().empty())
        throw come::cli::UsageError("unexpected argument '" + args.positional()[0] + "'");
    come::BandaiImportOptions options;
    options.input = args.str("input");
    options.rigMap = args.str("rig");
    options.captions = args.str("captions");
    options.output = args.str("out");
    const int64_t jobs = args.integer("jobs", std::max(1u, std::thread::hardware_concurrency()));
    if (jobs < 1 || jobs > 256) throw come::cli::UsageError("option --jobs must be in 1..256");
    options.jobs = static_cast<int>(jobs);
    const int64_t seed = args.integer("seed", 1234);
    if (seed < 0) throw come::cli::UsageError("option --seed must be >= 0");
    options.seed = static_cast<uint64_t>(seed);
    options.valFraction = args.number("val", 0.05);
    options.testFraction = args.number("test", 0.15);
    const auto frames = [&](const char* name, int fallback) {
        const int64_t v = args.integer(name, fallback);
        if (v < 2 || v > 100000)
            throw come::cli::UsageError(std::string("option --") + name + " must be in 2..100000");
        return static_cast<int>(v);
    };
    options.minFrames = frames("min-frames", come::kMinFrames);
    options.windowFrames = frames("window-frames", come::kMaxFrames);
    options.longTakeFrames = frames("long-take-frames", 2 * come::kMaxFrames);
    options.mirror = !args.has("no-mirror");
    options.overwrite = args.has("overwrite");
    options.progress = !args.has("quiet");
    const come::BandaiImportReport r = come::importBandai(options);
    for (const auto& p : r.problems) std::fprintf(stderr, "%s\n", p.c_str());
    std::printf(
        "imported %d clips (%lld frames at 20 fps) from %d files in %s: train %d (+%d mirrored), "
        "val %d, test %d; skipped %d short, %d failed -> %s\n",
        r.clips, static_cast<long long>(r.frames), r.sources,
        come::formatDuration(r.seconds).c_str(), r.train, r.mirrored, r.val, r.test, r.skippedShort,
        r.failed, options.output.c_str());
    return 0;  // bad files are reported above and in import_report.txt, not fatal
}

}  // namespace

COME_COMMAND("import-bvh",
             "--input DIR --rig RIG.json --captions CAPTIONS.json --out DATASET_DIR [--jobs N] "
             "[--seed S] [--val 0.05] [--test 0.15] [--min-frames 40] [--window-frames 196] "
             "[--long-take-frames 392] [--no-mirror] [--overwrite] [--quiet]",
             "Bandai Namco BVH + labels -> HumanML3D-format dataset (features, texts, splits, "
             "Mean/Std)",
             runImportBvh);
