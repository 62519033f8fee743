// `come train mocmae|text|ccdit|controlnet`: the stage trainers (tools/train/stages). Ctrl-C writes
// a checkpoint; --resume continues exactly.
#include <cstdio>

#include "come/args.hpp"
#include "come/command.hpp"
#include "come/compute_option.hpp"
#include "train/stages/ccdit_stage.hpp"
#include "train/stages/controlnet_stage.hpp"
#include "train/stages/decoder_stage.hpp"
#include "train/stages/lcm_stage.hpp"
#include "train/stages/stage_config.hpp"
#include "train/stages/text_stage.hpp"

namespace {

using come::stages::StageOptions;

const char* const kStages = "mocmae, text, ccdit, controlnet, decoder, lcm, evaluator, finetune";

// {"base": NAME} from --config-name, overridden by --config FILE.
nlohmann::json stageJson(const come::cli::Args& args) {
    nlohmann::json j = nlohmann::json::object();
    if (auto file = args.optional("config")) j = come::stages::readJsonFile(*file);
    if (!j.is_object()) throw std::runtime_error(args.str("config") + ": must be a JSON object");
    if (auto name = args.optional("config-name")) j["base"] = *name;
    return j;
}

std::string configSource(const come::cli::Args& args) {
    return args.str("config", "--config-name");
}

void report(const char* stage, const come::stages::StageResult& r, const std::string& out) {
    std::printf("%s: steps %lld -> %lld in %.1f s, %.2f clips/s (%lld training clips)%s\n", stage,
                static_cast<long long>(r.run.startStep), static_cast<long long>(r.run.endStep),
                r.run.seconds, r.run.clipsPerSecond, static_cast<long long>(r.clips),
                r.run.stoppedEarly ? "; stopped early, continue with --resume" : "");
    if (!r.run.stoppedEarly) std::printf("%s: weights in %s\n", stage, out.c_str());
}

// The stages that write RUN/model say where it is once they finish.
void reportModel(const char* stage, const come::stages::StageResult& r, const StageOptions& options,
                 const char* what) {
    if (!r.run.stoppedEarly)
        std::printf("%s: model directory%s %s\n", stage, what,
                    (options.out / "model").string().c_str());
}

int runTrain(const std::vector<std::string>& argv) {
    // `come train evaluator|finetune ...` is `come train-evaluator|train-finetune ...` (their
    // own options).
    if (!argv.empty() && (argv[0] == "evaluator" || argv[0] == "finetune")) {
        for (const auto& command : come::cli::commands()) {
            if (command.name != "train-" + argv[0]) continue;
            if (argv.size() > 1 && (argv[1] == "--help" || argv[1] == "-h")) {
                std::printf("usage: come train %s %s\n%s\n", argv[0].c_str(), command.usage.c_str(),
                            command.summary.c_str());
                return 0;
            }
            return command.run(std::vector<std::string>(argv.begin() + 1, argv.end()));
        }
        throw come::cli::UsageError("this build has no " + argv[0] + " training");
    }
    const come::cli::Args args(argv,
                               {"data", "out", "config", "config-name", "steps", "threads",
                                "device", "mocmae", "text", "model", "init", "max-steps-this-run"},
                               {"resume", "print-config"});
    if (args.positional().size() != 1)
        throw come::cli::UsageError(std::string("expected one stage: ") + kStages);
    const std::string stage = args.positional()[0];
    if (args.has("init") && stage != "ccdit")
        throw come::cli::UsageError("--init starts a ccDIT from a model's: stage ccdit only");
    if (args.has("print-config")) {
        // The complete configuration (every field) to copy into a --config file.
        const nlohmann::json j = stageJson(args);
        nlohmann::json full;
        if (stage == "mocmae")
            full = come::stages::MocmaeStageConfig::fromJson(j, configSource(args)).toJson();
        else if (stage == "text")
            full = come::stages::TextStageConfig::fromJson(j, configSource(args)).toJson();
        else if (stage == "ccdit")
            full = come::stages::CcditStageConfig::fromJson(j, configSource(args)).toJson();
        else if (stage == "controlnet")
            full = come::stages::ControlNetStageConfig::fromJson(j, configSource(args)).toJson();
        else if (stage == "decoder")
            full = come::stages::DecoderStageConfig::fromJson(j, configSource(args)).toJson();
        else if (stage == "lcm")
            full = come::stages::LcmStageConfig::fromJson(j, configSource(args)).toJson();
        else
            throw come::cli::UsageError("unknown stage '" + stage + "' (" + kStages + ")");
        std::printf("%s\n", full.dump(2).c_str());
        return 0;
    }
    StageOptions options;
    options.data = args.str("data");
    options.out = args.str("out");
    options.resume = args.has("resume");
    options.steps = args.integer("steps", -1);
    options.threads = static_cast<int>(args.integer("threads", -1));
    options.maxStepsThisRun = args.integer("max-steps-this-run", -1);
    if (auto device = args.optional("device")) options.device = come::cli::trainingDevice(*device);
    if (options.steps < -1 || options.steps > 100'000'000)
        throw come::cli::UsageError("--steps must be in 0..100000000");
    if (options.threads < -1 || options.threads > 1024)
        throw come::cli::UsageError("--threads must be in 0..1024");
    come::train::Trainer::installSignalHandlers();
    const nlohmann::json j = stageJson(args);
    if (stage == "mocmae") {
        const auto config = come::stages::MocmaeStageConfig::fromJson(j, configSource(args));
        report("mocmae", come::stages::trainMocmae(config, options), options.out.string());
    } else if (stage == "text") {
        const auto config = come::stages::TextStageConfig::fromJson(j, configSource(args));
        report("text", come::stages::trainTextEncoder(config, args.str("mocmae"), options),
               options.out.string());
    } else if (stage == "ccdit") {
        const auto config = come::stages::CcditStageConfig::fromJson(j, configSource(args));
        come::stages::CcditRuns runs{args.str("mocmae"), args.str("text"), std::nullopt};
        if (auto init = args.optional("init")) runs.init = *init;
        const auto result = come::stages::trainCcdit(config, runs, options);
        report("ccdit", result, options.out.string());
        reportModel("ccdit", result, options, "");
    } else if (stage == "controlnet") {
        const auto config = come::stages::ControlNetStageConfig::fromJson(j, configSource(args));
        const auto result = come::stages::trainControlNet(config, args.str("model"), options);
        report("controlnet", result, options.out.string());
        reportModel("controlnet", result, options, " with the ControlNet");
    } else if (stage == "decoder") {
        const auto config = come::stages::DecoderStageConfig::fromJson(j, configSource(args));
        const auto result = come::stages::trainDecoder(config, args.str("model"), options);
        report("decoder", result, options.out.string());
        reportModel("decoder", result, options, " with the fine-tuned MoCMAE decoder");
    } else if (stage == "lcm") {
        const auto config = come::stages::LcmStageConfig::fromJson(j, configSource(args));
        const auto result = come::stages::distillStudent(config, args.str("model"), options);
        report("lcm", result, options.out.string());
        reportModel("lcm", result, options, " with the distilled student");
    } else {
        throw come::cli::UsageError("unknown stage '" + stage + "' (" + kStages + ")");
    }
    return 0;
}

}  // namespace

COME_COMMAND(
    "train",
    "mocmae|text|ccdit|controlnet|decoder|lcm|evaluator|finetune --data DATASET --out RUN "
    "[--mocmae RUN] [--text RUN|DIR|HYBRID.json] [--init DIR (ccdit: start from a model's)] "
    "[--model DIR (controlnet, decoder, lcm)] "
    "[--config FILE.json] [--config-name paper|embedded|tiny] [--steps N] "
    "[--threads N] [--device auto|cpu|cuda|cuda:N] [--resume] [--print-config]",
    "train a COME stage (MoCMAE, default text encoder, ccDIT, ControlNet; decoder: fine-tune a "
    "model's MoCMAE decoder, encoder frozen; lcm: distil a model's ccDIT into a few-step student "
    "shipped beside it; finetune: a packaged model on a new dataset)",
    runTrain);
