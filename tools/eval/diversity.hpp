#pragma once
// Spread of generated motions in evaluator space (T2M protocol): Diversity over random pairs of
// the whole set, and MModality over several samples of the same caption. Seeded, so a repeat
// index always draws the same pairs.
#include <torch/torch.h>

#include <cstdint>

namespace come::eval {

inline constexpr int64_t kDiversityPairs = 300;

// Mean distance between rows first[i] and second[i], where first and second are each drawn
// without replacement from [0, N) (as T2M's np.random.choice(N, 300, replace=False)); with
// fewer than `pairs` rows, N pairs are used.
double diversity(const torch::Tensor& features, int64_t pairs, uint64_t seed);

// `features` (C, S, D): S samples of each of C captions. For each caption, `pairs` pairs of two
// distinct samples (drawn uniformly, seeded); the mean of their distances over all captions.
// T2M draws both sides without replacement and may pair a sample with itself (distance 0);
// distinct pairs avoid that bias. Needs S >= 2.
double mmodality(const torch::Tensor& features, int64_t pairs, uint64_t seed);

}  // namespace come::eval
