#pragma once
// `come train finetune`: a packaged model adapted to a studio's dataset, as phases that each
// write their own run folder under RUN and hand a model directory to the next:
//   RUN/ccdit       the ccDIT trained further (train/stages/ccdit_finetune.hpp)
//   RUN/decoder     optional: the MoCMAE decoder fine-tuned on the new motions, encoder frozen
//   RUN/controlnet  optional: the model's ControlNet refreshed against the new ccDIT
// then RUN/model, the model to ship (finishFineTunedModel adds the card's section). The
// ControlNet is kept as it is by default: it steers through residuals of a trunk the fine-tune
// barely moves. Every phase checkpoints; with `resume` finished phases are skipped and an
// interrupted one continues exactly.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "train/stages/ccdit_finetune.hpp"
#include "train/stages/controlnet_stage.hpp"
#include "train/stages/decoder_stage.hpp"

namespace come::stages {

enum class ControlNetPolicy { Keep, Refresh, Drop };
ControlNetPolicy parseControlNetPolicy(const std::string& name);  // keep | refresh | drop
std::string controlNetPolicyName(ControlNetPolicy policy);

struct FinetunePlan {
    std::filesystem::path model, data, out;
    bool resume = false;
    int threads = -1;
    int64_t maxStepsThisRun = -1;  // per invocation, over all phases
    CcditFinetuneConfig ccdit = CcditFinetuneConfig::byName("embedded");
    std::optional<DecoderStageConfig> decoder;  // absent: the model's decoder kept
    ControlNetPolicy controlnet = ControlNetPolicy::Keep;
    ControlNetStageConfig controlnetConfig = ControlNetStageConfig::byName("embedded");
};

struct FinetunePhase {
    std::string name;  // "ccdit", "decoder", "controlnet"
    std::filesystem::path run;
    bool skipped = false;  // finished by an earlier invocation
    StageResult result;    // of this invocation (steps from the run's log when skipped)
};

struct FinetuneOutcome {
    std::vector<FinetunePhase> phases;
    bool stoppedEarly = false;
    std::filesystem::path lastModel;  // the model directory the last phase wrote
};

// Checks the plan (the model loads, the dataset has a training split, the policy fits the
// model) before any training starts; errors name the folder or option.
FinetuneOutcome runFinetune(const FinetunePlan& plan);

// RUN/model: the last phase's model, without its ControlNet under ControlNetPolicy::Drop, its
// card the base card followed by `cardSection`.
void finishFineTunedModel(const FinetunePlan& plan, const FinetuneOutcome& outcome,
                          const std::string& cardSection);

}  // namespace come::stages
