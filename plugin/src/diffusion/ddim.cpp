#include "diffusion/ddim.hpp"

#include <cmath>
#include <stdexcept>

#include "diffusion/float32_scalar.hpp"
#include "diffusion/timestep_spacing.hpp"

namespace come::diffusion {

DdimScheduler::DdimScheduler(const SamplerConfig& config) : Scheduler(config) {
    if (config.kind != SamplerKind::Ddim) throw std::invalid_argument("DdimScheduler: not DDIM");
    for (int64_t t : discreteTimesteps(config.effectiveSpacing(), schedule_.size(), config.steps,
                                       config.stepsOffset))
        timesteps_.push_back(static_cast<double>(t));
    finalAlphaCumprod_ = config.setAlphaToOne ? 1.0f : schedule_.alphaBar(0);
    initNoiseSigma_ = 1.0;
}

NoiseLevel DdimScheduler::sampleLevel(int step) const {
    if (step <= 0 || step > numSteps()) return Scheduler::sampleLevel(step);
    const auto previous = static_cast<int64_t>(timesteps_[static_cast<size_t>(step) - 1]);
    const int64_t t = previous - schedule_.size() / static_cast<int64_t>(timesteps_.size());
    const double alphaBar = t >= 0 ? schedule_.alphaBar(t) : finalAlphaCumprod_;
    return {std::sqrt(alphaBar), std::sqrt(1.0 - alphaBar)};
}

StepOutput DdimScheduler::doStep(int step, const torch::Tensor& modelOutput,
                                 const torch::Tensor& sample, const NoiseSource& noise) {
    const auto t = static_cast<int64_t>(timesteps_[static_cast<size_t>(step)]);
    // diffusers steps back by a constant T / N, whatever the spacing.
    const int64_t prevT = t - schedule_.size() / static_cast<int64_t>(timesteps_.size());
    const float alphaProd = schedule_.alphaBar(t);
    const float alphaProdPrev = prevT >= 0 ? schedule_.alphaBar(prevT) : finalAlphaCumprod_;
    const float betaProd = 1.0f - alphaProd;
    const double sqrtAlpha = f32::sqrt(alphaProd);
    const double sqrtBeta = f32::sqrt(betaProd);

    torch::Tensor x0, eps;
    switch (config_.prediction) {
        case PredictionType::V:
            x0 = sample * sqrtAlpha - modelOutput * sqrtBeta;
            eps = modelOutput * sqrtAlpha + sample * sqrtBeta;
            break;
        case PredictionType::Epsilon:
            x0 = (sample - modelOutput * sqrtBeta) / sqrtAlpha;
            eps = modelOutput;
            break;
        case PredictionType::Sample:
            x0 = modelOutput;
            eps = (sample - x0 * sqrtAlpha) / sqrtBeta;
            break;
    }
    if (config_.clipSample) x0 = x0.clamp(-config_.clipSampleRange, config_.clipSampleRange);

    const float betaProdPrev = 1.0f - alphaProdPrev;
    const float variance = (betaProdPrev / betaProd) * (1.0f - alphaProd / alphaProdPrev);
    const float stdDev = static_cast<float>(config_.eta) * f32::sqrt(variance);
    const float directionCoef = f32::sqrt(1.0f - alphaProdPrev - stdDev * stdDev);

    StepOutput out;
    out.x0Pred = x0;
    torch::Tensor prev = x0 * static_cast<double>(f32::sqrt(alphaProdPrev)) +
                         eps * static_cast<double>(directionCoef);
    if (config_.eta > 0.0) {
        torch::Tensor z = drawNoise(noise, step, modelOutput, modelOutput.scalar_type());
        out.noise.push_back(z);
        prev = prev + z * static_cast<double>(stdDev);
    }
    out.prevSample = prev;
    return out;
}

}  // namespace come::diffusion
