#pragma once
// The training noise schedule: betas, alphas and their cumulative product, built exactly as
// diffusers builds them (float32 tensors, same operation order), so that samplers and training
// agree bit for bit with the reference. Default: 1000 "scaled_linear" steps 0.00085 -> 0.012,
// rescaled to zero terminal SNR (Lin et al. 2024).
#include <torch/torch.h>

#include <cstdint>
#include <string>
#include <vector>

namespace come::diffusion {

enum class BetaSchedule { Linear, ScaledLinear };

BetaSchedule parseBetaSchedule(const std::string& name);  // "linear", "scaled_linear"
std::string betaScheduleName(BetaSchedule schedule);

struct NoiseScheduleConfig {
    int64_t numTrainTimesteps = 1000;
    double betaStart = 0.00085;
    double betaEnd = 0.012;
    BetaSchedule betaSchedule = BetaSchedule::ScaledLinear;
    bool zeroTerminalSnr = true;

    // Throws std::invalid_argument naming the field.
    void validate() const;
};

class NoiseSchedule {
  public:
    explicit NoiseSchedule(const NoiseScheduleConfig& config = {});

    const NoiseScheduleConfig& config() const { return config_; }
    int64_t size() const { return config_.numTrainTimesteps; }

    // All float32 CPU tensors of length size().
    const torch::Tensor& betasBeforeRescale() const { return betasBeforeRescale_; }
    const torch::Tensor& betas() const { return betas_; }
    const torch::Tensor& alphas() const { return alphas_; }
    // Cumulative product; with zero terminal SNR the last entry is exactly 0 (DDPM/DDIM use this).
    const torch::Tensor& alphasCumprod() const { return alphasCumprod_; }
    // The same, but a zero last entry replaced by 2^-24 as diffusers' DPM-Solver and Euler do, so
    // the largest sigma stays finite.
    const torch::Tensor& alphasCumprodTerminalFloor() const { return alphasCumprodFloor_; }

    float alphaBar(int64_t t) const;  // alphasCumprod()[t]
    double alpha(int64_t t) const;    // sqrt(alpha_bar)
    double sigma(int64_t t) const;    // sqrt(1 - alpha_bar)
    double snr(int64_t t) const;      // alpha_bar / (1 - alpha_bar), 0 at a zero-SNR end
    // SNR of every timestep in float64 from the float32 alpha_bar (index = timestep).
    torch::Tensor snrTable() const;
    // diffusers' training helper compute_snr: (sqrt(ac) / sqrt(1 - ac))^2 in float32.
    torch::Tensor snrTableFloat32() const;
    // Karras training sigmas sqrt((1 - ac) / ac) on the floored table (float32), and their logs
    // (float32, rounded from a float64 log): the tables sigma <-> timestep interpolation uses.
    const std::vector<float>& trainSigmas() const { return trainSigmas_; }
    const std::vector<float>& trainLogSigmas() const { return trainLogSigmas_; }

  private:
    void checkTimestep(int64_t t) const;

    NoiseScheduleConfig config_;
    torch::Tensor betasBeforeRescale_, betas_, alphas_, alphasCumprod_, alphasCumprodFloor_;
    std::vector<float> alphaBar_;
    std::vector<float> trainSigmas_, trainLogSigmas_;
};

// Lin et al. 2024, as diffusers' rescale_zero_terminal_snr: shifts and scales sqrt(alpha_bar) so
// its last value is 0 and its first is kept; returns the new betas (float32 in, float32 out).
torch::Tensor rescaleZeroTerminalSnr(const torch::Tensor& betas);

}  // namespace come::diffusion
