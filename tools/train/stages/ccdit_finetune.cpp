#include "train/stages/ccdit_finetune.hpp"

#include <algorithm>
#include <cctype>
#include <map>
#include <set>
#include <stdexcept>

#include "come/skeleton/atomic_file.hpp"
#include "model/ccdit.hpp"
#include "tensor/module_state.hpp"
#include "text/caching_text_encoder.hpp"
#include "train/stages/ccdit_objective.hpp"
#include "train/stages/model_patch.hpp"
#include "train/stages/stage_config.hpp"

namespace come::stages {

namespace fs = std::filesystem;

namespace {

// A fine-tune starts at a trained minimum: a lower rate than training from scratch, a short
// warm-up, and an EMA whose horizon (1 / (1 - decay) = 200 steps) fits a run of a thousand.
train::TrainConfig finetuneTrainDefaults(const std::string& base) {
    train::TrainConfig t;
    t.lr = 5e-5;
    t.warmupSteps = 50;
    t.batchSize = 64;
    t.steps = 5000;
    t.emaDecay = 0.995;
    t.valEvery = 500;
    t.checkpointEvery = 250;
    if (base == "embedded") {
        t.batchSize = 32;
        t.lr = 1e-4;
        t.steps = 1000;
        t.valEvery = 100;
        t.checkpointEvery = 100;
    } else if (base == "tiny") {
        t.batchSize = 8;
        t.lr = 2e-3;
        t.warmupSteps = 10;
        t.steps = 150;
        t.emaDecay = 0.9;
        t.valEvery = 50;
        t.checkpointEvery = 50;
        t.logEvery = 10;
    }
    return t;
}

// Lowercased runs of letters, digits and apostrophes: what a reader counts as words.
int64_t countWords(const std::string& caption) {
    int64_t words = 0;
    bool inWord = false;
    for (unsigned char c : caption) {
        const bool part = std::isalnum(c) || c == '\'';
        if (part && !inWord) ++words;
        inWord = part;
    }
    return words;
}

// RUN/model: `modelDir` with the run's ccDIT, the dataset's examples and the merged captions.
void writeFineTunedModel(const LoadedModel& base, const fs::path& run, const MotionClips& data,
                         const fs::path& outDir) {
    ModelManifest manifest = readModelManifest(base.dir);
    model::Ccdit tuned(manifest.config.ccdit);
    loadModuleState(*tuned, loadRunWeights(run), runWeightsPath(run).string());
    manifest.examplePrompts = frequentCaptions(data, 8);
    // A distilled student learned the old ccDIT: it does not travel with the new one (distil
    // again with `come train lcm`).
    manifest.student.reset();
    std::vector<std::string> captions;
    std::set<std::string> seen;
    if (base.captionIndex)
        for (const auto& c : base.captionIndex->captions())
            if (seen.insert(c).second) captions.push_back(c);
    for (const auto& c : frequentCaptions(data, data.size() * 64))
        if (seen.insert(c).second) captions.push_back(c);
    const float familiar = base.captionIndex ? base.captionIndex->familiarSimilarity()
                                             : defaultFamiliarSimilarity(manifest.textEncoder.kind);
    const auto index = CaptionIndex::build(*base.textEncoder, std::move(captions), familiar);
    const bool half = storedAsHalf(base.dir / "ccdit.safetensors");
    writePatchedModel(base.dir, outDir,
                      {"ccdit.safetensors", "model.json", "training_captions.json",
                       "training_captions.safetensors", kStudentWeights},
                      [&](const fs::path& tmp) {
                          saveTensors(tmp / "ccdit.safetensors", moduleState(*tuned),
                                      {{"format", "come-model"}}, half);
                          writeFileAtomically(tmp / "model.json",
                                              manifestToJson(manifest).dump(2) + "\n");
                          index->save(tmp);
                      });
}

}  // namespace

nlohmann::json CcditFinetuneConfig::toJson() const {
    return {{"stage", "finetune"},
            {"base", base},
            {"train", train.toJson()},
            {"balance", balance.toJson()}};
}

CcditFinetuneConfig CcditFinetuneConfig::byName(const std::string& name) {
    (void)model::modelConfigByName(name);  // rejects unknown bases with the list of names
    CcditFinetuneConfig c;
    c.base = name;
    c.train = finetuneTrainDefaults(name);
    return c;
}

CcditFinetuneConfig CcditFinetuneConfig::fromJson(const nlohmann::json& json,
                                                  const std::string& source) {
    requireKnownKeys(json, {"stage", "base", "train", "balance"}, source);
    CcditFinetuneConfig c = byName(stageBase(json, "finetune", source));
    c.train = mergedTrainConfig(c.train, json, source);
    if (json.contains("balance"))
        c.balance = train::BalanceConfig::fromJson(json["balance"], source);
    return c;
}

CaptionCoverage captionCoverage(const text::TextEncoder& encoder, const MotionClips& data) {
    CaptionCoverage out;
    const std::vector<std::string> captions = frequentCaptions(data, data.size() * 64);
    std::map<std::string, int64_t> unknown;
    for (size_t begin = 0; begin < captions.size(); begin += 64) {
        const size_t end = std::min(captions.size(), begin + 64);
        const std::vector<std::string> batch(captions.begin() + begin, captions.begin() + end);
        const text::TextEncoding enc = encoder.encode(batch);
        for (size_t i = 0; i < batch.size(); ++i) {
            out.words += countWords(batch[i]);
            if (i < enc.unknownWords.size())
                for (const auto& w : enc.unknownWords[i]) ++unknown[w], ++out.unknownWords;
        }
    }
    out.captions = static_cast<int64_t>(captions.size());
    out.unknownWords = std::min(out.unknownWords, out.words);
    std::vector<std::pair<std::string, int64_t>> sorted(unknown.begin(), unknown.end());
    std::stable_sort(sorted.begin(), sorted.end(),
                     [](const auto& a, const auto& b) { return a.second > b.second; });
    if (sorted.size() > 10) sorted.resize(10);
    out.mostFrequentUnknown = std::move(sorted);
    return out;
}

StageResult fineTuneCcdit(const CcditFinetuneConfig& configIn, const fs::path& modelDir,
                          const StageOptions& options) {
    CcditFinetuneConfig config = configIn;
    applyOverrides(config.train, options);
    LoadedModel loaded = loadModelDirectory(modelDir);
    const MotionClips data = loadMotionClips(options.data, "train", &loaded.featureStats);
    std::optional<MotionClips> val;
    if (hasSplit(options.data, "val"))
        val = loadMotionClips(options.data, "val", &loaded.featureStats);
    // Frozen and each caption encoded once, as in `come train ccdit`.
    const auto text = std::make_shared<text::CachingTextEncoder>(loaded.textEncoder);
    const model::CcditConfig& cc = loaded.manifest.config.ccdit;
    CcditObjective objective(loaded.mocmae, text, cc, loaded.manifest.latentStats,
                             loaded.manifest.schedule);
    const int maxFrames = objective.maxFrames();
    const int multiple = objective.frameMultiple();

    train::seedEverything(config.train.seed);
    model::Ccdit net = loaded.ccdit;  // starts from the model's weights
    for (auto& p : net->parameters()) p.set_requires_grad(true);
    train::Trainer trainer(config.train, *net, options.out);
    nlohmann::json stage = config.toJson();
    stage["model_dir"] = fs::absolute(modelDir).string();
    stage["model"] = model::toJson(cc);
    trainer.setStageConfig(stage);
    trainer.setDatasetSize(data.size(), sampleWeightsFor(config.balance, data, options.data));
    trainer.onStep([&](train::StepContext& ctx) {
        const MotionBatch b = trainingBatch(data, ctx.indices, ctx.seed, ctx.step, ctx.shardBegin,
                                            maxFrames, multiple);
        torch::Tensor mse;
        const auto loss = objective.loss(
            *net, b, [&](int64_t i) { return ctx.sampleGenerator(i); }, cc.conditionDropProbability,
            ctx.device, &mse);
        return train::Losses{{"loss", loss}, {"mse", mse}};
    });
    const MotionClips& valData = val ? *val : data;
    trainer.onValidate([&](const train::ValContext& ctx) {
        return objective.heldOut(*net, valData, 256, 977, ctx.device);
    });

    StageResult result;
    result.clips = data.size();
    result.run = trainer.run({options.resume, options.maxStepsThisRun});
    if (!result.run.stoppedEarly && trainer.distributed().isMain()) {
        saveTensors(runWeightsPath(options.out), trainer.modelTensors(true),
                    {{"stage", "finetune"}, {"steps", std::to_string(result.run.endStep)}});
        // The base model again: training moved `loaded.ccdit`'s weights in place.
        writeFineTunedModel(loadModelDirectory(modelDir), options.out, data, options.out / "model");
    }
    return result;
}

train::Values heldOutDiffusionLoss(const LoadedModel& model, const MotionClips& data) {
    CcditObjective objective(model.mocmae, model.textEncoder, model.manifest.config.ccdit,
                             model.manifest.latentStats, model.manifest.schedule);
    model::Ccdit net = model.ccdit;  // the same module
    net->eval();
    return objective.heldOut(*net, data, 1024, 977, torch::kCPU);
}

}  // namespace come::stages
