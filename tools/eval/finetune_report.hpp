#pragma once
// The held-out report of `come train finetune`: the base model and its fine-tune side by side
// on the dataset's held-out split (test, else val).
//   - the ccDIT's diffusion loss with fixed draws: needs no evaluator, always measured
//   - with an evaluator, the T2M protocol (R-precision, FID, MM-Dist, Diversity) for real
//     motion, the base model and the fine-tune, when the evaluator knows the held-out captions'
//     words (an evaluator trained on other captions scores unknown words as <unk>: the report
//     then says so and how to train one on the combined data) and the split has the 32 clips
//     R-precision batches need.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "eval/evaluator.hpp"
#include "eval/model_source.hpp"
#include "runtime/model_directory.hpp"

namespace come::eval {

struct FinetuneReportOptions {
    int repeats = 5;
    uint64_t seed = 0;
    ModelSourceOptions generation;
    double minimumKnownWords = 0.9;  // of the held-out caption words, for the T2M rows
};

struct FinetuneReport {
    std::string split;     // "test" or "val"; empty when the dataset holds neither
    std::string markdown;  // a section for the report file and the model card
    nlohmann::json json;
};

// "test" when the dataset has that split, else "val", else "".
std::string heldOutSplit(const std::filesystem::path& data);

// `evaluator` may be null. `onGenerated(n)` hears each batch of generated motions.
FinetuneReport finetuneReport(const LoadedModel& base, const LoadedModel& tuned,
                              const std::filesystem::path& data, TrainedEvaluator* evaluator,
                              const FinetuneReportOptions& options,
                              const std::function<void(int64_t)>& onGenerated = {});

// The share of the words of `texts` that `vocabulary` knows.
double knownWordShare(const CaptionVocabulary& vocabulary,
                      const std::vector<const DatasetText*>& texts);

}  // namespace come::eval
