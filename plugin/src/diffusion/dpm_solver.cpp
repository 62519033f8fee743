#include "diffusion/dpm_solver.hpp"

#include <cmath>
#include <stdexcept>

#include "diffusion/float32_scalar.hpp"
#include "diffusion/timestep_spacing.hpp"

namespace come::diffusion {

namespace {

struct AlphaSigmaF {
    float alpha;
    float sigma;
    float lambda;  // log(alpha) - log(sigma): half the log-SNR
};

// VP coefficients of a Karras sigma: alpha = 1 / sqrt(sigma^2 + 1), sigma_t = sigma * alpha.
AlphaSigmaF vpCoefficients(float sigma) {
    const float alpha = 1.0f / f32::sqrt(sigma * sigma + 1.0f);
    const float sigmaT = sigma * alpha;
    return {alpha, sigmaT, f32::log(alpha) - f32::log(sigmaT)};
}

}  // namespace

DpmSolverScheduler::DpmSolverScheduler(const SamplerConfig& config)
    : Scheduler(config), sde_(config.kind == SamplerKind::DpmppSde) {
    if (config.kind != SamplerKind::DpmppSde && config.kind != SamplerKind::DpmppOde)
        throw std::invalid_argument("DpmSolverScheduler: not a DPM-Solver++ config");
    const std::vector<float>& table = schedule_.trainSigmas();
    const std::vector<float>& logTable = schedule_.trainLogSigmas();
    // The Karras ramp spans the whole training range whatever the timestep spacing.
    const std::vector<double> karras = karrasSigmas(
        static_cast<double>(table.front()), static_cast<double>(table.back()), config.steps);
    for (double s : karras) {
        timesteps_.push_back(std::nearbyint(sigmaToTimestep(s, logTable)));
        sigmas_.push_back(static_cast<float>(s));
    }
    sigmas_.push_back(config.finalSigmas == FinalSigmas::Zero ? 0.0f : table.front());
    initNoiseSigma_ = 1.0;
}

torch::Tensor DpmSolverScheduler::toDataPrediction(int step, const torch::Tensor& modelOutput,
                                                   const torch::Tensor& sample) const {
    const AlphaSigmaF c = vpCoefficients(sigmas_[static_cast<size_t>(step)]);
    switch (config_.prediction) {
        case PredictionType::V:
            return sample * static_cast<double>(c.alpha) -
                   modelOutput * static_cast<double>(c.sigma);
        case PredictionType::Epsilon:
            return (sample - modelOutput * static_cast<double>(c.sigma)) /
                   static_cast<double>(c.alpha);
        case PredictionType::Sample:
            return modelOutput;
    }
    throw std::invalid_argument("DpmSolverScheduler: bad prediction type");
}

NoiseLevel DpmSolverScheduler::sampleLevel(int step) const {
    if (step < 0 || step > numSteps()) throw std::out_of_range("DpmSolverScheduler: sample level");
    const float sigma = sigmas_[static_cast<size_t>(step)];
    if (sigma == 0.0f) return {};
    const AlphaSigmaF c = vpCoefficients(sigma);
    return {static_cast<double>(c.alpha), static_cast<double>(c.sigma)};
}

StepOutput DpmSolverScheduler::doStep(int step, const torch::Tensor& modelOutput,
                                      const torch::Tensor& sample, const NoiseSource& noise) {
    const int n = numSteps();
    const bool last = step == n - 1;
    // A low-order last step is more stable with few steps, and with a zero final sigma it lands
    // exactly on the data prediction.
    const bool lowerOrderFinal =
        last && (config_.eulerAtFinal || (config_.lowerOrderFinal && n < 15) ||
                 config_.finalSigmas == FinalSigmas::Zero);

    StepOutput out;
    out.x0Pred = toDataPrediction(step, modelOutput, sample);
    const torch::Tensor x0 = out.x0Pred;
    const torch::Tensor x0Prev = previousX0_;
    previousX0_ = x0;

    const torch::Tensor s32 = sample.to(torch::kFloat32);
    torch::Tensor z;
    if (sde_) {
        z = drawNoise(noise, step, modelOutput, torch::kFloat32);
        out.noise.push_back(z);
    }

    const auto i = static_cast<size_t>(step);
    const AlphaSigmaF t = vpCoefficients(sigmas_[i + 1]);
    const AlphaSigmaF s0 = vpCoefficients(sigmas_[i]);
    const float h = t.lambda - s0.lambda;
    const bool firstOrder = config_.solverOrder == 1 || lowerOrderNums_ < 1 || lowerOrderFinal;
    const auto d = [](float v) { return static_cast<double>(v); };

    torch::Tensor x;
    if (sde_) {
        const float e2h = f32::exp(-2.0f * h);
        const float sampleCoef = t.sigma / s0.sigma * f32::exp(-h);
        const float dataCoef = t.alpha * (1.0f - e2h);
        const float noiseCoef = t.sigma * f32::sqrt(1.0f - e2h);
        if (firstOrder) {
            x = s32 * d(sampleCoef) + x0 * d(dataCoef) + z * d(noiseCoef);
        } else {
            const AlphaSigmaF s1 = vpCoefficients(sigmas_[i - 1]);
            const float r0 = (s0.lambda - s1.lambda) / h;
            const torch::Tensor d1 = (x0 - x0Prev) * d(1.0f / r0);
            x = s32 * d(sampleCoef) + x0 * d(dataCoef) + d1 * d(0.5f * dataCoef) + z * d(noiseCoef);
        }
    } else {
        const float sampleCoef = t.sigma / s0.sigma;
        const float dataCoef = t.alpha * (f32::exp(-h) - 1.0f);
        if (firstOrder) {
            x = s32 * d(sampleCoef) - x0 * d(dataCoef);
        } else {
            const AlphaSigmaF s1 = vpCoefficients(sigmas_[i - 1]);
            const float r0 = (s0.lambda - s1.lambda) / h;
            const torch::Tensor d1 = (x0 - x0Prev) * d(1.0f / r0);
            x = s32 * d(sampleCoef) - x0 * d(dataCoef) - d1 * d(0.5f * dataCoef);
        }
    }
    out.solverOrder = firstOrder ? 1 : 2;
    if (lowerOrderNums_ < config_.solverOrder) ++lowerOrderNums_;
    out.prevSample = x.to(modelOutput.scalar_type());
    return out;
}

}  // namespace come::diffusion
