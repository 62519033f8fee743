#include "train/stages/lcm_stage.hpp"

#include <cstdio>
#include <stdexcept>

#include "come/skeleton/atomic_file.hpp"
#include "model/student.hpp"
#include "tensor/module_state.hpp"
#include "tensor/row_quantization.hpp"
#include "text/caching_text_encoder.hpp"
#include "train/rng_state.hpp"
#include "train/stages/model_patch.hpp"
#include "train/stages/stage_config.hpp"

namespace come::stages {

namespace fs = std::filesystem;

namespace {

// Distillation starts at the teacher: a fine-tune's rate, and an EMA horizon
// (1 / (1 - decay) = 100 steps) that fits a run of a thousand.
train::TrainConfig lcmTrainDefaults(const std::string& base) {
    train::TrainConfig t;
    t.lr = 5e-5;
    t.warmupSteps = 50;
    t.batchSize = 64;
    t.steps = 4000;
    t.emaDecay = 0.99;
    t.valEvery = 250;
    t.checkpointEvery = 100;
    if (base == "embedded") {
        t.batchSize = 32;
        t.steps = 1000;
        t.valEvery = 100;
        t.checkpointEvery = 25;
    } else if (base == "tiny") {
        t.batchSize = 4;
        t.warmupSteps = 2;
        t.steps = 6;
        t.emaDecay = 0.5;
        t.valEvery = 3;
        t.checkpointEvery = 3;
        t.logEvery = 1;
    }
    return t;
}

std::string oneDecimal(double v) {
    char text[32];
    std::snprintf(text, sizeof text, "%.1f", v);
    return text;
}

void writeModelWithStudent(const fs::path& modelDir, const fs::path& run,
                           const LcmStageConfig& config, const fs::path& outDir) {
    ModelManifest manifest = readModelManifest(modelDir);
    model::Ccdit student(model::studentConfig(manifest.config.ccdit));
    loadModuleState(*student, loadRunWeights(run), runWeightsPath(run).string());
    const StudentSpec& spec = config.student;
    manifest.student = spec;
    // The card gains a section on the student (a card written by hand may replace it).
    std::string card;
    if (fs::exists(modelDir / "MODEL_CARD.md"))
        card = readFileLimited(modelDir / "MODEL_CARD.md", size_t{4} << 20);
    card +=
        "\n## Distilled student\n\nA few-step student of the ccDIT (`lcm.safetensors`, sampler "
        "`lcm`, " +
        std::to_string(spec.defaultSteps) + " steps by default, at most " +
        std::to_string(spec.gridPoints(manifest.schedule.numTrainTimesteps)) +
        ") distilled with `come train lcm`: " + std::to_string(config.train.steps) + " steps of " +
        std::to_string(config.train.batchSize) + " clips, CFG scales " +
        oneDecimal(spec.guidanceMin) + " to " + oneDecimal(spec.guidanceMax) +
        " (others are extrapolated), stored " + config.storage +
        ". `come eval --sampler lcm --steps 2` measures it against the default sampler.\n";
    writePatchedModel(modelDir, outDir, {kStudentWeights, "model.json", "MODEL_CARD.md"},
                      [&](const fs::path& tmp) {
                          writeFileAtomically(tmp / "MODEL_CARD.md", card);
                          const NamedTensors weights = moduleState(*student);
                          const std::map<std::string, std::string> meta{{"format", "come-model"}};
                          if (config.storage == "int8")
                              saveTensors(tmp / kStudentWeights, quantizeRows(weights), meta);
                          else
                              saveTensors(tmp / kStudentWeights, weights, meta, true);
                          writeFileAtomically(tmp / "model.json",
                                              manifestToJson(manifest).dump(2) + "\n");
                      });
}

}  // namespace

nlohmann::json LcmStageConfig::toJson() const {
    return {{"stage", "lcm"},
            {"base", base},
            {"train", train.toJson()},
            {"consistency_interval", student.consistencyInterval},
            {"guidance_range", {student.guidanceMin, student.guidanceMax}},
            {"default_steps", student.defaultSteps},
            {"storage", storage}};
}

LcmStageConfig LcmStageConfig::byName(const std::string& name) {
    (void)model::modelConfigByName(name);  // rejects unknown bases with the list of names
    LcmStageConfig c;
    c.base = name;
    c.train = lcmTrainDefaults(name);
    return c;
}

LcmStageConfig LcmStageConfig::fromJson(const nlohmann::json& json, const std::string& source) {
    requireKnownKeys(json,
                     {"stage", "base", "train", "consistency_interval", "guidance_range",
                      "default_steps", "storage"},
                     source);
    LcmStageConfig c = byName(stageBase(json, "lcm", source));
    c.train = mergedTrainConfig(c.train, json, source);
    try {
        c.student.consistencyInterval =
            json.value("consistency_interval", c.student.consistencyInterval);
        if (json.contains("guidance_range")) {
            const auto range = json.at("guidance_range").get<std::vector<double>>();
            if (range.size() != 2)
                throw std::runtime_error(source + ": guidance_range must be [min, max]");
            c.student.guidanceMin = range[0];
            c.student.guidanceMax = range[1];
        }
        c.student.defaultSteps = json.value("default_steps", c.student.defaultSteps);
        c.storage = json.value("storage", c.storage);
    } catch (const nlohmann::json::exception& e) {
        throw std::runtime_error(source + ": " + e.what());
    }
    if (!(c.student.guidanceMin >= 0.0 && c.student.guidanceMin <= c.student.guidanceMax &&
          c.student.guidanceMax <= 100.0))
        throw std::runtime_error(source + ": guidance_range must be [min, max] within [0, 100]");
    if (c.storage != "int8" && c.storage != "half")
        throw std::runtime_error(source + ": storage must be \"int8\" or \"half\"");
    if (c.student.defaultSteps < 1)
        throw std::runtime_error(source + ": default_steps must be >= 1");
    return c;
}

StageResult distillStudent(const LcmStageConfig& configIn, const fs::path& modelDir,
                           const StageOptions& options) {
    LcmStageConfig config = configIn;
    applyOverrides(config.train, options);
    const LoadedModel teacher = loadModelDirectory(modelDir);
    if (teacher.student)
        throw std::runtime_error(modelDir.string() + ": this model already has a student");
    const int64_t gridPoints =
        config.student.gridPoints(teacher.manifest.schedule.numTrainTimesteps);
    if (config.student.defaultSteps > gridPoints)
        throw std::runtime_error("default_steps " + std::to_string(config.student.defaultSteps) +
                                 " exceeds the consistency grid's " + std::to_string(gridPoints) +
                                 " points");
    const MotionClips data = loadMotionClips(options.data, "train", &teacher.featureStats);
    std::optional<MotionClips> val;
    if (hasSplit(options.data, "val"))
        val = loadMotionClips(options.data, "val", &teacher.featureStats);
    const auto text = std::make_shared<text::CachingTextEncoder>(teacher.textEncoder);
    ConsistencyDistillation objective(teacher, text, config.student);
    for (auto& p : teacher.ccdit->parameters()) p.set_requires_grad(false);

    train::seedEverything(config.train.seed);
    model::Ccdit student = model::makeStudent(teacher.ccdit);
    train::Trainer trainer(config.train, *student, options.out);
    nlohmann::json stage = config.toJson();
    stage["model_dir"] = fs::absolute(modelDir).string();
    stage["model"] = model::toJson(student->config());
    trainer.setStageConfig(stage);
    trainer.setDatasetSize(data.size());
    const int maxFrames = objective.maxFrames(), multiple = objective.frameMultiple();
    trainer.onStep([&](train::StepContext& ctx) {
        const MotionBatch b = trainingBatch(data, ctx.indices, ctx.seed, ctx.step, ctx.shardBegin,
                                            maxFrames, multiple);
        const auto loss = objective.loss(
            *student, b, [&](int64_t i) { return ctx.sampleGenerator(i); }, ctx.device);
        return train::Losses{{"loss", loss}};
    });
    const MotionClips& valData = val ? *val : data;
    trainer.onValidate([&](const train::ValContext& ctx) {
        return objective.heldOut(*student, valData, 128, 977, ctx.device);
    });

    StageResult result;
    result.clips = data.size();
    result.run = trainer.run({options.resume, options.maxStepsThisRun});
    if (!result.run.stoppedEarly && trainer.distributed().isMain()) {
        saveTensors(runWeightsPath(options.out), trainer.modelTensors(true),
                    {{"stage", "lcm"}, {"steps", std::to_string(result.run.endStep)}});
        writeModelWithStudent(modelDir, options.out, config, options.out / "model");
    }
    return result;
}

}  // namespace come::stages
