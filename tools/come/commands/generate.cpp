// `come generate`: prompts -> clips with a model directory (come::Generator). Writes features
// (.npy, T x 263) or BVH; --joints also writes joint positions (T x 22 x 3). Several clips
// (prompts x samples) get _N suffixes before the extension.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <set>

#include "come/args.hpp"
#include "come/command.hpp"
#include "come/composition_options.hpp"
#include "come/compute_option.hpp"
#include "come/heading_option.hpp"
#include "come/skeleton/joint_targets.hpp"
#include "come/skeleton/npy.hpp"
#include "come/skeleton/trajectory.hpp"
#include "come/threads_option.hpp"
#include "runtime/composition_request.hpp"
#include "runtime/generator.hpp"
#include "runtime/request_validation.hpp"

#if __has_include("come/skeleton/export_clip.hpp")
#include "come/skeleton/export_clip.hpp"
#define COME_GENERATE_HAS_BVH 1
#endif

namespace {

namespace fs = std::filesystem;

fs::path numbered(const fs::path& path, size_t index, size_t count) {
    if (count == 1) return path;
    fs::path p = path;
    p.replace_filename(path.stem().string() + "_" + std::to_string(index) +
                       path.extension().string());
    return p;
}

// What the model knows of each prompt: its nearest training captions, or a warning when none
// is close.
void printFamiliarity(const come::Generator& generator, const std::vector<std::string>& prompts) {
    for (const auto& prompt : prompts) {
        const auto familiarity = generator.familiarity(prompt, 3);
        const std::string warning = come::unfamiliarPromptWarning(familiarity);
        if (!warning.empty()) {
            std::printf("warning: \"%s\": %s\n", prompt.c_str(), warning.c_str());
            continue;
        }
        if (familiarity.nearest.empty()) continue;
        std::string line = "closest training captions to \"" + prompt + "\":";
        for (const auto& m : familiarity.nearest) {
            char similarity[32];
            std::snprintf(similarity, sizeof similarity, " (%.2f)", m.similarity);
            line += (&m == &familiarity.nearest.front() ? " \"" : ", \"") + m.caption + "\"" +
                    similarity;
        }
        std::printf("%s\n", line.c_str());
    }
    std::fflush(stdout);  // before the progress on stderr
}

// A clip turned to its path: .npy features cannot hold the turn (HumanML3D starts every clip
// facing +Z), so say how to get it back.
void printHeading(float heading, const fs::path& path) {
    const double degrees = heading * 180.0 / 3.14159265358979;
    std::printf("start heading %.1f degrees", degrees);
    if (path.extension() == ".npy")
        std::printf(
            ": the features are in the clip's own frame (facing +Z); --joints holds the "
            "turned joints, `come export --heading %.1f` turns them on export",
            degrees);
    std::printf("\n");
}

bool printProgress(int step, int total) {
    std::fprintf(stderr, "\rdenoising %d/%d", step, total);
    if (step == total) std::fprintf(stderr, "\n");
    return true;
}

void writeClip(const come::GeneratedClip& clip, const fs::path& path,
               const std::optional<std::string>& jointsPath) {
    for (const auto& w : clip.unknownWords)
        std::printf("unknown word in \"%s\": %s\n", clip.prompt.c_str(), w.c_str());
    if (path.extension() == ".npy") {
        come::writeFeatureClip(path, clip.features);
    } else {
#ifdef COME_GENERATE_HAS_BVH
        come::ExportRequest exportRequest;
        exportRequest.output = path.string();
        come::exportMotion(clip.joints, &clip.features, exportRequest);
#endif
    }
    if (jointsPath) come::writeJointClip(*jointsPath, clip.joints);
}

int runGenerate(const std::vector<std::string>& argv) {
    // Several --prompt options: the parser keeps the last; collect them here first.
    std::vector<std::string> prompts, rest;
    for (size_t i = 0; i < argv.size(); ++i) {
        if (argv[i] == "--prompt") {
            if (i + 1 >= argv.size()) throw come::cli::UsageError("option --prompt needs a value");
            prompts.push_back(argv[++i]);
        } else {
            rest.push_back(argv[i]);
        }
    }
    std::set<std::string> valued = {"model",    "seconds",    "cfg",           "steps",
                                    "sampler",  "seed",       "samples",       "out",
                                    "joints",   "trajectory", "control-scale", "fit-trajectory",
                                    "threads",  "device",     "precision",     "targets",
                                    "guidance", "pin-feet",   "heading"};
    for (const auto& name : come::cli::compositionOptionNames()) valued.insert(name);
    const come::cli::Args args(rest, valued);
    if (!args.positional().empty())
        throw come::cli::UsageError("unexpected argument '" + args.positional()[0] + "'");
    // The clips and the timeline file are read and checked before the model loads.
    std::optional<come::CompositionRequest> composition =
        come::cli::compositionRequest(args, prompts);
    if (prompts.empty() && !composition)
        throw come::cli::UsageError("at least one --prompt (or a --timeline) is needed");
    const fs::path out = args.str("out");
    const std::string ext = out.extension().string();
    if (ext != ".npy" && ext != ".bvh")
        throw come::cli::UsageError("--out must end in .npy or .bvh");
#ifndef COME_GENERATE_HAS_BVH
    if (ext == ".bvh") throw come::cli::UsageError("this build has no BVH export; use .npy");
#endif
    come::GenerationRequest request;
    request.prompts = prompts;
    request.seconds = static_cast<float>(args.number("seconds", 6.0));
    request.cfgScale = static_cast<float>(args.number("cfg", 2.5));
    // Ranges are come::validateRequest's (below); here only what fits an int.
    const auto toInt = [](int64_t v) {
        return static_cast<int>(std::clamp<int64_t>(v, INT32_MIN, INT32_MAX));
    };
    request.sampler = come::parseSamplerChoice(
        args.str("sampler", come::samplerChoiceName(come::kDefaultSampler)));
    // Without --steps: 10, or the student's default (set once the model is loaded) for lcm.
    request.steps =
        toInt(args.integer("steps", request.sampler == come::SamplerChoice::kLcm ? 1 : 10));
    const int64_t seed = args.integer("seed", 1);
    if (seed < 0) throw come::cli::UsageError("--seed must be >= 0");
    request.seed = static_cast<uint64_t>(seed);
    request.samplesPerPrompt = toInt(args.integer("samples", 1));
    request.guidance = static_cast<float>(args.number("guidance", 1.0));
    const int64_t pin = args.integer("pin-feet", 1);
    if (pin != 0 && pin != 1) throw come::cli::UsageError("--pin-feet must be 0 or 1");
    request.pinFeet = pin == 1;
    if (composition && args.has("heading"))
        throw come::cli::UsageError(
            "--heading applies to single clips (a timeline starts "
            "facing +Z)");
    come::cli::applyHeadingOption(args, request);
    if (composition) {
        // Targets, guidance and pinning as for single clips, on timelines only: kept frames
        // come out exactly (validateComposition refuses targets beside them).
        if (!composition->keep.empty() && (args.optional("guidance") || args.optional("pin-feet")))
            throw come::cli::UsageError(
                "--guidance and --pin-feet apply to a timeline, not to --extend, --from/--to or "
                "--redo (their kept frames come out exactly)");
        if (auto file = args.optional("targets"))
            composition->targets = come::readJointTargets(*file, composition->frames);
        composition->guidance = request.guidance;
        composition->pinFeet = request.pinFeet;
        composition->cfgScale = request.cfgScale;
        composition->steps = request.steps;
        composition->sampler = request.sampler;
        composition->seed = request.seed;
    }
    try {  // before the model loads: a bad option fails at once
        if (composition)
            come::validateComposition(*composition);
        else
            come::validateRequest(request);
    } catch (const std::invalid_argument& e) {
        throw come::cli::UsageError(e.what());
    }
    come::cli::applyThreadsOption(args);
    const come::ComputeOptions compute = come::cli::computeOptions(args);

    // Without --model: the embedded default model ($COME_MODEL_DIR overrides its place).
    std::string modelDir = args.str("model", "");
    if (modelDir.empty()) {
        const char* env = std::getenv("COME_MODEL_DIR");
        modelDir = env && *env ? env : COME_DEFAULT_MODEL_DIR;
    }
    const auto generator = come::Generator::load(modelDir, {}, compute);
    std::fprintf(stderr, "model on %s (%s)\n", generator->device().c_str(),
                 generator->precision().c_str());
    if (const auto student = generator->student();
        student && request.sampler == come::SamplerChoice::kLcm && !args.optional("steps")) {
        request.steps = student->defaultSteps;
        if (composition) composition->steps = student->defaultSteps;
    }
    if (composition) {
        std::vector<std::string> segmentPrompts;
        for (const auto& segment : composition->segments) segmentPrompts.push_back(segment.prompt);
        printFamiliarity(*generator, segmentPrompts);
        const come::GeneratedClip clip = generator->compose(*composition, printProgress);
        writeClip(clip, out, args.optional("joints"));
        std::string transitions;
        for (int frame : clip.transitions) {
            char at[32];
            std::snprintf(at, sizeof at, "%.2f s", frame / 20.0);
            transitions += (transitions.empty() ? "; transitions at " : ", ") + std::string(at);
        }
        const std::string what = composition->segments.size() == 1
                                     ? "\"" + composition->segments[0].prompt + "\""
                                     : std::to_string(composition->segments.size()) + " segments";
        std::printf("wrote %s: %s, %d frames (%.1f s)%s\n", out.string().c_str(), what.c_str(),
                    clip.features.frames, clip.features.frames / 20.0, transitions.c_str());
        return 0;
    }
    if (auto file = args.optional("trajectory")) {
        // Parsed for the clip's real length, so keyframes past its end are named errors.
        const auto constraint = come::readTrajectory(*file, generator->framesFor(request.seconds));
        come::PelvisTrajectory path;
        for (int f = 0; f < constraint.frames; ++f) {
            path.positions.emplace_back(constraint.xyz[3 * f], constraint.xyz[3 * f + 1],
                                        constraint.xyz[3 * f + 2]);
            path.mask.push_back(constraint.mask[f]);
        }
        request.trajectory = std::move(path);
        request.controlScale = static_cast<float>(args.number("control-scale", 1.0));
        const int64_t fit = args.integer("fit-trajectory", 1);
        if (fit != 0 && fit != 1) throw come::cli::UsageError("--fit-trajectory must be 0 or 1");
        request.fitTrajectory = fit == 1;
    }
    // Read for the clip's real length, so targets past its end are named errors.
    if (auto file = args.optional("targets"))
        request.targets = come::readJointTargets(*file, generator->framesFor(request.seconds));
    try {
        come::validateRequest(request, *generator);
    } catch (const std::invalid_argument& e) {
        throw std::runtime_error(modelDir + ": " + e.what());
    }
    printFamiliarity(*generator, request.prompts);
    const auto clips = generator->generate(request, printProgress);
    for (size_t i = 0; i < clips.size(); ++i) {
        const auto& clip = clips[i];
        const fs::path path = numbered(out, i, clips.size());
        const auto joints = args.optional("joints");
        writeClip(clip, path,
                  joints ? std::optional<std::string>(numbered(*joints, i, clips.size()).string())
                         : std::nullopt);
        std::printf("wrote %s: \"%s\" sample %d, %d frames (%.1f s)\n", path.string().c_str(),
                    clip.prompt.c_str(), clip.sample, clip.features.frames,
                    clip.features.frames / 20.0);
        if (clip.heading != 0.0f) printHeading(clip.heading, path);
    }
    return 0;
}

}  // namespace

COME_COMMAND(
    "generate",
    "[--model DIR] --prompt TEXT [--prompt TEXT ...] [--seconds 6] [--cfg 2.5] [--steps 10] "
    "[--sampler dpmpp-ode|dpmpp-sde|ddim|ddpm|lcm] [--seed 1] [--samples N] "
    "--out CLIP.npy|CLIP.bvh [--joints JOINTS.npy] [--trajectory PATH.json "
    "[--control-scale 1] [--fit-trajectory 1|0]] [--targets TARGETS.json] [--guidance 1] "
    "[--pin-feet 1|0] [--heading auto|DEGREES] [--threads N] [--device auto|cpu|cuda|cuda:N] "
    "[--precision float32|float16|bfloat16] | compose: --timeline FILE.json [--trajectory "
    "PATH.json] [--targets TARGETS.json] [--guidance 1] [--pin-feet 1|0] | --extend CLIP.npy "
    "--prompt TEXT --seconds N | --from A.npy --to B.npy --prompt TEXT --seconds N | --redo "
    "CLIP.npy --span START:END --prompt TEXT",
    "generate motion clips from text prompts, or compose one over a timeline", runGenerate);
