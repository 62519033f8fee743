#include "train/stages/motion_batches.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <random>
#include <stdexcept>

#include "train/rng_state.hpp"

namespace come::stages {

namespace fs = std::filesystem;

std::vector<double> sampleWeightsFor(const train::BalanceConfig& balance, const MotionClips& data,
                                     const fs::path& dataDir) {
    auto weights =
        train::balancedSampleWeights(balance, data.contents, data.styles, dataDir.string());
    const std::string report = train::balanceReport(balance, data.contents, data.styles, weights);
    if (!report.empty()) std::fprintf(stderr, "%s", report.c_str());
    return weights;
}

bool hasSplit(const fs::path& dir, const std::string& split) {
    return fs::exists(dir / (split + ".txt"));
}

MotionClips loadMotionClips(const fs::path& dir, const std::string& split,
                            const NormalizationStats* normaliseWith) {
    MotionDataset dataset = loadMotionDataset(dir, split);
    if (!dataset.stats)
        throw std::runtime_error(dir.string() + ": Mean.npy and Std.npy are required");
    if (dataset.items.empty())
        throw std::runtime_error((dir / (split + ".txt")).string() + ": no usable clips");
    MotionClips out;
    out.stats = normaliseWith ? *normaliseWith : *dataset.stats;
    for (auto& item : dataset.items) {
        normalize(item.features, out.stats);
        std::vector<std::string> captions;
        for (const auto& t : item.texts)
            if (!t.caption.empty()) captions.push_back(t.caption);
        out.clips.push_back(std::move(item.features));
        out.captions.push_back(std::move(captions));
        out.names.push_back(item.name);
        out.contents.push_back(item.content);
        out.styles.push_back(item.style);
    }
    return out;
}

namespace {

// Rounds a window down to a multiple of the latent rate (the crop rule already uses 4).
FrameWindow fitMultiple(FrameWindow w, int multiple) {
    w.length -= w.length % multiple;
    return w;
}

MotionBatch assemble(const MotionClips& data, const std::vector<int64_t>& indices,
                     const std::vector<FrameWindow>& windows, std::vector<std::string> captions) {
    MotionBatch batch;
    int longest = 0;
    for (const auto& w : windows) longest = std::max(longest, w.length);
    const int64_t b = static_cast<int64_t>(indices.size());
    batch.x = torch::zeros({b, longest, kFeatureDim});
    batch.frameMask = torch::zeros({b, longest}, torch::kBool);
    float* out = batch.x.data_ptr<float>();
    for (int64_t i = 0; i < b; ++i) {
        const FeatureClip& clip = data.clips[static_cast<size_t>(indices[i])];
        const FrameWindow& w = windows[static_cast<size_t>(i)];
        std::memcpy(out + i * longest * kFeatureDim, clip.frame(w.start),
                    sizeof(float) * static_cast<size_t>(w.length) * kFeatureDim);
        batch.frameMask[i].narrow(0, 0, w.length).fill_(true);
        batch.lengths.push_back(w.length);
    }
    batch.captions = std::move(captions);
    batch.clipIndices = indices;
    return batch;
}

void checkIndices(const MotionClips& data, const std::vector<int64_t>& indices) {
    if (indices.empty()) throw std::invalid_argument("empty batch");
    for (int64_t i : indices)
        if (i < 0 || i >= data.size()) throw std::out_of_range("clip index out of range");
}

}  // namespace

MotionBatch trainingBatch(const MotionClips& data, const std::vector<int64_t>& indices,
                          uint64_t seed, int64_t step, int64_t shardBegin, int maxFrames,
                          int frameMultiple) {
    checkIndices(data, indices);
    std::vector<FrameWindow> windows;
    std::vector<std::string> captions;
    for (size_t i = 0; i < indices.size(); ++i) {
        std::mt19937_64 rng(train::mixSeed(seed ^ 0xC0FFEE, static_cast<uint64_t>(step),
                                           static_cast<uint64_t>(shardBegin) + i));
        const size_t c = static_cast<size_t>(indices[i]);
        windows.push_back(fitMultiple(
            trainingWindow(data.clips[c].frames, rng, maxFrames, kMinFrames), frameMultiple));
        const auto& options = data.captions[c];
        captions.push_back(options.empty() ? std::string()
                                           : options[uniformBelow(rng, options.size())]);
    }
    return assemble(data, indices, windows, std::move(captions));
}

MotionBatch evaluationBatch(const MotionClips& data, const std::vector<int64_t>& indices,
                            int maxFrames, int frameMultiple) {
    checkIndices(data, indices);
    std::vector<FrameWindow> windows;
    std::vector<std::string> captions;
    for (int64_t index : indices) {
        const size_t c = static_cast<size_t>(index);
        windows.push_back(fitMultiple(evaluationWindow(data.clips[c].frames, maxFrames, kMinFrames),
                                      frameMultiple));
        captions.push_back(data.captions[c].empty() ? std::string() : data.captions[c].front());
    }
    return assemble(data, indices, windows, std::move(captions));
}

std::vector<std::string> frequentCaptions(const MotionClips& data, size_t count) {
    std::map<std::string, int64_t> counts;
    for (const auto& list : data.captions)
        for (const auto& c : list) ++counts[c];
    std::vector<std::pair<std::string, int64_t>> sorted(counts.begin(), counts.end());
    std::stable_sort(sorted.begin(), sorted.end(),
                     [](const auto& a, const auto& b) { return a.second > b.second; });
    std::vector<std::string> out;
    for (size_t i = 0; i < sorted.size() && i < count; ++i) out.push_back(sorted[i].first);
    return out;
}

}  // namespace come::stages
