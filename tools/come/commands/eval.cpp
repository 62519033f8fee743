// `come eval`: the T2M protocol (Table 1) for a model directory against its test split, with a
// trained evaluator: ground-truth and model rows, mean and 95% CI over repeats, as Markdown
// and (optionally) JSON.
#include <chrono>
#include <cstdio>
#include <memory>
#include <stdexcept>

#include "come/args.hpp"
#include "come/command.hpp"
#include "come/compute_option.hpp"
#include "come/skeleton/atomic_file.hpp"
#include "come/skeleton/progress.hpp"
#include "come/threads_option.hpp"
#include "eval/control_protocol.hpp"
#include "eval/model_source.hpp"
#include "eval/report_json.hpp"
#include "eval/synonym_perturbation.hpp"
#include "eval/t2m_protocol.hpp"

namespace {

// `--control MODE`: Table 6 (trajectory errors, FID, R-precision, diversity) with and without
// the model's ControlNet.
int runControlEval(const come::cli::Args& args, const come::LoadedModel& model,
                   come::eval::TrainedEvaluator& evaluator,
                   const std::vector<const come::DatasetItem*>& items,
                   const come::eval::ModelSourceOptions& gen, uint64_t seed,
                   come::eval::ControlMode mode) {
    come::eval::ControlOptions options;
    options.mode = mode;
    options.generation = gen;
    options.seed = seed;
    options.guidance.strength =
        static_cast<float>(args.number("guidance", options.guidance.strength));
    options.guidance.iterations =
        static_cast<int>(args.integer("guidance-iterations", options.guidance.iterations));
    options.guidance.finalIterations = static_cast<int>(
        args.integer("guidance-final-iterations", options.guidance.finalIterations));
    options.pinning.leashFraction =
        static_cast<float>(args.number("pin-leash", options.pinning.leashFraction));
    options.guidance.maxStep =
        static_cast<float>(args.number("guidance-max-step", options.guidance.maxStep));
    options.guidance.tolerance =
        static_cast<float>(args.number("guidance-tolerance", options.guidance.tolerance));
    options.pinning.maxPlantedSpeed =
        static_cast<float>(args.number("pin-speed", options.pinning.maxPlantedSpeed));
    const std::string heading = args.str("heading", "auto");
    if (heading != "auto" && heading != "forward")
        throw come::cli::UsageError("--heading must be auto or forward");
    options.startHeading = heading == "auto";
    const auto start = std::chrono::steady_clock::now();
    come::ProgressBar bar("generate", 3 * static_cast<int64_t>(items.size()));
    int64_t generated = 0;
    const auto rows = come::eval::evaluateControl(model, evaluator, items, options, [&](int64_t n) {
        generated += n;
        bar.update(generated);
    });
    bar.finish();
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const std::string table = come::eval::toMarkdown(come::eval::controlTable(rows));
    std::string md = "# Trajectory control evaluation (" + come::eval::controlModeName(mode) +
                     ")\n\nModel `" + args.str("model") + "`, data `" + args.str("data") +
                     "`, evaluator `" + args.str("evaluator") +
                     "`; one generation per captioned clip with its own pelvis path; errors "
                     "over constrained frames, 50 cm threshold. Time " +
                     come::formatDuration(seconds) + ".\n\n" + table;
    come::writeFileAtomically(args.str("out"), md);
    if (auto json = args.optional("json")) {
        nlohmann::json j = nlohmann::json::object();
        j["mode"] = come::eval::controlModeName(mode);
        for (const auto& r : rows)
            j["rows"].push_back({{"name", r.name},
                                 {"fid", r.fid},
                                 {"r_precision_top3", r.top3},
                                 {"diversity", r.diversity},
                                 {"trajectory_error", r.trajectoryError},
                                 {"location_error", r.locationError},
                                 {"average_error_m", r.averageError},
                                 {"average_ground_error_m", r.groundError},
                                 {"foot_skating", r.footSkating},
                                 {"seconds_per_clip", r.secondsPerClip}});
        come::writeFileAtomically(*json, j.dump(2) + "\n");
    }
    std::printf("%s", table.c_str());
    std::printf("wrote %s (%s)\n", args.str("out").c_str(), come::formatDuration(seconds).c_str());
    return 0;
}

int runEval(const std::vector<std::string>& argv) {
    const come::cli::Args args(argv,
                               {"model",
                                "data",
                                "evaluator",
                                "repeats",
                                "mm-samples",
                                "mm-captions",
                                "split",
                                "out",
                                "json",
                                "seed",
                                "batch",
                                "cfg",
                                "steps",
                                "sampler",
                                "threads",
                                "control",
                                "synonyms",
                                "device",
                                "precision",
                                "guidance",
                                "guidance-iterations",
                                "guidance-max-step",
                                "guidance-final-iterations",
                                "guidance-tolerance",
                                "pin-leash",
                                "pin-speed",
                                "heading"},
                               {});
    if (!args.positional().empty())
        throw come::cli::UsageError("unexpected argument '" + args.positional()[0] + "'");
    if (args.optional("control") && args.optional("synonyms"))
        throw come::cli::UsageError("--synonyms applies to the T2M protocol, not to --control");
    come::eval::T2mOptions options;
    options.repeats = static_cast<int>(args.integer("repeats", 20));
    options.mmSamples = static_cast<int>(args.integer("mm-samples", 10));
    options.mmCaptions = static_cast<int>(args.integer("mm-captions", 100));
    options.seed = static_cast<uint64_t>(args.integer("seed", 0));
    if (options.repeats < 1 || options.repeats > 1000)
        throw come::cli::UsageError("--repeats must be in 1..1000");
    if (options.mmSamples < 2 || options.mmSamples > 100)
        throw come::cli::UsageError("--mm-samples must be in 2..100");
    if (options.mmCaptions < 0 || options.mmCaptions > 100000)
        throw come::cli::UsageError("--mm-captions must be in 0..100000");
    come::eval::ModelSourceOptions gen;
    gen.batch = static_cast<int>(args.integer("batch", 32));
    gen.cfgScale = static_cast<float>(args.number("cfg", 2.5));
    gen.steps = static_cast<int>(args.integer("steps", 10));
    gen.sampler = come::parseSamplerChoice(
        args.str("sampler", come::samplerChoiceName(come::kDefaultSampler)));
    come::cli::applyThreadsOption(args);
    const std::string split = args.str("split", "test");
    const std::string outPath = args.str("out");

    const come::MotionDataset data = come::loadMotionDataset(args.str("data"), split);
    std::vector<const come::DatasetItem*> items;
    for (const auto& item : data.items) items.push_back(&item);
    come::eval::TrainedEvaluator evaluator =
        come::eval::TrainedEvaluator::load(args.str("evaluator"));
    const come::LoadedModel model =
        come::loadModelDirectory(args.str("model"), {}, come::cli::computePlacement(args));

    if (auto mode = args.optional("control"))
        return runControlEval(args, model, evaluator, items, gen, options.seed,
                              come::eval::parseControlMode(*mode));

    come::eval::T2mProtocol protocol(evaluator, items, options);
    std::printf("eval: %zu %s clips, %d repeats, %lld motions to generate\n", protocol.clips(),
                split.c_str(), options.repeats,
                static_cast<long long>(protocol.generatedMotions()));
    const auto start = std::chrono::steady_clock::now();
    come::ProgressBar gtBar("ground truth", options.repeats);
    const come::eval::T2mRow gt =
        protocol.groundTruth("Real motion", [&](int done, int) { gtBar.update(done); });
    gtBar.finish();
    come::ProgressBar bar("generate", protocol.generatedMotions());
    int64_t generated = 0;
    come::eval::MotionSource source = come::eval::modelMotionSource(model, gen, [&](int64_t n) {
        generated += n;
        bar.update(generated);
    });
    std::string rowName = model.manifest.name, perturbationNote;
    nlohmann::json perturbationJson;
    if (auto path = args.optional("synonyms")) {
        // SATO: the model hears the swapped caption, the evaluator scores the original.
        auto table =
            std::make_shared<const come::eval::SynonymTable>(come::eval::SynonymTable::read(*path));
        std::vector<std::string> captions;
        for (const auto* item : items)
            for (const auto& text : item->texts) captions.push_back(text.caption);
        const auto coverage = come::eval::perturbationCoverage(*table, captions);
        if (coverage.swappedWords == 0)
            throw std::runtime_error(*path + ": no word of the " + split +
                                     " captions is in the table");
        source = [table, inner = std::move(source)](const std::vector<std::string>& texts,
                                                    const std::vector<int>& frames, uint64_t seed) {
            std::vector<std::string> swapped;
            swapped.reserve(texts.size());
            for (const auto& t : texts) swapped.push_back(table->perturb(t));
            return inner(swapped, frames, seed);
        };
        rowName += " (synonym-swapped captions)";
        const std::string example = captions.empty() ? "" : captions.front();
        perturbationNote = " Captions perturbed with `" + *path + "` (SATO's protocol: the model " +
                           "generates from the swapped caption, the evaluator scores against the " +
                           "original): " + std::to_string(coverage.changedCaptions) + " of " +
                           std::to_string(coverage.captions) + " captions changed, " +
                           std::to_string(coverage.swappedWords) + " of " +
                           std::to_string(coverage.words) + " words swapped; for example \"" +
                           example + "\" becomes \"" + table->perturb(example) + "\".";
        perturbationJson = {{"synonyms", *path},
                            {"captions", coverage.captions},
                            {"changed_captions", coverage.changedCaptions},
                            {"words", coverage.words},
                            {"swapped_words", coverage.swappedWords}};
    }
    const come::eval::T2mRow row = protocol.model(rowName, source);
    bar.finish();
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

    std::string md = "# Text-to-motion evaluation\n\n";
    md += "Model `" + args.str("model") + "`, data `" + args.str("data") + "` (" + split +
          " split, " + std::to_string(protocol.clips()) + " clips), evaluator `" +
          args.str("evaluator") + "`; " + std::to_string(options.repeats) +
          " repeats, mean ± 95% confidence interval (1.96 · std / √n, population std). "
          "MModality: " +
          std::to_string(options.mmSamples) + " samples for up to " +
          std::to_string(options.mmCaptions) + " captions. Sampler " +
          come::samplerChoiceName(gen.sampler) + ", " + std::to_string(gen.steps) + " steps, CFG " +
          come::eval::formatNumber(gen.cfgScale, 2) + "." + perturbationNote + " Time " +
          come::formatDuration(seconds) + ".\n\n";
    md += come::eval::toMarkdown(come::eval::t2mTable({gt, row}));
    come::writeFileAtomically(outPath, md);
    if (auto json = args.optional("json")) {
        nlohmann::json j = come::eval::t2mReportJson(gt, row);
        if (!perturbationJson.is_null()) j["perturbation"] = perturbationJson;
        come::writeFileAtomically(*json, j.dump(2) + "\n");
    }
    std::printf("%s", come::eval::toMarkdown(come::eval::t2mTable({gt, row})).c_str());
    std::printf("wrote %s (%s)\n", outPath.c_str(), come::formatDuration(seconds).c_str());
    return 0;
}

}  // namespace

COME_COMMAND("eval",
             "--model DIR --data DATASET --evaluator DIR --out REPORT.md [--json OUT.json] "
             "[--repeats 20] [--mm-samples 10] [--mm-captions 100] [--split test] [--seed 0] "
             "[--batch 32] [--cfg 2.5] [--steps 10] [--sampler dpmpp-ode] [--threads N] [--device "
             "auto|cpu|cuda:N] [--precision float32|float16|bfloat16] "
             "[--control dense|sparse|end [--heading auto|forward]] [--synonyms TABLE.json]",
             "T2M metrics (FID, R-precision, MM-Dist, Diversity, MModality) of a model, Table 1; "
             "with --synonyms, SATO's synonym-perturbed captions",
             runEval);
