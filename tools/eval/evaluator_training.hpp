#pragma once
// Contrastive training of the evaluator on a dataset's training split (never the test split),
// through the generic train::Trainer (AdamW, cosine schedule, checkpoints, exact resume, log,
// progress with ETA). Each step draws clips, a HumanML3D training crop of each and one of its
// captions at random; symmetric InfoNCE matches them within the batch.
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "come/skeleton/dataset.hpp"
#include "eval/evaluator.hpp"
#include "train/class_balance.hpp"
#include "train/train_config.hpp"

namespace come::eval {

// The evaluator's own quality on ground truth: motions against their first caption.
struct EvaluatorQuality {
    double top1 = 0, top2 = 0, top3 = 0, mmDist = 0;
    int64_t clips = 0;
    nlohmann::json toJson() const;
};
// Deterministic: every item's centred evaluation window and its first caption, in dataset
// order, R-precision in batches of 32. Needs at least 32 items with captions.
EvaluatorQuality evaluatorQuality(TrainedEvaluator& evaluator,
                                  const std::vector<const DatasetItem*>& items);

struct EvaluatorTrainingOptions {
    train::TrainConfig train;  // steps, batch, lr, ...
    EvaluatorConfig model;     // vocabulary sizes are filled in from the data
    train::BalanceConfig balance;  // class-balanced sampling of the clips (off by default)
    bool resume = false;
};

struct EvaluatorTrainingResult {
    EvaluatorQuality validation;  // on the validation items (empty when none were given)
    int64_t steps = 0;
    double seconds = 0;
};

// Trains on `trainItems` (with features and captions), checkpoints under runDir, and writes the
// finished evaluator (EMA weights) to outDir. `validationItems` may be empty.
EvaluatorTrainingResult trainEvaluator(const std::vector<const DatasetItem*>& trainItems,
                                       const std::vector<const DatasetItem*>& validationItems,
                                       const EvaluatorTrainingOptions& options,
                                       const std::filesystem::path& runDir,
                                       const std::filesystem::path& outDir,
                                       const nlohmann::json& provenance);

}  // namespace come::eval
