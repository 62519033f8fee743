#pragma once
// Motion-autoencoder quality (the paper's Table 2 and Table 7): each test clip (centred
// evaluation window, cut to the latent rate) is encoded and decoded by the model's MoCMAE;
// reconstruction FID in evaluator space against the originals, MPJPE (mm) of the recovered
// joints (root-aligned and global), and the clips' pooled latents (mean over valid latent tokens) for clustering.
#include <torch/torch.h>

#include <optional>
#include <string>
#include <vector>

#include "come/skeleton/dataset.hpp"
#include "eval/evaluator.hpp"
#include "runtime/model_directory.hpp"

namespace come::eval {

struct TokenizerQuality {
    double reconstructionFid = 0.0;
    double mpjpeMm = 0.0;        // root-aligned (the paper's protocol)
    double globalMpjpeMm = 0.0;  // world positions: adds the root trajectory's drift
    double pelvisErrorMm = 0.0;  // the pelvis alone, world positions: the root path's drift
    torch::Tensor pooledLatents;            // (N, C) float64, one row per used clip
    std::vector<const DatasetItem*> clips;  // the clips used, in row order
};

// Table 7 over the clips' content labels (DatasetItem::content; unlabelled clips left out).
struct ContentClustering {
    double silhouette = 0.0, calinskiHarabasz = 0.0, daviesBouldin = 0.0, knn5 = 0.0;
    torch::Tensor latents;           // (M, C) the labelled clips' pooled latents
    std::vector<int64_t> labels;     // M indices into names
    std::vector<std::string> names;  // content labels in order of first appearance
};
// Absent when fewer than two labels or too few labelled clips make the scores meaningless.
std::optional<ContentClustering> clusterByContent(const TokenizerQuality& quality);

// `evaluator` may be null (then reconstructionFid is NaN).
TokenizerQuality measureTokenizer(const LoadedModel& model, TrainedEvaluator* evaluator,
                                  const std::vector<const DatasetItem*>& items, int batch = 32);

// Pooled MoCMAE latents of real clips (centred evaluation windows), (N, C) float64.
torch::Tensor pooledLatents(const LoadedModel& model, const std::vector<const FeatureClip*>& clips,
                            int batch = 32);

}  // namespace come::eval
