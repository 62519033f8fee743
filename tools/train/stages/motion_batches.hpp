#pragma once
// The training data of every stage: a HumanML3D-layout dataset split, normalised by the
// dataset's Mean/Std, cut into batches with HumanML3D's crop rule (random 40..maxFrames windows
// in multiples of 4 for training, the centred window for validation), padded to the longest clip
// with a frame mask. A training crop and caption depend only on (seed, step, batch position),
// so resumed and data-parallel runs draw the same ones.
#include <torch/torch.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "come/skeleton/dataset.hpp"
#include "come/skeleton/normalization.hpp"
#include "train/class_balance.hpp"

namespace come::stages {

struct MotionClips {
    std::vector<FeatureClip> clips;                  // normalised features
    std::vector<std::vector<std::string>> captions;  // per clip (may be empty)
    std::vector<std::string> names;
    std::vector<std::string> contents, styles;  // per clip, from labels.tsv ("" without one)
    NormalizationStats stats;
    int64_t size() const { return static_cast<int64_t>(clips.size()); }
};

// Loads DIR/SPLIT.txt with DIR/Mean.npy and Std.npy (required). Throws when the split is empty.
// With `normaliseWith` (a packaged model's statistics), the clips are normalised as that model
// was trained instead of by the dataset's own Mean/Std, and `stats` holds the model's: a stage
// extending a model can then learn from any dataset (the features are stored unnormalised).
MotionClips loadMotionClips(const std::filesystem::path& dir, const std::string& split,
                            const NormalizationStats* normaliseWith = nullptr);
// Whether DIR/SPLIT.txt exists.
bool hasSplit(const std::filesystem::path& dir, const std::string& split);

struct MotionBatch {
    torch::Tensor x;          // (B, T, 263) normalised, zero on padding
    torch::Tensor frameMask;  // (B, T) bool
    std::vector<int> lengths;
    std::vector<std::string> captions;  // one chosen caption per clip ("" when it has none)
    std::vector<int64_t> clipIndices;
};

// Training batch: per clip a random window (trainingWindow) and caption, drawn from a generator
// seeded by (seed, step, position). `frameMultiple` is the MoCMAE's temporal factor.
MotionBatch trainingBatch(const MotionClips& data, const std::vector<int64_t>& indices,
                          uint64_t seed, int64_t step, int64_t shardBegin, int maxFrames,
                          int frameMultiple);
// Deterministic batch: centred windows (evaluationWindow) and the first caption.
MotionBatch evaluationBatch(const MotionClips& data, const std::vector<int64_t>& indices,
                            int maxFrames, int frameMultiple);

// The clips' sampling weights under `balance` (empty when it is off), after printing how it
// shifts the draws; errors name `dataDir`.
std::vector<double> sampleWeightsFor(const train::BalanceConfig& balance, const MotionClips& data,
                                     const std::filesystem::path& dataDir);

// Distinct captions, most frequent first (ties alphabetically), at most `count`.
std::vector<std::string> frequentCaptions(const MotionClips& data, size_t count);

}  // namespace come::stages
