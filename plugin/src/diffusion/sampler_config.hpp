#pragma once
// Which sampler to run and how: the choices of the paper's ablation, with diffusers' defaults.
#include <cstdint>
#include <optional>
#include <string>

#include "diffusion/forward_process.hpp"
#include "diffusion/noise_schedule.hpp"
#include "diffusion/timestep_spacing.hpp"

namespace come::diffusion {

enum class SamplerKind {
    DpmppSde,  // DPM-Solver++ 2nd order, SDE variant, Karras sigmas (the paper's sampler)
    DpmppOde,  // DPM-Solver++ (2M), deterministic, Karras sigmas
    Ddim,      // DDIM (eta 0 by default)
    Ddpm,      // DDPM ancestral sampler, fixed_small variance
    Euler,     // Euler (discrete), Karras sigmas
    Lcm,       // multistep consistency sampling of a distilled student (diffusion/lcm)
};

// "dpmpp-sde", "dpmpp-ode", "ddim", "ddpm", "euler", "lcm".
SamplerKind parseSamplerKind(const std::string& name);
std::string samplerKindName(SamplerKind kind);

// The sigma after the last step: 0 lands exactly on the x0 prediction; SigmaMin stops at the
// schedule's smallest sigma.
enum class FinalSigmas { Zero, SigmaMin };

struct SamplerConfig {
    SamplerKind kind = SamplerKind::DpmppSde;
    int64_t steps = 10;
    NoiseScheduleConfig schedule;
    PredictionType prediction = PredictionType::V;
    // Unset: trailing for DDIM/DDPM (starts at the zero-SNR timestep), linspace for Euler. The
    // DPM-Solver Karras grid does not depend on it.
    std::optional<TimestepSpacing> spacing;
    int64_t stepsOffset = 0;  // added to "leading" timesteps

    // DPM-Solver++.
    int solverOrder = 2;  // 1 or 2
    bool lowerOrderFinal = true;
    bool eulerAtFinal = false;
    FinalSigmas finalSigmas = FinalSigmas::Zero;  // also used by Euler
    // Euler: override the Karras range (diffusers' sigma_min / sigma_max).
    std::optional<double> karrasSigmaMin, karrasSigmaMax;

    // DDIM.
    double eta = 0.0;
    bool setAlphaToOne = true;
    // DDIM / DDPM: clamp the x0 prediction to [-range, range] (diffusers' default is on).
    bool clipSample = true;
    double clipSampleRange = 1.0;

    // LCM: the interval of the grid of timesteps the student was distilled on.
    int64_t consistencyInterval = 100;

    TimestepSpacing effectiveSpacing() const;
    bool stochastic() const;  // draws noise while sampling
    // Throws std::invalid_argument naming the field.
    void validate() const;
};

}  // namespace come::diffusion
