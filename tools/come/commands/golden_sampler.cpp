// `come golden-sampler FILE.json`: replays a reference sampler file (or the schedule file) of
// ../shared/golden/diffusion and prints the largest deviation per run.
#include <cstdio>
#include <string>
#include <vector>

#include "come/args.hpp"
#include "come/command.hpp"
#include "diffusion/golden_replay.hpp"

namespace {

int runGoldenSampler(const std::vector<std::string>& argv) {
    const come::cli::Args args(argv, {"--tolerance"});
    if (args.positional().size() != 1)
        throw come::cli::UsageError("expected exactly one FILE.json");
    const double tolerance = args.number("--tolerance", come::diffusion::kGoldenTolerance);
    if (!(tolerance >= 0.0)) throw come::cli::UsageError("--tolerance must be >= 0");

    const auto report = come::diffusion::checkGoldenFile(args.positional()[0]);
    for (const auto& entry : report.entries)
        std::printf("%-56s %.3e  (worst: %s)\n", entry.name.c_str(), entry.deviation.value,
                    entry.deviation.where.c_str());
    const double worst = report.maxDeviation();
    if (!(worst <= tolerance))
        std::fprintf(stderr,
                     "above the tolerance %.3e (|ours - reference| / max(1, max |reference|))\n",
                     tolerance);
    std::printf("max deviation: %.6e\n", worst);
    return worst <= tolerance ? 0 : 1;
}

}  // namespace

COME_COMMAND("golden-sampler", "FILE.json [--tolerance 5e-6]",
             "replay a diffusion golden file (sampler runs or schedule) and report deviations",
             runGoldenSampler);
