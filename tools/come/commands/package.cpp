// `come package`: finished stage runs -> a model directory that `come generate` loads; or a
// packaged model directory with some of its parts replaced by later runs (a fine-tuned
// decoder, a ControlNet, the list of training captions).
#include <cstdio>
#include <filesystem>

#include "come/args.hpp"
#include "come/command.hpp"
#include "tensor/row_quantization.hpp"
#include "train/stages/controlnet_stage.hpp"
#include "train/stages/decoder_stage.hpp"
#include "train/stages/model_patch.hpp"
#include "train/stages/packaging.hpp"

namespace {

namespace fs = std::filesystem;

// The ControlNet's matrices as int8 + row scales (the loader widens them back).
void quantizeControlNet(const fs::path& modelDir) {
    const fs::path file = modelDir / "controlnet.safetensors";
    const auto loaded = come::loadTensorsWithMetadata(file);
    come::NamedTensors tensors(loaded.tensors.begin(), loaded.tensors.end());
    come::saveTensors(file, come::quantizeRows(tensors), loaded.metadata);
}

// --base-model DIR [--decoder RUN] [--controlnet RUN]: each part replaced in turn, every write
// atomic, so `out` is either the old folder or the finished one.
void repackage(const come::cli::Args& args, const fs::path& out) {
    for (const char* runOnly : {"mocmae", "text", "ccdit"})
        if (args.optional(runOnly))
            throw come::cli::UsageError(std::string("--") + runOnly +
                                        " packages runs; with --base-model give --decoder, "
                                        "--controlnet and/or --data");
    if (args.has("half"))
        throw come::cli::UsageError(
            "--half applies to runs; --base-model keeps the storage "
            "of the model it starts from");
    fs::path from = args.str("base-model");
    if (!args.optional("decoder") && !args.optional("controlnet") && !args.optional("data") &&
        !args.has("int8-controlnet"))
        throw come::cli::UsageError(
            "--base-model needs --decoder, --controlnet, --data or "
            "--int8-controlnet");
    if (auto run = args.optional("decoder")) {
        come::stages::replaceMocmaeInModel(from, *run, out);
        from = out;
    }
    if (auto run = args.optional("controlnet")) {
        come::stages::addControlNetToModel(from, *run, out);
        from = out;
    }
    if (auto data = args.optional("data")) {
        // The training captions the model's prompts are compared with.
        const come::LoadedModel model = come::loadModelDirectory(from);
        const auto index =
            come::stages::trainingCaptionIndex(come::stages::loadMotionClips(*data, "train"),
                                               *model.textEncoder, model.manifest.textEncoder.kind);
        come::stages::writePatchedModel(from, out,
                                        {"training_captions.json", "training_captions.safetensors"},
                                        [&](const fs::path& tmp) { index->save(tmp); });
        from = out;
    }
    if (from != out) come::stages::writePatchedModel(from, out, {}, {});  // --int8 only: a copy
}

int runPackage(const std::vector<std::string>& argv) {
    const come::cli::Args args(
        argv, {"mocmae", "text", "ccdit", "controlnet", "data", "out", "base-model", "decoder"},
        {"half", "int8-controlnet"});
    if (!args.positional().empty())
        throw come::cli::UsageError("unexpected argument '" + args.positional()[0] + "'");
    const fs::path out = args.str("out");
    if (args.optional("base-model")) {
        repackage(args, out);
    } else {
        if (args.optional("decoder"))
            throw come::cli::UsageError("--decoder replaces the decoder of a --base-model");
        come::stages::PackageInputs inputs;
        inputs.mocmaeRun = args.str("mocmae");
        inputs.textRun = args.str("text");
        inputs.ccditRun = args.str("ccdit");
        if (auto c = args.optional("controlnet")) inputs.controlnetRun = *c;
        inputs.data = args.str("data");
        inputs.storeHalf = args.has("half");
        if (args.has("int8-controlnet") && !inputs.controlnetRun)
            throw come::cli::UsageError("--int8-controlnet needs --controlnet");
        come::stages::packageModel(inputs, out);
    }
    if (args.has("int8-controlnet")) {
        if (!fs::exists(out / "controlnet.safetensors"))
            throw come::cli::UsageError("--int8-controlnet: the model has no ControlNet");
        quantizeControlNet(out);
    }
    std::printf("wrote model directory %s%s\n", out.c_str(),
                args.has("half") ? " (float16 storage)" : "");
    return 0;
}

}  // namespace

COME_COMMAND("package",
             "--mocmae RUN --text RUN --ccdit RUN [--controlnet RUN] --data DATASET --out DIR "
             "[--half] [--int8-controlnet] | --base-model DIR [--decoder RUN] [--controlnet RUN] "
             "[--data DATASET] --out DIR [--int8-controlnet]",
             "package trained stages into a model directory, or replace parts of a packaged one",
             runPackage);
