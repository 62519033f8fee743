#pragma once
// Draws the global batch of every step as consecutive slices of a shuffled permutation of the
// dataset (reshuffled each epoch). Every process holds an identical sampler and takes its own
// shard of the global batch, so N processes see exactly the clips one process would.
// With per-item weights (class-balanced sampling), an epoch is instead datasetSize independent
// draws with probability proportional to the weights, from the same mt19937 stream, so resume
// and data parallelism behave as without weights.
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace come::train {

class BatchSampler {
  public:
    BatchSampler() = default;
    BatchSampler(int64_t datasetSize, uint64_t seed);
    // `weights`: one finite, non-negative weight per item, at least one positive; empty means
    // the plain permutation.
    BatchSampler(int64_t datasetSize, uint64_t seed, std::vector<double> weights);

    int64_t datasetSize() const { return size_; }
    int64_t epoch() const { return epoch_; }
    // The next `count` dataset indices (crossing into the next epoch when this one runs out).
    std::vector<int64_t> next(int64_t count);

    // The state as JSON: the mt19937 text at the start of the current epoch, the epoch and the
    // position in it (the permutation is regenerated from these on load), and a fingerprint of
    // the weights. Loading checks that the dataset size and the weights match; errors name
    // `source`.
    nlohmann::json state() const;
    void setState(const nlohmann::json& state, const std::string& source);

  private:
    void shuffle();
    int64_t size_ = 0;
    std::vector<double> cumulative_;  // running sums of the weights (empty: unweighted)
    std::mt19937 rng_;
    std::mt19937 epochStart_;
    int64_t epoch_ = 0;
    int64_t position_ = 0;
    std::vector<int64_t> order_;
};

// A uniform integer in [0, bound) from mt19937 by rejection, the same on every platform
// (std::uniform_int_distribution is implementation-defined).
uint32_t uniformBelow(std::mt19937& rng, uint32_t bound);

}  // namespace come::train
