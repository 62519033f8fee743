#include "train/stages/finetune_pipeline.hpp"

#include <cstdio>
#include <stdexcept>

#include "come/skeleton/atomic_file.hpp"
#include "train/stages/model_patch.hpp"
#include "train/stages/stage_config.hpp"
#include "train/training_log.hpp"

namespace come::stages {

namespace fs = std::filesystem;

namespace {

bool phaseFinished(const fs::path& run) {
    return fs::exists(runWeightsPath(run)) && isModelDirectory(run / "model");
}

// What an earlier invocation's finished phase did, from its log.
StageResult finishedResult(const fs::path& run) {
    StageResult r;
    const fs::path log = run / "log.jsonl";
    if (!fs::exists(log)) return r;
    const auto records = train::readTrainingLog(log);
    if (records.empty()) return r;
    r.run.endStep = records.back().step;
    r.run.seconds = records.back().elapsedSeconds;
    r.run.clipsPerSecond = records.back().clipsPerSecond;
    r.run.lastRecord = records.back();
    return r;
}

}  // namespace

ControlNetPolicy parseControlNetPolicy(const std::string& name) {
    if (name == "keep") return ControlNetPolicy::Keep;
    if (name == "refresh") return ControlNetPolicy::Refresh;
    if (name == "drop") return ControlNetPolicy::Drop;
    throw std::runtime_error("--controlnet: '" + name + "' is not keep, refresh or drop");
}

std::string controlNetPolicyName(ControlNetPolicy policy) {
    switch (policy) {
        case ControlNetPolicy::Keep:
            return "keep";
        case ControlNetPolicy::Refresh:
            return "refresh";
        case ControlNetPolicy::Drop:
            return "drop";
    }
    return "keep";
}

FinetuneOutcome runFinetune(const FinetunePlan& plan) {
    const ModelManifest manifest = readModelManifest(plan.model);
    if (!hasSplit(plan.data, "train"))
        throw std::runtime_error(plan.data.string() +
                                 ": no train.txt (a dataset `come import` writes)");
    if (plan.controlnet == ControlNetPolicy::Refresh && !manifest.hasControlNet)
        throw std::runtime_error(plan.model.string() +
                                 ": has no ControlNet to refresh (--controlnet keep or drop)");
    if (!plan.resume && fs::exists(plan.out) && !fs::is_empty(plan.out))
        throw std::runtime_error(plan.out.string() +
                                 " is not empty: pass --resume to continue it, or choose another "
                                 "output folder");

    FinetuneOutcome outcome;
    fs::path current = plan.model;
    int64_t stepsLeft = plan.maxStepsThisRun;
    // Runs one phase unless an earlier invocation finished it; false when it stopped early.
    auto phase = [&](const std::string& name,
                     const std::function<StageResult(StageOptions)>& train) {
        FinetunePhase p;
        p.name = name;
        p.run = plan.out / name;
        if (plan.resume && phaseFinished(p.run)) {
            p.skipped = true;
            p.result = finishedResult(p.run);
            std::printf("finetune: %s finished earlier (%s)\n", name.c_str(),
                        p.run.string().c_str());
        } else {
            StageOptions o;
            o.data = plan.data;
            o.out = p.run;
            o.resume = plan.resume;
            o.threads = plan.threads;
            o.maxStepsThisRun = stepsLeft;
            std::printf("finetune: %s -> %s\n", name.c_str(), p.run.string().c_str());
            p.result = train(o);
            if (stepsLeft >= 0)
                stepsLeft = std::max<int64_t>(
                    0, stepsLeft - (p.result.run.endStep - p.result.run.startStep));
        }
        outcome.phases.push_back(p);
        if (p.result.run.stoppedEarly) {
            outcome.stoppedEarly = true;
            return false;
        }
        current = p.run / "model";
        return true;
    };

    if (!phase("ccdit", [&](StageOptions o) { return fineTuneCcdit(plan.ccdit, current, o); }))
        return outcome;
    if (plan.decoder &&
        !phase("decoder", [&](StageOptions o) { return trainDecoder(*plan.decoder, current, o); }))
        return outcome;
    if (plan.controlnet == ControlNetPolicy::Refresh) {
        ControlNetStageConfig c = plan.controlnetConfig;
        c.init = "model";
        if (!phase("controlnet", [&](StageOptions o) { return trainControlNet(c, current, o); }))
            return outcome;
    }
    outcome.lastModel = current;
    return outcome;
}

void finishFineTunedModel(const FinetunePlan& plan, const FinetuneOutcome& outcome,
                          const std::string& cardSection) {
    if (outcome.stoppedEarly || outcome.lastModel.empty())
        throw std::logic_error("finishFineTunedModel: the fine-tune has not finished");
    const fs::path from = outcome.lastModel;
    ModelManifest manifest = readModelManifest(from);
    const bool drop = plan.controlnet == ControlNetPolicy::Drop && manifest.hasControlNet;
    manifest.hasControlNet = manifest.hasControlNet && !drop;
    std::string card;
    if (fs::exists(from / "MODEL_CARD.md"))
        card = readFileLimited(from / "MODEL_CARD.md", 16 << 20);
    if (!card.empty() && card.back() != '\n') card += '\n';
    card += "\n" + cardSection;
    std::set<std::string> replaced = {"MODEL_CARD.md", "model.json"};
    if (drop) replaced.insert("controlnet.safetensors");
    writePatchedModel(from, plan.out / "model", replaced, [&](const fs::path& tmp) {
        writeFileAtomically(tmp / "MODEL_CARD.md", card);
        writeFileAtomically(tmp / "model.json", manifestToJson(manifest).dump(2) + "\n");
    });
}

}  // namespace come::stages
