// `come ablate STUDY`: the paper's ablations at a budget this machine affords, one Markdown table
// (and JSON) per study in OUT/:
//   mocmae   Table 4 rows trained with one base configuration and budget, judged on the test split
//            by reconstruction (Table 2) and latent clustering (Table 7)
//   ccdit    Table 5 rows (ccDIT on the frozen MoCMAE and text encoder runs), judged by T2M
//   sampler  DDPM, DDIM, DPM-Solver++ ODE and SDE at several step counts (Figure 10) with seconds
//            per clip (Table 20)
//   cfg      a CFG sweep (Figure 11)
// Every row and point sees the same clips and seeds.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>
#include <sstream>

#include "come/args.hpp"
#include "come/command.hpp"
#include "come/skeleton/atomic_file.hpp"
#include "come/skeleton/line_chart.hpp"
#include "come/skeleton/progress.hpp"
#include "come/threads_option.hpp"
#include "eval/ablation_study.hpp"
#include "eval/generation_study.hpp"
#include "eval/report_json.hpp"
#include "eval/scatter_plot.hpp"
#include "train/stages/stage_config.hpp"

namespace {

using come::cli::UsageError;

std::vector<std::string> splitCsv(const std::string& csv, const std::string& option) {
    std::vector<std::string> out;
    std::stringstream in(csv);
    for (std::string item; std::getline(in, item, ',');)
        if (!item.empty()) out.push_back(item);
    if (out.empty() || out.size() > 64)
        throw UsageError(option + ": 1 to 64 comma-separated values");
    return out;
}

double parseValue(const std::string& text, const std::string& option, double lo, double hi) {
    size_t used = 0;
    double v = 0;
    try {
        v = std::stod(text, &used);
    } catch (const std::exception&) {
        used = 0;
    }
    if (used != text.size() || !(v >= lo && v <= hi))
        throw UsageError(option + ": '" + text + "' is not a number in " + std::to_string(lo) +
                         ".." + std::to_string(hi));
    return v;
}

// The test clips the study judges: all, or a seeded random subset of --clips of them.
std::vector<const come::DatasetItem*> studyClips(const come::MotionDataset& data,
                                                 const come::cli::Args& args) {
    std::vector<const come::DatasetItem*> items;
    for (const auto& item : data.items) items.push_back(&item);
    const int64_t clips = args.integer("clips", 0);
    if (clips < 0) throw UsageError("--clips must be >= 0 (0: all)");
    if (clips > 0 && clips < static_cast<int64_t>(items.size())) {
        std::mt19937_64 rng(static_cast<uint64_t>(args.integer("seed", 0)));
        std::shuffle(items.begin(), items.end(), rng);
        items.resize(static_cast<size_t>(clips));
    }
    return items;
}

come::eval::T2mOptions studyT2mOptions(const come::cli::Args& args) {
    come::eval::T2mOptions o;
    o.repeats = static_cast<int>(args.integer("repeats", 1));
    o.mmCaptions = static_cast<int>(args.integer("mm-captions", 0));
    o.seed = static_cast<uint64_t>(args.integer("seed", 0));
    if (o.repeats < 1 || o.repeats > 1000) throw UsageError("--repeats must be in 1..1000");
    if (o.mmCaptions < 0 || o.mmCaptions > 100000)
        throw UsageError("--mm-captions must be in 0..100000");
    return o;
}

come::eval::ModelSourceOptions generationOptions(const come::cli::Args& args) {
    come::eval::ModelSourceOptions g;
    g.batch = static_cast<int>(args.integer("batch", 32));
    g.cfgScale = static_cast<float>(args.number("cfg", 2.5));
    g.steps = static_cast<int>(args.integer("steps", 10));
    g.sampler = come::parseSamplerChoice(
        args.str("sampler", come::samplerChoiceName(come::kDefaultSampler)));
    if (g.steps < 1 || g.steps > 1000) throw UsageError("--steps must be in 1..1000");
    if (!(g.cfgScale >= 0.0f && g.cfgScale <= 100.0f)) throw UsageError("--cfg must be in 0..100");
    return g;
}

void writeReport(const std::filesystem::path& out, const std::string& stem, const std::string& md,
                 const nlohmann::json& json) {
    std::filesystem::create_directories(out);
    come::writeFileAtomically(out / (stem + ".md"), md);
    come::writeFileAtomically(out / (stem + ".json"), json.dump(2) + "\n");
    std::printf("%swrote %s.md and %s.json\n", md.c_str(), (out / stem).string().c_str(),
                (out / stem).string().c_str());
}

std::string elapsedSince(std::chrono::steady_clock::time_point start) {
    return come::formatDuration(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
}

come::eval::AblationOptions ablationOptions(const come::cli::Args& args) {
    come::eval::AblationOptions o;
    o.data = args.str("data");
    o.out = args.str("out");
    if (auto file = args.optional("config")) {
        o.baseConfig = come::stages::readJsonFile(*file);
        o.configSource = *file;
    }
    o.steps = args.integer("train-steps", -1);
    o.threads = static_cast<int>(args.integer("threads", -1));
    if (o.steps < -1 || o.steps > 100'000'000) throw UsageError("--train-steps must be >= 0");
    return o;
}

std::string budgetLine(const come::eval::AblationOptions& o) {
    return "Base configuration `" + o.configSource + "`" +
           (o.steps >= 0 ? ", " + std::to_string(o.steps) + " training steps per row" : "") +
           "; every row the same budget and seed.";
}

int ablateMocmae(const come::cli::Args& args) {
    const auto options = ablationOptions(args);
    const auto rows =
        come::eval::selectRows(come::eval::mocmaeAblationRows(), args.str("rows", "all"));
    const come::MotionDataset data = come::loadMotionDataset(options.data, "test");
    std::optional<come::eval::TrainedEvaluator> evaluator;
    if (auto dir = args.optional("evaluator")) evaluator = come::eval::TrainedEvaluator::load(*dir);
    std::vector<const come::DatasetItem*> items;
    for (const auto& item : data.items) items.push_back(&item);
    const auto start = std::chrono::steady_clock::now();
    const auto results =
        come::eval::runMocmaeAblation(rows, options, evaluator ? &*evaluator : nullptr, items);
    std::string md = "# MoCMAE ablation (Table 4)\n\n" + budgetLine(options) + " Test split, " +
                     std::to_string(items.size()) +
                     " clips; latent clustering over the clips' content labels. Time " +
                     elapsedSince(start) + ".\n\n" +
                     come::eval::toMarkdown(come::eval::mocmaeAblationTable(results));
    for (const auto& r : results)
        if (r.clustering) {
            const auto png = options.out / r.row.id / "latents.png";
            come::savePng(come::eval::scatterPlot(come::eval::pca2d(r.clustering->latents),
                                                  r.clustering->labels, r.clustering->names,
                                                  r.row.name + " latents (PCA), by content"),
                          png);
            md += "\n![" + r.row.name + "](" + r.row.id + "/latents.png)\n";
        }
    writeReport(options.out, "table4_mocmae", md, come::eval::mocmaeAblationJson(results));
    return 0;
}

int ablateCcdit(const come::cli::Args& args) {
    const auto options = ablationOptions(args);
    const auto rows =
        come::eval::selectRows(come::eval::ccditAblationRows(), args.str("rows", "all"));
    const come::MotionDataset data = come::loadMotionDataset(options.data, "test");
    come::eval::TrainedEvaluator evaluator =
        come::eval::TrainedEvaluator::load(args.str("evaluator"));
    come::eval::T2mProtocol protocol(evaluator, studyClips(data, args), studyT2mOptions(args));
    const auto gen = generationOptions(args);
    const auto start = std::chrono::steady_clock::now();
    const come::eval::T2mRow gt = protocol.groundTruth("Real motion");
    const auto results = come::eval::runCcditAblation(rows, options, args.str("mocmae"),
                                                      args.str("text"), protocol, gen);
    std::vector<come::eval::CcditAblationResult> table = {{{"gt", "Real motion", {}}, gt, 0.0}};
    table.insert(table.end(), results.begin(), results.end());
    const std::string md =
        "# ccDIT ablation (Table 5)\n\n" + budgetLine(options) + " T2M protocol on " +
        std::to_string(protocol.clips()) + " test clips, " + args.str("repeats", "1") +
        " repeat(s), mean ± 95% CI; sampler " + come::samplerChoiceName(gen.sampler) + ", " +
        std::to_string(gen.steps) + " steps, CFG " + come::eval::formatNumber(gen.cfgScale, 1) +
        " (the w/o CFG row samples without guidance). Time " + elapsedSince(start) + ".\n\n" +
        come::eval::toMarkdown(come::eval::ccditAblationTable(table));
    writeReport(options.out, "table5_ccdit", md, come::eval::ccditAblationJson(table));
    return 0;
}

// The sampler study (byCfg false) or the CFG sweep (true).
int ablateSampling(const come::cli::Args& args, bool byCfg) {
    const std::filesystem::path out = args.str("out");
    const come::MotionDataset data = come::loadMotionDataset(args.str("data"), "test");
    come::eval::TrainedEvaluator evaluator =
        come::eval::TrainedEvaluator::load(args.str("evaluator"));
    const come::LoadedModel model = come::loadModelDirectory(args.str("model"));
    come::eval::StudyOptions options;
    options.generation = generationOptions(args);
    const come::eval::T2mOptions t2m = studyT2mOptions(args);
    come::eval::T2mProtocol protocol(evaluator, studyClips(data, args), t2m);
    options.latencyRuns = static_cast<int>(args.integer("latency-runs", byCfg ? 0 : 3));
    if (options.latencyRuns < 0 || options.latencyRuns > 100)
        throw UsageError("--latency-runs must be in 0..100");

    std::vector<come::eval::StudyPoint> points;
    if (byCfg) {
        for (const auto& v : splitCsv(args.str("cfg-list", "1,2,3,4,5,6,7"), "--cfg-list"))
            points.push_back({options.generation.sampler, options.generation.steps,
                              static_cast<float>(parseValue(v, "--cfg-list", 0, 100))});
    } else {
        for (const auto& s :
             splitCsv(args.str("samplers", "ddpm,ddim,dpmpp-ode,dpmpp-sde"), "--samplers"))
            for (const auto& n : splitCsv(args.str("steps-list", "5,10,20,30"), "--steps-list"))
                points.push_back({come::parseSamplerChoice(s),
                                  static_cast<int>(parseValue(n, "--steps-list", 1, 1000)),
                                  options.generation.cfgScale});
    }
    const auto start = std::chrono::steady_clock::now();
    const come::eval::T2mRow gt = protocol.groundTruth("Real motion");
    come::ProgressBar bar(byCfg ? "cfg sweep" : "sampler study",
                          static_cast<int64_t>(points.size()));
    const auto results = come::eval::runGenerationStudy(
        model, protocol, points, options,
        [&](size_t done, size_t) { bar.update(static_cast<int64_t>(done)); });
    bar.finish();

    const std::string stem = byCfg ? "cfg_sweep" : "sampler_study";
    std::string md =
        byCfg ? "# CFG sweep (Figure 11)\n\n" : "# Sampler study (Figure 10, Table 20)\n\n";
    md += "Model `" + args.str("model") + "`; T2M protocol on " + std::to_string(protocol.clips()) +
          " test clips, " + std::to_string(t2m.repeats) +
          " repeat(s), the same clips and seeds for every point; real motion: FID " +
          come::eval::formatMeanCi(gt.fid) + ", R-precision top-3 " +
          come::eval::formatMeanCi(gt.top3) + ". Seconds per clip: generation in batches of " +
          std::to_string(options.generation.batch) +
          (options.latencyRuns > 0 ? "; latency: one 196-frame clip alone (median of " +
                                         std::to_string(options.latencyRuns) + ")"
                                   : std::string("; latency not measured")) +
          ". Threads " + std::to_string(torch::get_num_threads()) + ". Time " +
          elapsedSince(start) + ".\n\n";
    md += come::eval::toMarkdown(come::eval::studyTable(results));
    nlohmann::json json = {{"study", stem}, {"ground_truth", come::eval::t2mRowJson(gt)}};
    for (const auto& r : results) {
        nlohmann::json j = come::eval::t2mRowJson(r.row);
        j["sampler"] = come::samplerChoiceName(r.point.sampler);
        j["steps"] = r.point.steps;
        j["cfg"] = r.point.cfgScale;
        j["seconds_per_clip"] = r.secondsPerClip;
        j["latency_s"] = r.latencySeconds;
        json["points"].push_back(std::move(j));
    }
    for (const std::string metric : {"fid", "top3"}) {
        come::ChartOptions chart;
        chart.title = std::string(byCfg ? "CFG scale" : "sampler and steps") + " vs " +
                      (metric == "fid" ? "FID" : "R-precision top-3");
        chart.xLabel = byCfg ? "CFG scale" : "sampling steps";
        chart.yLabel = metric == "fid" ? "FID" : "R-precision top-3";
        const std::string png = stem + "_" + metric + ".png";
        std::filesystem::create_directories(out);
        come::savePng(come::lineChart(come::eval::studySeries(results, byCfg, metric), chart),
                      out / png);
        md += "\n![" + chart.title + "](" + png + ")\n";
    }
    writeReport(out, stem, md, json);
    return 0;
}

int runAblate(const std::vector<std::string>& argv) {
    const come::cli::Args args(
        argv, {"data",        "out",        "config",   "rows",        "train-steps", "threads",
               "evaluator",   "mocmae",     "text",     "model",       "clips",       "repeats",
               "mm-captions", "seed",       "batch",    "cfg",         "steps",       "sampler",
               "samplers",    "steps-list", "cfg-list", "latency-runs"},
        {});
    if (args.positional().size() != 1)
        throw UsageError("expected one study: mocmae, ccdit, sampler or cfg");
    come::cli::applyThreadsOption(args);
    const std::string study = args.positional()[0];
    if (study == "mocmae") return ablateMocmae(args);
    if (study == "ccdit") return ablateCcdit(args);
    if (study == "sampler") return ablateSampling(args, false);
    if (study == "cfg") return ablateSampling(args, true);
    throw UsageError("unknown study '" + study + "' (mocmae, ccdit, sampler, cfg)");
}

}  // namespace

COME_COMMAND("ablate",
             "mocmae --data DATASET --out DIR [--config BASE.json] [--rows all] [--train-steps N] "
             "[--evaluator DIR] | ccdit --data DATASET --mocmae RUN --text RUN --evaluator DIR "
             "--out DIR [--config BASE.json] [--rows all] [--train-steps N] | sampler|cfg --model "
             "DIR --data DATASET --evaluator DIR --out DIR [--samplers ddpm,ddim,dpmpp-ode,"
             "dpmpp-sde] [--steps-list 5,10,20,30] [--cfg-list 1,2,3,4,5,6,7] [--latency-runs 3]; "
             "all: [--clips N] [--repeats 1] [--mm-captions 0] [--seed 0] [--batch 32] [--cfg 2.5] "
             "[--steps 10] [--sampler dpmpp-ode] [--threads N]",
             "ablation studies: Table 4 (MoCMAE), Table 5 (ccDIT), the sampler study with "
             "inference times (Figure 10, Table 20) and the CFG sweep (Figure 11)",
             runAblate);
