// `come package`: finished stage runs -> a model directory that `come generate` loads.
#include <cstdio>
#include <filesystem>

#include "come/args.hpp"
#include "come/command.hpp"
#include "tensor/row_quantization.hpp"
#include "train/stages/packaging.hpp"

namespace {

int runPackage(const std::vector<std::string>& argv) {
    const come::cli::Args args(argv, {"mocmae", "text", "ccdit", "controlnet", "data", "out"},
                               {"half", "int8-controlnet"});
    if (!args.positional().empty())
        throw come::cli::UsageError("unexpected argument '" + args.positional()[0] + "'");
    come::stages::PackageInputs inputs;
    inputs.mocmaeRun = args.str("mocmae");
    inputs.textRun = args.str("text");
    inputs.ccditRun = args.str("ccdit");
    if (auto c = args.optional("controlnet")) inputs.controlnetRun = *c;
    inputs.data = args.str("data");
    inputs.storeHalf = args.has("half");
    if (args.has("int8-controlnet") && !inputs.controlnetRun)
        throw come::cli::UsageError("--int8-controlnet needs --controlnet");
    come::stages::packageModel(inputs, args.str("out"));
    if (args.has("int8-controlnet")) {
        // The ControlNet's matrices as int8 + row scales (the loader widens them back).
        const std::filesystem::path file =
            std::filesystem::path(args.str("out")) / "controlnet.safetensors";
        const auto loaded = come::loadTensorsWithMetadata(file);
        come::NamedTensors tensors(loaded.tensors.begin(), loaded.tensors.end());
        come::saveTensors(file, come::quantizeRows(tensors), loaded.metadata);
    }
    std::printf("wrote model directory %s%s\n", args.str("out").c_str(),
                inputs.storeHalf ? " (float16 storage)" : "");
    return 0;
}

}  // namespace

COME_COMMAND("package",
             "--mocmae RUN --text RUN --ccdit RUN [--controlnet RUN] --data DATASET --out DIR "
             "[--half] [--int8-controlnet]",
             "package trained stages into a model directory", runPackage);
