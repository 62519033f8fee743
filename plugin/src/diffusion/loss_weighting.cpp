#include "diffusion/loss_weighting.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace come::diffusion {

LossWeighting parseLossWeighting(const std::string& name) {
    if (name == "uniform") return LossWeighting::Uniform;
    if (name == "min-snr") return LossWeighting::MinSnr;
    if (name == "stable-min-snr") return LossWeighting::StableMinSnr;
    throw std::invalid_argument("unknown loss weighting '" + name +
                                "' (expected uniform, min-snr or stable-min-snr)");
}

std::string lossWeightingName(LossWeighting weighting) {
    switch (weighting) {
        case LossWeighting::Uniform:
            return "uniform";
        case LossWeighting::MinSnr:
            return "min-snr";
        case LossWeighting::StableMinSnr:
            return "stable-min-snr";
    }
    return "?";
}

void LossWeightConfig::validate() const {
    if (!std::isfinite(gamma) || gamma <= 0.0)
        throw std::invalid_argument("loss weighting: gamma must be > 0, got " +
                                    std::to_string(gamma));
    if (!std::isfinite(phi) || phi <= 0.0)
        throw std::invalid_argument("loss weighting: phi must be > 0, got " + std::to_string(phi));
}

double lossWeight(const LossWeightConfig& config, double snr) {
    if (std::isnan(snr) || snr < 0.0)
        throw std::invalid_argument("lossWeight: SNR must be >= 0, got " + std::to_string(snr));
    switch (config.kind) {
        case LossWeighting::Uniform:
            return 1.0;
        case LossWeighting::MinSnr:
            return snr <= config.gamma ? 1.0 : config.gamma / snr;
        case LossWeighting::StableMinSnr:
            return std::min(snr, config.gamma) / (snr + config.phi);
    }
    return 1.0;
}

torch::Tensor lossWeights(const LossWeightConfig& config, const torch::Tensor& snr) {
    if (!snr.defined() || !at::isFloatingType(snr.scalar_type()))
        throw std::invalid_argument("lossWeights: SNR must be a floating tensor");
    switch (config.kind) {
        case LossWeighting::Uniform:
            return torch::ones_like(snr);
        case LossWeighting::MinSnr:
            return torch::where(snr <= config.gamma, torch::ones_like(snr), config.gamma / snr);
        case LossWeighting::StableMinSnr:
            return torch::clamp_max(snr, config.gamma) / (snr + config.phi);
    }
    return torch::ones_like(snr);
}

}  // namespace come::diffusion
