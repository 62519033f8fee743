#include "diffusion/timestep_spacing.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace come::diffusion {

TimestepSpacing parseTimestepSpacing(const std::string& name) {
    if (name == "linspace") return TimestepSpacing::Linspace;
    if (name == "leading") return TimestepSpacing::Leading;
    if (name == "trailing") return TimestepSpacing::Trailing;
    throw std::invalid_argument("unknown timestep spacing '" + name +
                                "' (expected linspace, leading or trailing)");
}

std::string timestepSpacingName(TimestepSpacing spacing) {
    switch (spacing) {
        case TimestepSpacing::Linspace:
            return "linspace";
        case TimestepSpacing::Leading:
            return "leading";
        case TimestepSpacing::Trailing:
            return "trailing";
    }
    return "?";
}

namespace {

void checkCounts(int64_t numTrain, int64_t steps) {
    if (numTrain < 2 || numTrain > 100000)
        throw std::invalid_argument("timesteps: numTrain must be in [2, 100000]");
    if (steps < 1 || steps > numTrain)
        throw std::invalid_argument("timesteps: steps must be in [1, " + std::to_string(numTrain) +
                                    "], got " + std::to_string(steps));
}

// numpy.linspace(start, stop, num) in float64: i * step + start, the last value exactly `stop`.
std::vector<double> numpyLinspace(double start, double stop, int64_t num) {
    std::vector<double> y(static_cast<size_t>(num));
    if (num == 1) {
        y[0] = start;
        return y;
    }
    const double step = (stop - start) / static_cast<double>(num - 1);
    for (int64_t i = 0; i < num; ++i)
        y[static_cast<size_t>(i)] = static_cast<double>(i) * step + start;
    y.back() = stop;
    return y;
}

// numpy.arange(start, 0, -step) for float64: start + i * ((start - step) - start).
std::vector<double> numpyArangeDown(double start, double step) {
    const double lengthExact = std::ceil(start / step);
    const auto length = static_cast<int64_t>(lengthExact);
    std::vector<double> y;
    if (length <= 0) return y;
    y.reserve(static_cast<size_t>(length));
    y.push_back(start);
    if (length == 1) return y;
    const double delta = (start - step) - start;
    for (int64_t i = 1; i < length; ++i) y.push_back(start + static_cast<double>(i) * delta);
    return y;
}

// np.round: half to even.
double roundHalfEven(double v) {
    return std::nearbyint(v);
}

// The grid as doubles (not yet rounded for linspace), descending.
std::vector<double> spacedGrid(TimestepSpacing spacing, int64_t numTrain, int64_t steps,
                               int64_t offset, bool roundLinspace) {
    checkCounts(numTrain, steps);
    std::vector<double> grid;
    switch (spacing) {
        case TimestepSpacing::Linspace: {
            grid = numpyLinspace(0.0, static_cast<double>(numTrain - 1), steps);
            if (roundLinspace)
                for (double& v : grid) v = roundHalfEven(v);
            std::reverse(grid.begin(), grid.end());
            break;
        }
        case TimestepSpacing::Leading: {
            const int64_t ratio = numTrain / steps;
            for (int64_t i = steps - 1; i >= 0; --i)
                grid.push_back(static_cast<double>(i * ratio + offset));
            break;
        }
        case TimestepSpacing::Trailing: {
            const double ratio = static_cast<double>(numTrain) / static_cast<double>(steps);
            for (double v : numpyArangeDown(static_cast<double>(numTrain), ratio))
                grid.push_back(roundHalfEven(v) - 1.0);
            // Floating rounding can make numpy's arange one element longer, ending at -1; a
            // negative timestep does not exist, so the grid keeps exactly `steps` entries.
            if (static_cast<int64_t>(grid.size()) > steps) grid.resize(static_cast<size_t>(steps));
            break;
        }
    }
    for (double v : grid)
        if (v < 0.0 || v > static_cast<double>(numTrain - 1))
            throw std::invalid_argument("timesteps: spacing " + timestepSpacingName(spacing) +
                                        " with offset " + std::to_string(offset) +
                                        " gives timestep " + std::to_string(v) + " outside [0, " +
                                        std::to_string(numTrain - 1) + "]");
    if (static_cast<int64_t>(grid.size()) != steps)
        throw std::invalid_argument("timesteps: spacing produced " + std::to_string(grid.size()) +
                                    " timesteps for " + std::to_string(steps) + " steps");
    return grid;
}

}  // namespace

std::vector<int64_t> discreteTimesteps(TimestepSpacing spacing, int64_t numTrain, int64_t steps,
                                       int64_t stepsOffset) {
    std::vector<int64_t> out;
    for (double v : spacedGrid(spacing, numTrain, steps, stepsOffset, true))
        out.push_back(static_cast<int64_t>(v));
    return out;
}

std::vector<float> eulerTimesteps(TimestepSpacing spacing, int64_t numTrain, int64_t steps,
                                  int64_t stepsOffset) {
    std::vector<float> out;
    for (double v : spacedGrid(spacing, numTrain, steps, stepsOffset, false))
        out.push_back(static_cast<float>(v));
    return out;
}

std::vector<double> karrasSigmas(double sigmaMin, double sigmaMax, int64_t steps, double rho) {
    if (steps < 1 || steps > 100000) throw std::invalid_argument("karrasSigmas: bad step count");
    if (!(sigmaMin > 0.0) || !(sigmaMax >= sigmaMin) || !std::isfinite(sigmaMax) || !(rho > 0.0))
        throw std::invalid_argument(
            "karrasSigmas: need 0 < sigmaMin <= sigmaMax < inf and rho > 0");
    const std::vector<double> ramp = numpyLinspace(0.0, 1.0, steps);
    const double minInvRho = std::pow(sigmaMin, 1.0 / rho);
    const double maxInvRho = std::pow(sigmaMax, 1.0 / rho);
    std::vector<double> sigmas;
    sigmas.reserve(ramp.size());
    for (double r : ramp) sigmas.push_back(std::pow(maxInvRho + r * (minInvRho - maxInvRho), rho));
    return sigmas;
}

double sigmaToTimestep(double sigma, const std::vector<float>& logSigmas) {
    if (logSigmas.size() < 2) throw std::invalid_argument("sigmaToTimestep: table too small");
    if (std::isnan(sigma)) throw std::invalid_argument("sigmaToTimestep: sigma is NaN");
    // numpy mixes a float64 scalar into float32 arrays here, so the comparisons and the
    // interpolation weight are float32; only the final blend is float64.
    const auto logSigma = static_cast<float>(std::log(std::max(sigma, 1e-10)));
    size_t low = 0;
    for (size_t j = 0; j < logSigmas.size(); ++j)
        if (logSigma - logSigmas[j] >= 0.0f) low = j;
    low = std::min(low, logSigmas.size() - 2);
    const float lo = logSigmas[low];
    const float hi = logSigmas[low + 1];
    float w = (lo - logSigma) / (lo - hi);
    w = std::clamp(w, 0.0f, 1.0f);
    return static_cast<double>(1.0f - w) * static_cast<double>(low) +
           static_cast<double>(w) * static_cast<double>(low + 1);
}

}  // namespace come::diffusion
