// `come package`: finished stage runs -> a model directory that `come generate` loads; or a
// packaged model directory with some of its parts replaced by later runs (a fine-tuned
// decoder, a ControlNet, the list of training captions).
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "come/args.hpp"
#include "come/command.hpp"
#include "come/skeleton/atomic_file.hpp"
#include "come/skeleton/json_fields.hpp"
#include "io/utf8.hpp"
#include "runtime/request_validation.hpp"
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

// A JSON array of 1..16 prompts, each one a generation request accepts; errors name the file.
std::vector<std::string> readExamplePrompts(const fs::path& file) {
    const std::string text = come::readFileLimited(file, 1 << 20);
    const nlohmann::json j = come::json_fields::parseStrict(text, file.string(), 4);
    if (!j.is_array() || j.empty() || j.size() > 16)
        throw std::runtime_error(file.string() + ": must be a JSON array of 1..16 prompts");
    std::vector<std::string> prompts;
    for (size_t i = 0; i < j.size(); ++i) {
        const std::string where = file.string() + ": prompt " + std::to_string(i);
        if (!j[i].is_string()) throw std::runtime_error(where + " must be a string");
        prompts.push_back(j[i].get<std::string>());
        const std::string& text = prompts.back();
        if (text.empty()) throw std::runtime_error(where + " is empty");
        if (!come::io::isValidUtf8(text)) throw std::runtime_error(where + " is not valid UTF-8");
        for (char c : text)
            if (static_cast<unsigned char>(c) < 0x20)
                throw std::runtime_error(where + " holds a control character");
        try {
            come::GenerationRequest request;
            request.prompts = {prompts.back()};
            come::validateRequest(request);
        } catch (const std::exception& e) {
            throw std::runtime_error(where + ": " + e.what());
        }
    }
    return prompts;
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
        !args.optional("example-prompts") && !args.has("int8-controlnet"))
        throw come::cli::UsageError(
            "--base-model needs --decoder, --controlnet, --data, --example-prompts or "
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
    if (auto file = args.optional("example-prompts")) {
        // The prompts the viewer, the CLI and the ABI offer first: chosen by the card's
        // per-content checks rather than by caption frequency.
        come::ModelManifest manifest = come::stages::readModelManifest(from);
        manifest.examplePrompts = readExamplePrompts(*file);
        come::stages::writePatchedModel(from, out, {"model.json"}, [&](const fs::path& tmp) {
            come::writeFileAtomically(tmp / "model.json",
                                      come::manifestToJson(manifest).dump(2) + "\n");
        });
        from = out;
    }
    if (from != out) come::stages::writePatchedModel(from, out, {}, {});  // --int8 only: a copy
}

int runPackage(const std::vector<std::string>& argv) {
    const come::cli::Args args(argv,
                               {"mocmae", "text", "ccdit", "controlnet", "data", "out",
                                "base-model", "decoder", "example-prompts"},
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
             "[--data DATASET] [--example-prompts PROMPTS.json] --out DIR [--int8-controlnet]",
             "package trained stages into a model directory, or replace parts of a packaged one",
             runPackage);
