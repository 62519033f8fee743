// `come eval-prompts`: does a model do what a prompt asks? Generates every prompt of a suite
// (assets/eval/prompt_suite.json) over several samples, runs the prompt's joint-space content
// checks on each clip, and reports per-content pass rates for in-vocabulary, paraphrased and
// unseen-combination prompts next to real takes' rates (with --data). --real-only measures the
// real takes alone (calibration); --measures writes every real clip's measures as TSV;
// --captions checks the suite's wording against the caption table first (warnings).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <set>

#include "come/args.hpp"
#include "come/command.hpp"
#include "come/compute_option.hpp"
#include "come/skeleton/atomic_file.hpp"
#include "come/skeleton/captions.hpp"
#include "come/skeleton/dataset.hpp"
#include "come/skeleton/progress.hpp"
#include "come/threads_option.hpp"
#include "eval/prompt_evaluation.hpp"
#include "eval/prompt_report.hpp"
#include "eval/real_content_rates.hpp"
#include "eval/suite_vocabulary.hpp"

namespace {

int runEvalPrompts(const std::vector<std::string>& argv) {
    const come::cli::Args args(
        argv,
        {"model", "suite", "seeds", "seed", "data", "split", "out", "json", "measures", "captions",
         "cfg", "steps", "sampler", "threads", "device", "precision"},
        {"real-only"});
    if (!args.positional().empty())
        throw come::cli::UsageError("unexpected argument '" + args.positional()[0] + "'");
    const bool realOnly = args.has("real-only");
    if (realOnly && !args.has("data")) throw come::cli::UsageError("--real-only needs --data");
    if (args.has("measures") && !args.has("data"))
        throw come::cli::UsageError("--measures needs --data");
    come::cli::applyThreadsOption(args);
    const come::ComputeOptions compute = come::cli::computeOptions(args);
    const std::string suitePath = args.str("suite");
    const come::eval::PromptSuite suite = come::eval::readPromptSuite(suitePath);
    // With the caption table: the suite's wording rules (and, with --data, its unseen
    // combinations against the dataset's labels) as warnings before any work.
    if (auto captions = args.optional("captions")) {
        std::set<std::pair<std::string, std::string>> captured;
        if (auto data = args.optional("data"))
            for (const auto& [id, label] : come::parseLabels(
                     come::readFileLimited(std::filesystem::path(*data) / "labels.tsv", 64 << 20),
                     *data + "/labels.tsv"))
                captured.insert(label);
        for (const auto& problem : come::eval::suiteVocabularyProblems(
                 suite, come::readCaptionTable(*captions), captured))
            std::fprintf(stderr, "warning: %s: %s\n", suitePath.c_str(), problem.c_str());
    }

    come::eval::PromptEvaluationOptions options;
    const int64_t seeds = args.integer("seeds", 4);
    if (seeds < 1 || seeds > 64) throw come::cli::UsageError("--seeds must be in 1..64");
    options.seeds = static_cast<int>(seeds);
    const int64_t seed = args.integer("seed", 1);
    if (seed < 0) throw come::cli::UsageError("--seed must be >= 0");
    options.seed = static_cast<uint64_t>(seed);
    options.cfgScale = static_cast<float>(args.number("cfg", 2.5));
    const int64_t steps = args.integer("steps", 10);
    if (steps < 1 || steps > 1000) throw come::cli::UsageError("--steps must be in 1..1000");
    options.steps = static_cast<int>(steps);
    options.sampler = come::parseSamplerChoice(
        args.str("sampler", come::samplerChoiceName(come::kDefaultSampler)));

    const auto start = std::chrono::steady_clock::now();
    come::eval::PromptReportInfo info;
    info.suite = suitePath;
    info.seeds = options.seeds;
    info.seed = options.seed;
    std::optional<come::eval::RealContentRates> real, realAll;
    if (auto data = args.optional("data")) {
        info.dataset = *data;
        info.split = args.str("split", "test");
        std::fprintf(stderr, "measuring the real %s takes of %s\n", info.split.c_str(),
                     data->c_str());
        real = come::eval::measureRealContents(come::loadMotionDataset(*data, info.split).items);
        if (real->clips.empty())
            throw std::runtime_error(*data + ": no clip of the " + info.split +
                                     " split has a content label with checks (labels.tsv)");
        // Every take too: the rare contents have no take in the test split.
        if (info.split != "all")
            realAll = come::eval::measureRealContents(come::loadMotionDataset(*data, "all").items);
        if (auto tsv = args.optional("measures"))
            come::writeFileAtomically(
                *tsv, come::eval::measuresTsv(realAll ? realAll->clips : real->clips));
    }

    std::vector<come::eval::PromptOutcome> outcomes;
    if (!realOnly) {
        // Without --model: the embedded default model ($COME_MODEL_DIR overrides its place).
        info.model = args.str("model", "");
        if (info.model.empty()) {
            const char* env = std::getenv("COME_MODEL_DIR");
            info.model = env && *env ? env : COME_DEFAULT_MODEL_DIR;
        }
        const auto generator = come::Generator::load(info.model, {}, compute);
        come::ProgressBar bar("generate", static_cast<int64_t>(suite.prompts.size()) * seeds);
        outcomes = come::eval::evaluatePrompts(
            *generator, suite, options,
            [&](int64_t done, int64_t, const std::string& prompt) { bar.update(done, prompt); });
        bar.finish();
    }
    info.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

    const auto rows =
        come::eval::contentRows(outcomes, real ? &*real : nullptr, realAll ? &*realAll : nullptr);
    const std::string md =
        come::eval::promptReportMarkdown(info, rows, outcomes, real ? &*real : nullptr,
                                         realAll ? &*realAll : nullptr) +
        "\nTime " + come::formatDuration(info.seconds) + ".\n";
    if (auto out = args.optional("out")) come::writeFileAtomically(*out, md);
    if (auto json = args.optional("json"))
        come::writeFileAtomically(
            *json, come::eval::promptReportJson(info, rows, outcomes, real ? &*real : nullptr,
                                                realAll ? &*realAll : nullptr)
                           .dump(2) +
                       "\n");
    std::printf("%s", md.c_str());
    return 0;
}

}  // namespace

COME_COMMAND("eval-prompts",
             "--suite FILE [--model DIR] [--seeds 4] [--seed 1] [--data DATASET [--split test] "
             "[--measures OUT.tsv] [--real-only]] [--captions TABLE.json] [--out REPORT.md] "
             "[--json OUT.json] [--cfg 2.5] "
             "[--steps 10] [--sampler NAME] [--threads N] [--device auto|cpu|cuda:N] [--precision "
             "float32|float16|bfloat16]",
             "per-content pass rates of joint-space checks for a prompt suite (in-vocabulary, "
             "paraphrased, unseen combinations), next to real takes' rates",
             runEvalPrompts);
