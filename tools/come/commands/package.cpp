// `come package`: finished stage runs -> a model directory that `come generate` loads.
#include <cstdio>

#include "come/args.hpp"
#include "come/command.hpp"
#include "train/stages/packaging.hpp"

namespace {

int runPackage(const std::vector<std::string>& argv) {
    const come::cli::Args args(argv, {"mocmae", "text", "ccdit", "controlnet", "data", "out"},
                               {"half"});
    if (!args.positional().empty())
        throw come::cli::UsageError("unexpected argument '" + args.positional()[0] + "'");
    come::stages::PackageInputs inputs;
    inputs.mocmaeRun = args.str("mocmae");
    inputs.textRun = args.str("text");
    inputs.ccditRun = args.str("ccdit");
    if (auto c = args.optional("controlnet")) inputs.controlnetRun = *c;
    inputs.data = args.str("data");
    inputs.storeHalf = args.has("half");
    come::stages::packageModel(inputs, args.str("out"));
    std::printf("wrote model directory %s%s\n", args.str("out").c_str(),
                inputs.storeHalf ? " (float16 storage)" : "");
    return 0;
}

}  // namespace

COME_COMMAND("package",
             "--mocmae RUN --text RUN --ccdit RUN [--controlnet RUN] --data DATASET --out DIR "
             "[--half]",
             "package trained stages into a model directory", runPackage);
