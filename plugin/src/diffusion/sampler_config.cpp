#include "diffusion/sampler_config.hpp"

#include <cmath>
#include <stdexcept>

namespace come::diffusion {

SamplerKind parseSamplerKind(const std::string& name) {
    if (name == "dpmpp-sde") return SamplerKind::DpmppSde;
    if (name == "dpmpp-ode") return SamplerKind::DpmppOde;
    if (name == "ddim") return SamplerKind::Ddim;
    if (name == "ddpm") return SamplerKind::Ddpm;
    if (name == "euler") return SamplerKind::Euler;
    if (name == "lcm") return SamplerKind::Lcm;
    throw std::invalid_argument("unknown sampler '" + name +
                                "' (expected dpmpp-sde, dpmpp-ode, ddim, ddpm, euler or lcm)");
}

std::string samplerKindName(SamplerKind kind) {
    switch (kind) {
        case SamplerKind::DpmppSde:
            return "dpmpp-sde";
        case SamplerKind::DpmppOde:
            return "dpmpp-ode";
        case SamplerKind::Ddim:
            return "ddim";
        case SamplerKind::Ddpm:
            return "ddpm";
        case SamplerKind::Euler:
            return "euler";
        case SamplerKind::Lcm:
            return "lcm";
    }
    return "?";
}

TimestepSpacing SamplerConfig::effectiveSpacing() const {
    if (spacing) return *spacing;
    return (kind == SamplerKind::Ddim || kind == SamplerKind::Ddpm) ? TimestepSpacing::Trailing
                                                                    : TimestepSpacing::Linspace;
}

bool SamplerConfig::stochastic() const {
    return kind == SamplerKind::DpmppSde || kind == SamplerKind::Ddpm ||
           (kind == SamplerKind::Ddim && eta > 0.0) || (kind == SamplerKind::Lcm && steps > 1);
}

void SamplerConfig::validate() const {
    schedule.validate();
    if (steps < 1 || steps > schedule.numTrainTimesteps)
        throw std::invalid_argument("sampler: steps must be in [1, " +
                                    std::to_string(schedule.numTrainTimesteps) + "], got " +
                                    std::to_string(steps));
    if (stepsOffset < 0 || stepsOffset >= schedule.numTrainTimesteps)
        throw std::invalid_argument("sampler: stepsOffset out of range");
    if (solverOrder != 1 && solverOrder != 2)
        throw std::invalid_argument("sampler: solverOrder must be 1 or 2, got " +
                                    std::to_string(solverOrder));
    if (consistencyInterval < 1 || consistencyInterval > schedule.numTrainTimesteps)
        throw std::invalid_argument("sampler: consistencyInterval out of range");
    if (!std::isfinite(eta) || eta < 0.0) throw std::invalid_argument("sampler: eta must be >= 0");
    if (!std::isfinite(clipSampleRange) || clipSampleRange <= 0.0)
        throw std::invalid_argument("sampler: clipSampleRange must be > 0");
    for (const auto& [name, value] :
         {std::pair{"karrasSigmaMin", karrasSigmaMin}, std::pair{"karrasSigmaMax", karrasSigmaMax}})
        if (value && (!std::isfinite(*value) || *value <= 0.0))
            throw std::invalid_argument(std::string("sampler: ") + name + " must be > 0");
    if (karrasSigmaMin && karrasSigmaMax && *karrasSigmaMin > *karrasSigmaMax)
        throw std::invalid_argument("sampler: karrasSigmaMin > karrasSigmaMax");
}

}  // namespace come::diffusion
