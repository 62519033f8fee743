#pragma once
// Motion-autoencoder quality (the paper's Table 2 and Table 7): each test clip (centred
// evaluation window, cut to the latent rate) is encoded and decoded by the model's MoCMAE;
// reconstruction FID in evaluator space against the originals, MPJPE (mm) of the recovered
// joints, and the clips' pooled latents (mean over valid latent tokens) for clustering.
#include <torch/torch.h>

#include <string>
#include <vector>

#include "come/skeleton/dataset.hpp"
#include "eval/evaluator.hpp"
#include "runtime/model_directory.hpp"

namespace come::eval {

struct TokenizerQuality {
    double reconstructionFid = 0.0;
    double mpjpeMm = 0.0;
    torch::Tensor pooledLatents;            // (N, C) float64, one row per used clip
    std::vector<const DatasetItem*> clips;  // the clips used, in row order
};

// `evaluator` may be null (then reconstructionFid is NaN).
TokenizerQuality measureTokenizer(const LoadedModel& model, TrainedEvaluator* evaluator,
                                  const std::vector<const DatasetItem*>& items, int batch = 32);

// Pooled MoCMAE latents of real clips (centred evaluation windows), (N, C) float64.
torch::Tensor pooledLatents(const LoadedModel& model, const std::vector<const FeatureClip*>& clips,
                            int batch = 32);

}  // namespace come::eval
