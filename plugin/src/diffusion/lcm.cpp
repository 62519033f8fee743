#include "diffusion/lcm.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace come::diffusion {

ConsistencyBoundary consistencyBoundary(double timestep) {
    constexpr double kSigmaData2 = 0.25, kScaling = 10.0;
    const double s = timestep * kScaling;
    return {kSigmaData2 / (s * s + kSigmaData2), s / std::sqrt(s * s + kSigmaData2)};
}

torch::Tensor consistencyFunction(const NoiseSchedule& schedule, PredictionType type,
                                  const torch::Tensor& prediction, const torch::Tensor& sample,
                                  const torch::Tensor& timesteps) {
    const torch::Tensor t = timesteps.to(torch::kCPU, torch::kLong).contiguous();
    std::vector<float> skip, out;
    for (int64_t i = 0; i < t.numel(); ++i) {
        const ConsistencyBoundary c =
            consistencyBoundary(static_cast<double>(t.data_ptr<int64_t>()[i]));
        skip.push_back(static_cast<float>(c.skip));
        out.push_back(static_cast<float>(c.out));
    }
    const AlphaSigma as = alphaSigma(schedule, t, prediction);
    const auto like = [&](const std::vector<float>& v) {
        return torch::tensor(v)
            .view(as.alpha.sizes())
            .to(prediction.device(), prediction.scalar_type());
    };
    const torch::Tensor x0 =
        convertPrediction(type, PredictionType::Sample, prediction, sample, as);
    return sample * like(skip) + x0 * like(out);
}

std::vector<int64_t> consistencyGrid(int64_t numTrainTimesteps, int64_t interval) {
    if (interval < 1 || interval > numTrainTimesteps || numTrainTimesteps % interval != 0)
        throw std::invalid_argument("consistency grid: the interval " + std::to_string(interval) +
                                    " does not divide " + std::to_string(numTrainTimesteps) +
                                    " timesteps");
    std::vector<int64_t> grid;
    for (int64_t t = interval - 1; t < numTrainTimesteps; t += interval) grid.push_back(t);
    return grid;
}

LcmScheduler::LcmScheduler(const SamplerConfig& config) : Scheduler(config) {
    if (config.kind != SamplerKind::Lcm) throw std::invalid_argument("LcmScheduler: not LCM");
    const std::vector<int64_t> grid = consistencyGrid(schedule_.size(), config.consistencyInterval);
    const auto points = static_cast<int64_t>(grid.size());
    if (config.steps > points)
        throw std::invalid_argument("sampler: lcm takes at most " + std::to_string(points) +
                                    " steps (its grid), got " + std::to_string(config.steps));
    // Evenly over the grid from the top: index points - 1 - floor(i * points / steps).
    for (int64_t i = 0; i < config.steps; ++i)
        timesteps_.push_back(
            static_cast<double>(grid[static_cast<size_t>(points - 1 - i * points / config.steps)]));
    initNoiseSigma_ = 1.0;
}

StepOutput LcmScheduler::doStep(int step, const torch::Tensor& modelOutput,
                                const torch::Tensor& sample, const NoiseSource& noise) {
    const auto t = static_cast<int64_t>(timesteps_[static_cast<size_t>(step)]);
    StepOutput out;
    out.x0Pred = consistencyFunction(schedule_, config_.prediction, modelOutput, sample,
                                     torch::full({sample.size(0)}, t, torch::kLong));
    if (step + 1 == numSteps()) {
        out.prevSample = out.x0Pred;
        return out;
    }
    const auto next = static_cast<int64_t>(timesteps_[static_cast<size_t>(step) + 1]);
    torch::Tensor z = drawNoise(noise, step, modelOutput, modelOutput.scalar_type());
    out.noise.push_back(z);
    out.prevSample = out.x0Pred * schedule_.alpha(next) + z * schedule_.sigma(next);
    return out;
}

}  // namespace come::diffusion
