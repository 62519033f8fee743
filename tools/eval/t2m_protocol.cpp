#include "eval/t2m_protocol.hpp"

#include <algorithm>
#include <numeric>
#include <random>
#include <stdexcept>

#include "come/skeleton/clip_window.hpp"
#include "eval/diversity.hpp"
#include "eval/fid.hpp"
#include "eval/matching.hpp"
#include "eval/statistics.hpp"

namespace come::eval {
namespace {

std::vector<const FeatureClip*> pointers(const std::vector<FeatureClip>& clips) {
    std::vector<const FeatureClip*> out;
    for (const auto& c : clips) out.push_back(&c);
    return out;
}

uint64_t mixSeed(uint64_t seed, uint64_t a, uint64_t b) {
    std::seed_seq seq{static_cast<uint32_t>(seed), static_cast<uint32_t>(seed >> 32),
                      static_cast<uint32_t>(a), static_cast<uint32_t>(b)};
    std::mt19937_64 rng(seq);
    return rng();
}

// Indices of the metrics in the per-repeat value vectors.
enum Metric { kFid, kTop1, kTop2, kTop3, kMmDist, kDiversity, kNumMetrics };

}  // namespace

T2mProtocol::T2mProtocol(TrainedEvaluator& evaluator, const std::vector<const DatasetItem*>& items,
                         T2mOptions options)
    : evaluator_(evaluator), options_(options) {
    if (options_.repeats < 1 || options_.repeats > 1000)
        throw std::invalid_argument("repeats must be in 1..1000");
    if (options_.mmSamples < 2 || options_.mmSamples > 100)
        throw std::invalid_argument("MModality samples must be in 2..100");
    if (options_.mmCaptions < 0 || options_.mmPairs < 1 || options_.diversityPairs < 1)
        throw std::invalid_argument(
            "MModality captions/pairs and diversity pairs must be positive");
    for (const DatasetItem* item : items)
        if (!item->texts.empty() && item->features.frames >= kEvaluatorUnit) items_.push_back(item);
    if (items_.size() < static_cast<size_t>(kRPrecisionBatch))
        throw std::invalid_argument("the evaluation needs at least 32 captioned test clips, got " +
                                    std::to_string(items_.size()));
    std::vector<FeatureClip> reference;
    for (const DatasetItem* item : items_) {
        const FrameWindow w = evaluationWindow(item->features.frames);
        reference.push_back(clipWindow(item->features, w.start, w.length));
    }
    const GaussianStats stats = gaussianStats(evaluator_.embedMotions(pointers(reference)));
    refMean_ = stats.mean;
    refCov_ = stats.cov;
}

int64_t T2mProtocol::generatedMotions() const {
    const int64_t mm = std::min<int64_t>(options_.mmCaptions, static_cast<int64_t>(items_.size()));
    return static_cast<int64_t>(options_.repeats) *
           (static_cast<int64_t>(items_.size()) + mm * options_.mmSamples);
}

std::vector<T2mProtocol::Pair> T2mProtocol::drawPairs(int repeat) const {
    std::mt19937_64 rng(mixSeed(options_.seed, 1, static_cast<uint64_t>(repeat)));
    std::vector<size_t> order(items_.size());
    std::iota(order.begin(), order.end(), size_t{0});
    for (size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[uniformBelow(rng, i)]);
    std::vector<Pair> pairs;
    for (size_t idx : order) {
        const DatasetItem* item = items_[idx];
        const DatasetText* text = &item->texts[uniformBelow(rng, item->texts.size())];
        const FrameWindow w = trainingWindow(item->features.frames, rng, kMaxFrames,
                                             std::min(kMinFrames, item->features.frames));
        pairs.push_back({item, text, w});
    }
    return pairs;
}

T2mRow T2mProtocol::summarise(const std::string& name, const std::vector<std::vector<double>>& v,
                              const std::vector<double>& mm) const {
    T2mRow row;
    row.name = name;
    row.fid = meanCi(v[kFid]);
    row.top1 = meanCi(v[kTop1]);
    row.top2 = meanCi(v[kTop2]);
    row.top3 = meanCi(v[kTop3]);
    row.mmDist = meanCi(v[kMmDist]);
    row.diversity = meanCi(v[kDiversity]);
    if (!mm.empty()) row.mmodality = meanCi(mm);
    return row;
}

namespace {

// `contents[i]` labels row i ("" when its clip has none) for the per-content R-precision.
void addRepeat(std::vector<std::vector<double>>& values, T2mRow& row, const torch::Tensor& motion,
               const torch::Tensor& text, const std::vector<std::string>& contents,
               const GaussianStats& reference, int64_t pairs, uint64_t seed) {
    const RPrecision r = rPrecision(motion, text);
    for (size_t i = 0; i < contents.size() && i < r.rank.size(); ++i) {
        if (contents[i].empty() || r.rank[i] < 0) continue;
        ContentTop3& c = row.top3ByContent[contents[i]];
        ++c.pairs;
        c.hits += r.rank[i] <= 2;
    }
    values[kFid].push_back(frechetDistance(gaussianStats(motion), reference));
    values[kTop1].push_back(r.topK[0]);
    values[kTop2].push_back(r.topK[1]);
    values[kTop3].push_back(r.topK[2]);
    values[kMmDist].push_back(mmDist(motion, text));
    values[kDiversity].push_back(diversity(motion, pairs, seed));
}

}  // namespace

T2mRow T2mProtocol::groundTruth(const std::string& name, const RepeatCallback& onRepeat) {
    std::vector<std::vector<double>> values(kNumMetrics);
    T2mRow byContent;
    const GaussianStats reference{refMean_, refCov_};
    for (int rep = 0; rep < options_.repeats; ++rep) {
        const auto pairs = drawPairs(rep);
        std::vector<FeatureClip> clips;
        std::vector<const DatasetText*> texts;
        for (const Pair& p : pairs) {
            clips.push_back(clipWindow(p.item->features, p.window.start, p.window.length));
            texts.push_back(p.text);
        }
        addRepeat(values, byContent, evaluator_.embedMotions(pointers(clips)),
                  evaluator_.embedTexts(texts), contentsOf(pairs), reference,
                  options_.diversityPairs, mixSeed(options_.seed, 2, static_cast<uint64_t>(rep)));
        if (onRepeat) onRepeat(rep + 1, options_.repeats);
    }
    T2mRow row = summarise(name, values, {});
    row.top3ByContent = std::move(byContent.top3ByContent);
    return row;
}

T2mRow T2mProtocol::model(const std::string& name, const MotionSource& source,
                          const RepeatCallback& onRepeat) {
    std::vector<std::vector<double>> values(kNumMetrics);
    std::vector<double> mm;
    T2mRow byContent;
    const GaussianStats reference{refMean_, refCov_};
    const auto checkCount = [](const std::vector<FeatureClip>& got, size_t want) {
        if (got.size() != want)
            throw std::runtime_error("the model returned " + std::to_string(got.size()) +
                                     " motions for " + std::to_string(want) + " captions");
    };
    for (int rep = 0; rep < options_.repeats; ++rep) {
        const auto pairs = drawPairs(rep);
        std::vector<std::string> captions;
        std::vector<int> frames;
        std::vector<const DatasetText*> texts;
        for (const Pair& p : pairs) {
            captions.push_back(p.text->caption);
            frames.push_back(p.window.length);
            texts.push_back(p.text);
        }
        const auto generated =
            source(captions, frames, mixSeed(options_.seed, 3, static_cast<uint64_t>(rep)));
        checkCount(generated, captions.size());
        addRepeat(values, byContent, evaluator_.embedMotions(pointers(generated)),
                  evaluator_.embedTexts(texts), contentsOf(pairs), reference,
                  options_.diversityPairs, mixSeed(options_.seed, 2, static_cast<uint64_t>(rep)));

        // MModality: the first mmCaptions pairs of this repeat's order, mmSamples each.
        const size_t c = std::min(pairs.size(), static_cast<size_t>(options_.mmCaptions));
        if (c > 0) {
            std::vector<std::string> mmCaptions;
            std::vector<int> mmFrames;
            for (size_t i = 0; i < c; ++i)
                for (int s = 0; s < options_.mmSamples; ++s) {
                    mmCaptions.push_back(captions[i]);
                    mmFrames.push_back(frames[i]);
                }
            const auto samples =
                source(mmCaptions, mmFrames, mixSeed(options_.seed, 4, static_cast<uint64_t>(rep)));
            checkCount(samples, mmCaptions.size());
            const torch::Tensor emb =
                evaluator_.embedMotions(pointers(samples))
                    .reshape({static_cast<int64_t>(c), options_.mmSamples, -1});
            mm.push_back(mmodality(emb, options_.mmPairs,
                                   mixSeed(options_.seed, 5, static_cast<uint64_t>(rep))));
        }
        if (onRepeat) onRepeat(rep + 1, options_.repeats);
    }
    T2mRow row = summarise(name, values, mm);
    row.top3ByContent = std::move(byContent.top3ByContent);
    return row;
}

std::vector<std::string> T2mProtocol::contentsOf(const std::vector<Pair>& pairs) {
    std::vector<std::string> out;
    for (const Pair& p : pairs) out.push_back(p.item->content);
    return out;
}

}  // namespace come::eval
