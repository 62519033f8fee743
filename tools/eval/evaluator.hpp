#pragma once
// A trained evaluator as a directory, and embedding of real motions and captions with it.
//
//   DIR/evaluator.json         {"format": "come-evaluator", "version": 1, "config": {...},
//                               "training": {...}}  (training: data, steps, own quality)
//   DIR/evaluator.safetensors  weights ("text.*", "motion.*")
//   DIR/vocabulary.json        the caption vocabulary
//   DIR/Mean.npy, DIR/Std.npy  the training split's feature statistics (motions are
//                              normalised with these, whatever the generator uses)
#include <torch/torch.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

#include "come/skeleton/dataset.hpp"
#include "come/skeleton/normalization.hpp"
#include "eval/caption_vocabulary.hpp"
#include "eval/evaluator_model.hpp"

namespace come::eval {

class TrainedEvaluator {
  public:
    TrainedEvaluator(EvaluatorConfig config, CaptionVocabulary vocabulary,
                     NormalizationStats stats);

    Evaluator& model() { return model_; }
    const CaptionVocabulary& vocabulary() const { return vocabulary_; }
    const NormalizationStats& stats() const { return stats_; }

    // Padded batches (for training and embedding). Motions are real features; they are
    // normalised here and cut to a multiple of kEvaluatorUnit frames.
    MotionBatch motionBatch(const std::vector<const FeatureClip*>& clips) const;
    CaptionBatch captionBatch(const std::vector<const DatasetText*>& texts) const;

    // Embeddings (N, embedDim) float64 without gradients, in batches of `batch`.
    torch::Tensor embedMotions(const std::vector<const FeatureClip*>& clips, int64_t batch = 64);
    torch::Tensor embedTexts(const std::vector<const DatasetText*>& texts, int64_t batch = 256);

    void save(const std::filesystem::path& dir, const nlohmann::json& training) const;
    static TrainedEvaluator load(const std::filesystem::path& dir);
    const nlohmann::json& training() const { return training_; }

  private:
    EvaluatorConfig config_;
    CaptionVocabulary vocabulary_;
    NormalizationStats stats_;
    Evaluator model_{nullptr};
    nlohmann::json training_ = nlohmann::json::object();
};

}  // namespace come::eval
