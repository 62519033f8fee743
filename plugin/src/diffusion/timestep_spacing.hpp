#pragma once
// The inference timestep and sigma grids, computed with the same arithmetic as diffusers'
// set_timesteps (numpy float64 grids, numpy's float32 promotions), so that the sampled timesteps
// and sigmas match the reference exactly.
#include <cstdint>
#include <string>
#include <vector>

namespace come::diffusion {

// "linspace", "leading", "trailing" (Lin et al. 2024, Table 2).
enum class TimestepSpacing { Linspace, Leading, Trailing };

TimestepSpacing parseTimestepSpacing(const std::string& name);
std::string timestepSpacingName(TimestepSpacing spacing);

// DDIM/DDPM integer timesteps, descending. `steps` in [1, numTrain]. Every value lies in
// [0, numTrain) (an offset pushing one outside is an error).
std::vector<int64_t> discreteTimesteps(TimestepSpacing spacing, int64_t numTrain, int64_t steps,
                                       int64_t stepsOffset);
// Euler's float grid (linspace not rounded), descending, as float32 values.
std::vector<float> eulerTimesteps(TimestepSpacing spacing, int64_t numTrain, int64_t steps,
                                  int64_t stepsOffset);

// Karras et al. 2022: sigmas from sigmaMax down to sigmaMin, uniform in sigma^(1/rho).
std::vector<double> karrasSigmas(double sigmaMin, double sigmaMax, int64_t steps, double rho = 7.0);
// Fractional training timestep of `sigma`, interpolating in the ascending log-sigma table
// (index = training timestep); clamped to [0, size - 1].
double sigmaToTimestep(double sigma, const std::vector<float>& logSigmas);

}  // namespace come::diffusion
