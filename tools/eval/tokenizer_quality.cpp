#include "eval/tokenizer_quality.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

#include "come/skeleton/clip_window.hpp"
#include "come/skeleton/features.hpp"
#include "eval/clustering.hpp"
#include "eval/fid.hpp"
#include "eval/mpjpe.hpp"
#include "tensor/feature_tensors.hpp"

namespace come::eval {
namespace {

struct Encoded {
    torch::Tensor reconstruction;  // (B, T, 263) real features
    torch::Tensor pooled;          // (B, C)
};

// Normalised, padded batch -> encode/decode -> real features; clips must be multiples of the
// latent rate.
Encoded runBatch(const LoadedModel& model, const std::vector<const FeatureClip*>& clips,
                 bool decode) {
    const auto& stats = model.featureStats;
    int maxFrames = 0;
    for (const FeatureClip* c : clips) maxFrames = std::max(maxFrames, c->frames);
    const auto b = static_cast<int64_t>(clips.size());
    torch::Tensor x = torch::zeros({b, maxFrames, kFeatureDim});
    torch::Tensor mask = torch::zeros({b, maxFrames}, torch::kBool);
    auto acc = x.accessor<float, 3>();
    for (int64_t i = 0; i < b; ++i) {
        const FeatureClip& c = *clips[static_cast<size_t>(i)];
        mask[i].narrow(0, 0, c.frames).fill_(true);
        for (int f = 0; f < c.frames; ++f)
            for (int d = 0; d < kFeatureDim; ++d)
                acc[i][f][d] = (c.frame(f)[d] - stats.mean[static_cast<size_t>(d)]) /
                               stats.std[static_cast<size_t>(d)];
    }
    torch::NoGradGuard noGrad;
    model::MoCmae mocmae = model.mocmae;  // a holder copy: forward() is non-const
    const model::MoCmaeEncoding enc = mocmae->encode(x, mask);
    Encoded out;
    const torch::Tensor lm = enc.latentMask.to(torch::kFloat32).unsqueeze(-1);
    out.pooled = ((enc.mean * lm).sum(1) / lm.sum(1).clamp_min(1.0)).to(torch::kFloat64);
    if (decode) {
        torch::Tensor rec = mocmae->decode(enc.mean, enc.latentMask, mask);
        const torch::Tensor mean = torch::tensor(stats.mean);
        const torch::Tensor std = torch::tensor(stats.std);
        out.reconstruction = (rec * std + mean).contiguous();
    }
    return out;
}

std::vector<FeatureClip> windows(const LoadedModel& model,
                                 const std::vector<const FeatureClip*>& clips) {
    const int factor = 1 << model.manifest.config.mocmae.downsampleLayers;
    const int maxFrames = static_cast<int>(model.manifest.config.mocmae.maxFrames);
    std::vector<FeatureClip> out;
    for (const FeatureClip* c : clips) {
        const FrameWindow w = evaluationWindow(c->frames, std::min(kMaxFrames, maxFrames),
                                               std::min(kMinFrames, c->frames));
        const int length = w.length / factor * factor;
        if (length < factor) throw std::invalid_argument("a clip is shorter than the latent rate");
        out.push_back(clipWindow(*c, w.start, length));
    }
    return out;
}

}  // namespace

torch::Tensor pooledLatents(const LoadedModel& model, const std::vector<const FeatureClip*>& clips,
                            int batch) {
    const auto cut = windows(model, clips);
    std::vector<torch::Tensor> parts;
    for (size_t begin = 0; begin < cut.size(); begin += static_cast<size_t>(batch)) {
        std::vector<const FeatureClip*> slice;
        for (size_t i = begin; i < std::min(cut.size(), begin + static_cast<size_t>(batch)); ++i)
            slice.push_back(&cut[i]);
        parts.push_back(runBatch(model, slice, false).pooled);
    }
    if (parts.empty()) throw std::invalid_argument("pooledLatents: no clips");
    return torch::cat(parts, 0);
}

TokenizerQuality measureTokenizer(const LoadedModel& model, TrainedEvaluator* evaluator,
                                  const std::vector<const DatasetItem*>& items, int batch) {
    TokenizerQuality q;
    std::vector<const FeatureClip*> sources;
    for (const DatasetItem* item : items)
        if (item->features.frames >= kEvaluatorUnit) {
            q.clips.push_back(item);
            sources.push_back(&item->features);
        }
    if (q.clips.size() < 2) throw std::invalid_argument("tokenizer quality needs at least 2 clips");
    const auto originals = windows(model, sources);
    std::vector<FeatureClip> recon;
    std::vector<torch::Tensor> pooled;
    MpjpeAccumulator mpjpe;
    for (size_t begin = 0; begin < originals.size(); begin += static_cast<size_t>(batch)) {
        std::vector<const FeatureClip*> slice;
        for (size_t i = begin; i < std::min(originals.size(), begin + static_cast<size_t>(batch));
             ++i)
            slice.push_back(&originals[i]);
        const Encoded e = runBatch(model, slice, true);
        pooled.push_back(e.pooled);
        for (size_t i = 0; i < slice.size(); ++i) {
            const FeatureClip r =
                featureClipOf(e.reconstruction, static_cast<int64_t>(i), slice[i]->frames);
            mpjpe.add(jointsFromFeatures(*slice[i]), jointsFromFeatures(r));
            recon.push_back(std::move(r));
        }
    }
    q.mpjpeMm = mpjpe.rootAlignedMean();
    q.globalMpjpeMm = mpjpe.globalMean();
    q.pelvisErrorMm = mpjpe.pelvisMean();
    q.pooledLatents = torch::cat(pooled, 0);
    q.reconstructionFid = std::numeric_limits<double>::quiet_NaN();
    if (evaluator) {
        std::vector<const FeatureClip*> a, b;
        for (const auto& c : originals) a.push_back(&c);
        for (const auto& c : recon) b.push_back(&c);
        q.reconstructionFid = fid(evaluator->embedMotions(a), evaluator->embedMotions(b));
    }
    return q;
}

std::optional<ContentClustering> clusterByContent(const TokenizerQuality& quality) {
    std::map<std::string, int64_t> ids;
    ContentClustering c;
    std::vector<int64_t> rows;
    for (size_t i = 0; i < quality.clips.size(); ++i) {
        const std::string& content = quality.clips[i]->content;
        if (content.empty()) continue;
        const auto [it, added] = ids.emplace(content, static_cast<int64_t>(c.names.size()));
        if (added) c.names.push_back(content);
        rows.push_back(static_cast<int64_t>(i));
        c.labels.push_back(it->second);
    }
    if (c.names.size() < 2 || rows.size() <= c.names.size() + 5) return std::nullopt;
    c.latents = quality.pooledLatents.index_select(0, torch::tensor(rows, torch::kLong));
    c.silhouette = silhouetteScore(c.latents, c.labels);
    c.calinskiHarabasz = calinskiHarabasz(c.latents, c.labels);
    c.daviesBouldin = daviesBouldin(c.latents, c.labels);
    c.knn5 = knnAccuracy(c.latents, c.labels, 5);
    return c;
}

}  // namespace come::eval
