#include "train/lr_schedule.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace come::train {

void LrSchedule::validate() const {
    if (!std::isfinite(peak) || peak <= 0.0 || peak > 10.0)
        throw std::runtime_error("lr schedule: peak learning rate " + std::to_string(peak) +
                                 " must be in (0, 10]");
    if (warmupSteps < 0) throw std::runtime_error("lr schedule: warmup_steps must be >= 0");
    if (totalSteps < 1) throw std::runtime_error("lr schedule: total steps must be >= 1");
    if (!std::isfinite(floorRatio) || floorRatio < 0.0 || floorRatio > 1.0)
        throw std::runtime_error("lr schedule: lr_floor_ratio must be in [0, 1]");
}

double learningRate(const LrSchedule& s, int64_t step) {
    if (step < 0) step = 0;
    if (step < s.warmupSteps)
        return s.peak * static_cast<double>(step + 1) / static_cast<double>(s.warmupSteps);
    const double floor = s.peak * s.floorRatio;
    const int64_t decaySteps = s.totalSteps - s.warmupSteps;
    if (decaySteps <= 0) return s.peak;  // all warm-up: nothing left to decay over
    double progress = static_cast<double>(step - s.warmupSteps) / static_cast<double>(decaySteps);
    if (progress > 1.0) progress = 1.0;
    const double pi = std::acos(-1.0);
    return floor + (s.peak - floor) * 0.5 * (1.0 + std::cos(pi * progress));
}

}  // namespace come::train
