#include "diffusion/noise_schedule.hpp"

#include <cmath>
#include <stdexcept>

namespace come::diffusion {

BetaSchedule parseBetaSchedule(const std::string& name) {
    if (name == "linear") return BetaSchedule::Linear;
    if (name == "scaled_linear") return BetaSchedule::ScaledLinear;
    throw std::invalid_argument("unknown beta schedule '" + name +
                                "' (expected linear or scaled_linear)");
}

std::string betaScheduleName(BetaSchedule schedule) {
    return schedule == BetaSchedule::Linear ? "linear" : "scaled_linear";
}

void NoiseScheduleConfig::validate() const {
    if (numTrainTimesteps < 2 || numTrainTimesteps > 100000)
        throw std::invalid_argument(
            "noise schedule: numTrainTimesteps must be in [2, 100000], got " +
            std::to_string(numTrainTimesteps));
    if (!std::isfinite(betaStart) || betaStart <= 0.0 || betaStart >= 1.0)
        throw std::invalid_argument("noise schedule: betaStart must be in (0, 1), got " +
                                    std::to_string(betaStart));
    if (!std::isfinite(betaEnd) || betaEnd < betaStart || betaEnd >= 1.0)
        throw std::invalid_argument("noise schedule: betaEnd must be in [betaStart, 1), got " +
                                    std::to_string(betaEnd));
}

torch::Tensor rescaleZeroTerminalSnr(const torch::Tensor& betas) {
    // Same float32 operations, in the same order, as the reference implementation.
    torch::Tensor alphas = 1.0 - betas;
    torch::Tensor alphasBarSqrt = torch::cumprod(alphas, 0).sqrt();
    torch::Tensor first = alphasBarSqrt[0].clone();
    torch::Tensor last = alphasBarSqrt[-1].clone();
    alphasBarSqrt -= last;
    alphasBarSqrt *= first / (first - last);
    torch::Tensor alphasBar = torch::pow(alphasBarSqrt, 2);
    const int64_t n = alphasBar.size(0);
    torch::Tensor ratios = alphasBar.slice(0, 1, n) / alphasBar.slice(0, 0, n - 1);
    torch::Tensor newAlphas = torch::cat({alphasBar.slice(0, 0, 1), ratios});
    return 1 - newAlphas;
}

NoiseSchedule::NoiseSchedule(const NoiseScheduleConfig& config) : config_(config) {
    config_.validate();
    const auto options = torch::TensorOptions().dtype(torch::kFloat32);
    const int64_t n = config_.numTrainTimesteps;
    if (config_.betaSchedule == BetaSchedule::ScaledLinear) {
        betasBeforeRescale_ = torch::pow(
            torch::linspace(std::sqrt(config_.betaStart), std::sqrt(config_.betaEnd), n, options),
            2);
    } else {
        betasBeforeRescale_ = torch::linspace(config_.betaStart, config_.betaEnd, n, options);
    }
    betas_ = config_.zeroTerminalSnr ? rescaleZeroTerminalSnr(betasBeforeRescale_)
                                     : betasBeforeRescale_.clone();
    alphas_ = 1.0 - betas_;
    alphasCumprod_ = torch::cumprod(alphas_, 0);
    alphasCumprodFloor_ = alphasCumprod_.clone();
    // 2^-24 (the smallest half-precision subnormal) keeps sigma_max = sqrt((1-ac)/ac) finite.
    if (config_.zeroTerminalSnr) alphasCumprodFloor_[n - 1] = std::ldexp(1.0, -24);

    const auto acc = alphasCumprod_.contiguous();
    alphaBar_.assign(acc.data_ptr<float>(), acc.data_ptr<float>() + n);
    const torch::Tensor sigmas =
        torch::pow((1 - alphasCumprodFloor_) / alphasCumprodFloor_, 0.5).contiguous();
    trainSigmas_.assign(sigmas.data_ptr<float>(), sigmas.data_ptr<float>() + n);
    trainLogSigmas_.resize(trainSigmas_.size());
    for (size_t i = 0; i < trainSigmas_.size(); ++i)
        trainLogSigmas_[i] = static_cast<float>(std::log(static_cast<double>(trainSigmas_[i])));
}

void NoiseSchedule::checkTimestep(int64_t t) const {
    if (t < 0 || t >= size())
        throw std::out_of_range("timestep " + std::to_string(t) + " outside [0, " +
                                std::to_string(size()) + ")");
}

float NoiseSchedule::alphaBar(int64_t t) const {
    checkTimestep(t);
    return alphaBar_[static_cast<size_t>(t)];
}

double NoiseSchedule::alpha(int64_t t) const {
    return std::sqrt(static_cast<double>(alphaBar(t)));
}

double NoiseSchedule::sigma(int64_t t) const {
    return std::sqrt(1.0 - static_cast<double>(alphaBar(t)));
}

double NoiseSchedule::snr(int64_t t) const {
    const double ac = alphaBar(t);
    return ac / (1.0 - ac);
}

torch::Tensor NoiseSchedule::snrTable() const {
    const torch::Tensor ac = alphasCumprod_.to(torch::kFloat64);
    return ac / (1.0 - ac);
}

torch::Tensor NoiseSchedule::snrTableFloat32() const {
    return torch::pow(alphasCumprod_.sqrt() / (1.0 - alphasCumprod_).sqrt(), 2);
}

}  // namespace come::diffusion
