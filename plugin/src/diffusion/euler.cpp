#include "diffusion/euler.hpp"

#include <algorithm>
#include <stdexcept>

#include "diffusion/float32_scalar.hpp"
#include "diffusion/timestep_spacing.hpp"

namespace come::diffusion {

EulerScheduler::EulerScheduler(const SamplerConfig& config) : Scheduler(config) {
    if (config.kind != SamplerKind::Euler) throw std::invalid_argument("EulerScheduler: not Euler");
    const std::vector<float>& table = schedule_.trainSigmas();
    const int64_t last = schedule_.size() - 1;
    // The Karras range comes from the spaced grid's end points (sigma of the first and last
    // spaced timestep), unless overridden.
    const std::vector<float> grid = eulerTimesteps(config.effectiveSpacing(), schedule_.size(),
                                                   config.steps, config.stepsOffset);
    const auto sigmaAt = [&](float t) {
        const auto index = std::clamp<int64_t>(static_cast<int64_t>(t), 0, last);
        return static_cast<double>(table[static_cast<size_t>(index)]);
    };
    const double sigmaMax = config.karrasSigmaMax.value_or(sigmaAt(grid.front()));
    const double sigmaMin = config.karrasSigmaMin.value_or(sigmaAt(grid.back()));
    for (double s : karrasSigmas(sigmaMin, sigmaMax, config.steps)) {
        timesteps_.push_back(static_cast<float>(sigmaToTimestep(s, schedule_.trainLogSigmas())));
        sigmas_.push_back(static_cast<float>(s));
    }
    sigmas_.push_back(config.finalSigmas == FinalSigmas::Zero ? 0.0f : table.front());
    const float maxSigma = *std::max_element(sigmas_.begin(), sigmas_.end());
    initNoiseSigma_ = config.effectiveSpacing() == TimestepSpacing::Leading
                          ? f32::sqrt(maxSigma * maxSigma + 1.0f)
                          : maxSigma;
}

torch::Tensor EulerScheduler::scaleModelInput(const torch::Tensor& sample, int step) const {
    if (step < 0 || step >= numSteps()) throw std::out_of_range("EulerScheduler: step");
    const float sigma = sigmas_[static_cast<size_t>(step)];
    return sample / static_cast<double>(f32::sqrt(sigma * sigma + 1.0f));
}

NoiseLevel EulerScheduler::sampleLevel(int step) const {
    if (step < 0 || step > numSteps()) throw std::out_of_range("EulerScheduler: sample level");
    return {1.0, static_cast<double>(sigmas_[static_cast<size_t>(step)])};
}

StepOutput EulerScheduler::doStep(int step, const torch::Tensor& modelOutput,
                                  const torch::Tensor& sample, const NoiseSource& noise) {
    const auto i = static_cast<size_t>(step);
    const torch::Tensor s32 = sample.to(torch::kFloat32);
    const float sigma = sigmas_[i];
    const float sigmaHat = sigma;  // no churn
    StepOutput out;
    switch (config_.prediction) {
        case PredictionType::V: {
            // Preconditioning of a v model: c_out = -sigma / sqrt(sigma^2 + 1),
            // c_skip = 1 / (sigma^2 + 1).
            const float cOut = -sigma / f32::sqrt(sigma * sigma + 1.0f);
            out.x0Pred = modelOutput * static_cast<double>(cOut) +
                         s32 / static_cast<double>(sigma * sigma + 1.0f);
            break;
        }
        case PredictionType::Epsilon:
            out.x0Pred = s32 - modelOutput * static_cast<double>(sigmaHat);
            break;
        case PredictionType::Sample:
            out.x0Pred = modelOutput;
            break;
    }
    const torch::Tensor derivative = (s32 - out.x0Pred) / static_cast<double>(sigmaHat);
    const float dt = sigmas_[i + 1] - sigmaHat;
    out.prevSample = (s32 + derivative * static_cast<double>(dt)).to(modelOutput.scalar_type());
    return out;
}

}  // namespace come::diffusion
