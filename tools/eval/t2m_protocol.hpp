#pragma once
// The T2M evaluation protocol (Guo et al. 2022) over a test split: per repeat, every test clip
// contributes one (caption, motion) pair in a seeded random order; FID against the test set's
// reference statistics, R-precision (batches of 32), MM-Dist, Diversity (300 pairs) and, for a
// model, MModality over several samples of some captions; mean and 95% CI over the repeats.
// R-precision top 3 is also kept per content label (the motions of each content in their
// ordinary batches, pooled over the repeats), for reports on a few contents.
//
// The ground-truth row uses the real motion under a random HumanML3D training crop (T2M's
// evaluation loader also crops at random, which is why real motion scores a small non-zero FID);
// the reference statistics use each clip's centred evaluation window. A model generates one
// motion per pair with the caption and the crop's length (as T2M uses the real lengths).
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "come/skeleton/dataset.hpp"
#include "eval/evaluator.hpp"
#include "eval/report_table.hpp"

namespace come::eval {

struct T2mOptions {
    int repeats = 20;
    int mmCaptions = 100;  // captions used for MModality per repeat (fewer when the split is small)
    int mmSamples = 10;    // motions generated per MModality caption
    int mmPairs = 10;      // sample pairs per caption
    int64_t diversityPairs = 300;
    uint64_t seed = 0;
};

// One generation request: motion i for captions[i] with frames[i] frames (a multiple of 4).
// Returns real (denormalised) features. `seed` differs per call.
using MotionSource = std::function<std::vector<FeatureClip>(
    const std::vector<std::string>& captions, const std::vector<int>& frames, uint64_t seed)>;
// Called after each repeat (done, total).
using RepeatCallback = std::function<void(int done, int total)>;

class T2mProtocol {
  public:
    // `items` with features and captions (others are skipped); needs at least 32.
    T2mProtocol(TrainedEvaluator& evaluator, const std::vector<const DatasetItem*>& items,
                T2mOptions options);

    size_t clips() const { return items_.size(); }
    // Motions a model run generates in total (for progress and time estimates).
    int64_t generatedMotions() const;

    T2mRow groundTruth(const std::string& name, const RepeatCallback& onRepeat = {});
    T2mRow model(const std::string& name, const MotionSource& source,
                 const RepeatCallback& onRepeat = {});

  private:
    struct Pair {
        const DatasetItem* item;
        const DatasetText* text;
        FrameWindow window;
    };
    std::vector<Pair> drawPairs(int repeat) const;
    static std::vector<std::string> contentsOf(const std::vector<Pair>& pairs);
    T2mRow summarise(const std::string& name, const std::vector<std::vector<double>>& values,
                     const std::vector<double>& mm) const;

    TrainedEvaluator& evaluator_;
    std::vector<const DatasetItem*> items_;
    T2mOptions options_;
    torch::Tensor refMean_, refCov_;
};

}  // namespace come::eval
