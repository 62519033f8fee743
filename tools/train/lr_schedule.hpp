#pragma once
// Learning rate as a pure function of the step: linear warm-up to the peak, then cosine decay to
// a floor. Being stateless, a resumed run needs no scheduler state to continue exactly.
#include <cstdint>

namespace come::train {

struct LrSchedule {
    double peak = 1e-4;         // the paper's ccDIT rate
    int64_t warmupSteps = 100;  // the paper's warm-up
    int64_t totalSteps = 1;     // the decay reaches the floor at this step
    double floorRatio = 0.01;   // floor = peak * floorRatio

    // Throws std::runtime_error naming the field when a value is out of range.
    void validate() const;
};

// `step` is the 0-based index of the update about to run. Warm-up gives peak * (step + 1) / warmup
// (so the first update is not wasted at lr 0); past totalSteps the floor holds.
double learningRate(const LrSchedule& schedule, int64_t step);

}  // namespace come::train
