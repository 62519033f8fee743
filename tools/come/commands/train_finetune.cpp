// `come train finetune` (dispatched here as `come train-finetune`): a packaged model adapted to
// a dataset (train/stages/finetune_pipeline.hpp), then the held-out report comparing it with the
// model it started from (eval/finetune_report.hpp), written to RUN/report.md and .json and into
// RUN/model's card.
#include <cstdio>
#include <cstdlib>
#include <memory>

#include "come/args.hpp"
#include "come/command.hpp"
#include "come/skeleton/atomic_file.hpp"
#include "come/skeleton/dataset.hpp"
#include "come/skeleton/progress.hpp"
#include "come/threads_option.hpp"
#include "eval/finetune_report.hpp"
#include "eval/report_table.hpp"
#include "train/stages/finetune_pipeline.hpp"
#include "train/stages/stage_config.hpp"
#include "train/trainer.hpp"

namespace {

namespace fs = std::filesystem;
using come::stages::FinetunePlan;

// --config FILE.json: {"ccdit": {...}, "decoder": {...}, "controlnet": {...}}, each a stage
// configuration ("base" and "train" overrides; `come train finetune --print-config`); a
// "decoder" object turns the decoder phase on.
void applyConfigFile(FinetunePlan& plan, const std::string& path) {
    const nlohmann::json j = come::stages::readJsonFile(path);
    if (!j.is_object()) throw std::runtime_error(path + ": must be a JSON object");
    come::stages::requireKnownKeys(j, {"ccdit", "decoder", "controlnet"}, path);
    if (j.contains("ccdit"))
        plan.ccdit = come::stages::CcditFinetuneConfig::fromJson(j["ccdit"], path + ": ccdit");
    if (j.contains("decoder"))
        plan.decoder = come::stages::DecoderStageConfig::fromJson(j["decoder"], path + ": decoder");
    if (j.contains("controlnet"))
        plan.controlnetConfig =
            come::stages::ControlNetStageConfig::fromJson(j["controlnet"], path + ": controlnet");
}

std::string defaultModelDir() {
    const char* env = std::getenv("COME_MODEL_DIR");
    return env && *env ? env : COME_DEFAULT_MODEL_DIR;
}

int64_t steps(const come::cli::Args& args, const char* name) {
    const int64_t n = args.integer(name, -1);
    if (n < -1 || n > 100'000'000)
        throw come::cli::UsageError(std::string("--") + name + " must be in 0..100000000");
    return n;
}

// Before training: the caption words the model cannot hear, so a fine-tune cannot teach them.
void warnUnknownWords(const come::stages::CaptionCoverage& coverage) {
    std::fprintf(stderr,
                 "finetune: %lld captions; the model's text encoder knows %.1f%% of their words\n",
                 static_cast<long long>(coverage.captions), 100.0 * coverage.knownShare());
    if (coverage.mostFrequentUnknown.empty()) return;
    std::string list;
    for (const auto& [word, n] : coverage.mostFrequentUnknown)
        list += (list.empty() ? "" : ", ") + word + " (" + std::to_string(n) + ")";
    std::fprintf(stderr,
                 "finetune: words it does not know are not heard, so they cannot be learned: %s\n",
                 list.c_str());
}

// The card's section: what was trained on what, how long, and the held-out report.
std::string cardSection(const FinetunePlan& plan, const come::stages::FinetuneOutcome& outcome,
                        const come::stages::CaptionCoverage& coverage,
                        const std::string& reportMarkdown) {
    std::string md = "## Fine-tune\n\nFine-tuned from `" + plan.model.filename().string() +
                     "` on the dataset `" + come::datasetName(plan.data) + "` (`come train " +
                     "finetune`). The MoCMAE encoder, the text encoder and the latent and " +
                     "feature statistics are the base model's; the ControlNet was " +
                     (plan.controlnet == come::stages::ControlNetPolicy::Keep      ? "kept"
                      : plan.controlnet == come::stages::ControlNetPolicy::Refresh ? "refreshed"
                                                                                   : "dropped") +
                     "; a distilled student of the base model (sampler lcm) does not carry over "
                     "(`come train lcm` distils the fine-tuned ccDIT).\n\n";
    come::eval::MarkdownTable phases{{"phase", "steps", "clips/s", "time"}, {}};
    for (const auto& p : outcome.phases)
        phases.rows.push_back({p.name, std::to_string(p.result.run.endStep),
                               come::eval::formatNumber(p.result.run.clipsPerSecond, 1),
                               come::formatDuration(p.result.run.seconds)});
    md += come::eval::toMarkdown(phases) + "\n";
    md += "The base model's text encoder knows " +
          come::eval::formatNumber(100.0 * coverage.knownShare(), 1) + "% of the words of the " +
          std::to_string(coverage.captions) + " training captions";
    if (!coverage.mostFrequentUnknown.empty()) {
        md +=
            "; the words it does not hear (so the fine-tune cannot teach them) are, most "
            "frequent first:";
        for (const auto& [word, n] : coverage.mostFrequentUnknown)
            md += " " + word + " (" + std::to_string(n) + ")";
    }
    md += ".\n\n" + reportMarkdown;
    return md;
}

int runTrainFinetune(const std::vector<std::string>& argv) {
    const come::cli::Args args(argv,
                               {"model", "data", "out", "config", "steps", "decoder-steps",
                                "controlnet", "controlnet-steps", "evaluator", "repeats", "threads",
                                "max-steps-this-run", "cfg", "sample-steps"},
                               {"resume", "print-config"});
    if (!args.positional().empty())
        throw come::cli::UsageError("unexpected argument '" + args.positional()[0] + "'");
    FinetunePlan plan;
    if (auto file = args.optional("config")) applyConfigFile(plan, *file);
    // --decoder-steps N: the decoder phase (the file's "decoder" settings, if any) for N steps;
    // 0 leaves the decoder as it is even when the file has settings for it.
    if (const int64_t decoderSteps = steps(args, "decoder-steps"); decoderSteps == 0) {
        plan.decoder.reset();
    } else if (decoderSteps > 0) {
        if (!plan.decoder) plan.decoder = come::stages::DecoderStageConfig::byName("embedded");
        plan.decoder->train.steps = decoderSteps;
    }
    if (args.has("print-config")) {
        nlohmann::json j = {
            {"ccdit", plan.ccdit.toJson()},
            {"decoder",
             (plan.decoder ? *plan.decoder : come::stages::DecoderStageConfig::byName("embedded"))
                 .toJson()},
            {"controlnet", plan.controlnetConfig.toJson()}};
        std::printf("%s\n", j.dump(2).c_str());
        return 0;
    }
    plan.model = args.str("model", defaultModelDir());
    plan.data = args.str("data");
    plan.out = args.str("out");
    plan.resume = args.has("resume");
    plan.threads = static_cast<int>(args.integer("threads", -1));
    if (plan.threads < -1 || plan.threads > 1024)
        throw come::cli::UsageError("--threads must be in 0..1024");
    plan.maxStepsThisRun = steps(args, "max-steps-this-run");
    if (const int64_t n = steps(args, "steps"); n >= 0) plan.ccdit.train.steps = n;
    plan.controlnet = come::stages::parseControlNetPolicy(args.str("controlnet", "keep"));
    if (const int64_t n = steps(args, "controlnet-steps"); n >= 0) {
        if (plan.controlnet != come::stages::ControlNetPolicy::Refresh)
            throw come::cli::UsageError("--controlnet-steps needs --controlnet refresh");
        plan.controlnetConfig.train.steps = n;
    }
    come::eval::FinetuneReportOptions reportOptions;
    reportOptions.repeats = static_cast<int>(args.integer("repeats", 5));
    if (reportOptions.repeats < 1 || reportOptions.repeats > 100)
        throw come::cli::UsageError("--repeats must be in 1..100");
    reportOptions.generation.cfgScale = static_cast<float>(args.number("cfg", 2.5));
    reportOptions.generation.steps = static_cast<int>(args.integer("sample-steps", 10));
    if (!(reportOptions.generation.cfgScale >= 0.0f && reportOptions.generation.cfgScale <= 20.0f))
        throw come::cli::UsageError("--cfg must be in 0..20");
    if (reportOptions.generation.steps < 1 || reportOptions.generation.steps > 1000)
        throw come::cli::UsageError("--sample-steps must be in 1..1000");
    const std::string evaluatorDir = args.str("evaluator", COME_DEFAULT_EVALUATOR_DIR);
    // The evaluator is read before hours of training, so a wrong path fails at once.
    std::unique_ptr<come::eval::TrainedEvaluator> evaluator;
    if (evaluatorDir != "none")
        evaluator = std::make_unique<come::eval::TrainedEvaluator>(
            come::eval::TrainedEvaluator::load(evaluatorDir));
    come::cli::applyThreadsOption(args);
    come::train::Trainer::installSignalHandlers();

    // The base model: what the report compares with; its text encoder is the fine-tune's.
    const come::LoadedModel base = come::loadModelDirectory(plan.model);
    const auto coverage = come::stages::captionCoverage(
        *base.textEncoder, come::stages::loadMotionClips(plan.data, "train", &base.featureStats));
    warnUnknownWords(coverage);
    const come::stages::FinetuneOutcome outcome = come::stages::runFinetune(plan);
    if (outcome.stoppedEarly) {
        std::printf("finetune: stopped early; continue with --resume\n");
        return 0;
    }
    const come::LoadedModel tuned = come::loadModelDirectory(outcome.lastModel);
    // Each held-out clip generated `repeats` times by both models (when the T2M rows run).
    const std::string split = come::eval::heldOutSplit(plan.data);
    const int64_t heldOut =
        split.empty() ? 0 : int64_t(come::loadMotionDataset(plan.data, split).items.size());
    come::ProgressBar bar("held-out report", 2 * reportOptions.repeats * heldOut);
    int64_t generated = 0;
    const auto report = come::eval::finetuneReport(base, tuned, plan.data, evaluator.get(),
                                                   reportOptions, [&](int64_t n) {
                                                       generated += n;
                                                       bar.update(generated);
                                                   });
    bar.finish();
    const std::string section = cardSection(plan, outcome, coverage, report.markdown);
    come::stages::finishFineTunedModel(plan, outcome, section);
    come::writeFileAtomically(plan.out / "report.md", "# Fine-tune report\n\n" + section);
    nlohmann::json j = report.json;
    j["known_caption_words"] = coverage.knownShare();
    come::writeFileAtomically(plan.out / "report.json", j.dump(2) + "\n");
    std::printf("%s", report.markdown.c_str());
    std::printf("finetune: model directory %s, report %s\n", (plan.out / "model").string().c_str(),
                (plan.out / "report.md").string().c_str());
    return 0;
}

}  // namespace

COME_COMMAND("train-finetune",
             "[--model DIR] --data DATASET --out RUN [--steps N] [--decoder-steps N] "
             "[--controlnet keep|refresh|drop] [--controlnet-steps N] [--config FILE.json] "
             "[--evaluator DIR|none] [--repeats 5] [--cfg 2.5] [--sample-steps 10] [--threads N] "
             "[--max-steps-this-run N] [--resume] [--print-config]",
             "fine-tune a packaged model (the embedded default without --model) on a dataset, "
             "then compare it with the base on the held-out split (also `come train finetune`)",
             runTrainFinetune);
