#include "diffusion/ddpm.hpp"

#include <algorithm>
#include <stdexcept>

#include "diffusion/float32_scalar.hpp"
#include "diffusion/timestep_spacing.hpp"

namespace come::diffusion {

DdpmScheduler::DdpmScheduler(const SamplerConfig& config) : Scheduler(config) {
    if (config.kind != SamplerKind::Ddpm) throw std::invalid_argument("DdpmScheduler: not DDPM");
    for (int64_t t : discreteTimesteps(config.effectiveSpacing(), schedule_.size(), config.steps,
                                       config.stepsOffset))
        timesteps_.push_back(static_cast<double>(t));
    initNoiseSigma_ = 1.0;
}

float DdpmScheduler::alphaProdPrev(int step) const {
    // The previous timestep is the next one on the grid; past the last one alpha_bar is 1.
    const auto next = static_cast<size_t>(step) + 1;
    return next < timesteps_.size() ? schedule_.alphaBar(static_cast<int64_t>(timesteps_[next]))
                                    : 1.0f;
}

float DdpmScheduler::variance(int step) const {
    if (step < 0 || step >= numSteps()) throw std::out_of_range("DdpmScheduler::variance: step");
    const float alphaProd =
        schedule_.alphaBar(static_cast<int64_t>(timesteps_[static_cast<size_t>(step)]));
    const float prev = alphaProdPrev(step);
    const float currentBeta = 1.0f - alphaProd / prev;
    const float v = (1.0f - prev) / (1.0f - alphaProd) * currentBeta;
    return std::max(v, static_cast<float>(1e-20));
}

StepOutput DdpmScheduler::doStep(int step, const torch::Tensor& modelOutput,
                                 const torch::Tensor& sample, const NoiseSource& noise) {
    const auto t = static_cast<int64_t>(timesteps_[static_cast<size_t>(step)]);
    const float alphaProd = schedule_.alphaBar(t);
    const float alphaPrev = alphaProdPrev(step);
    const float betaProd = 1.0f - alphaProd;
    const float betaProdPrev = 1.0f - alphaPrev;
    const float currentAlpha = alphaProd / alphaPrev;
    const float currentBeta = 1.0f - currentAlpha;
    const double sqrtAlpha = f32::sqrt(alphaProd);
    const double sqrtBeta = f32::sqrt(betaProd);

    torch::Tensor x0;
    switch (config_.prediction) {
        case PredictionType::V:
            x0 = sample * sqrtAlpha - modelOutput * sqrtBeta;
            break;
        case PredictionType::Epsilon:
            x0 = (sample - modelOutput * sqrtBeta) / sqrtAlpha;
            break;
        case PredictionType::Sample:
            x0 = modelOutput;
            break;
    }
    if (config_.clipSample) x0 = x0.clamp(-config_.clipSampleRange, config_.clipSampleRange);

    // Mean of the posterior q(x_{t-1} | x_t, x0) (Ho et al. Eq. 7).
    const float x0Coef = (f32::sqrt(alphaPrev) * currentBeta) / betaProd;
    const float sampleCoef = f32::sqrt(currentAlpha) * betaProdPrev / betaProd;
    StepOutput out;
    out.x0Pred = x0;
    torch::Tensor prev =
        x0 * static_cast<double>(x0Coef) + sample * static_cast<double>(sampleCoef);
    if (t > 0) {
        torch::Tensor z = drawNoise(noise, step, modelOutput, modelOutput.scalar_type());
        out.noise.push_back(z);
        prev = prev + z * static_cast<double>(f32::sqrt(variance(step)));
    }
    out.prevSample = prev;
    return out;
}

}  // namespace come::diffusion
