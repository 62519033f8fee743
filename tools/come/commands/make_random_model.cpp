// `come make-random-model`: a model directory with random weights for integration testing.
#include <cstdio>

#include "come/args.hpp"
#include "come/command.hpp"
#include "runtime/random_model.hpp"

namespace {

int runMakeRandomModel(const std::vector<std::string>& argv) {
    const come::cli::Args args(argv, {"out", "config", "seed"}, {"no-controlnet", "no-student"});
    come::RandomModelOptions options;
    options.config = args.str("config", "tiny");
    const int64_t seed = args.integer("seed", 0);
    if (seed < 0) throw come::cli::UsageError("option --seed must be >= 0");
    options.seed = static_cast<uint64_t>(seed);
    options.withControlNet = !args.has("no-controlnet");
    options.withStudent = !args.has("no-student");
    const std::string out = args.str("out");
    come::writeModelDirectory(out, come::makeRandomModel(options));
    std::printf("wrote a random-weight '%s' model to %s (integration testing only)\n",
                options.config.c_str(), out.c_str());
    return 0;
}

}  // namespace

COME_COMMAND("make-random-model",
             "--out DIR [--config tiny|embedded|paper] [--seed N] [--no-controlnet] [--no-student]",
             "write a model directory with random weights (for testing integrations)",
             runMakeRandomModel);
