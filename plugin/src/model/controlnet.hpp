#pragma once
// COME-ControlNet (as MotionLCM's): a trainable copy of a ccDIT's trunk (token and condition
// embeddings, blocks, skips; no output head) whose input tokens also receive an encoding of the
// control signal; each copied block's output passes through a zero-initialised linear layer and
// is added to the matching block output of the frozen ccDIT. At initialisation every residual is
// exactly zero, so the controlled ccDIT equals the plain one.
//
// Control signal (B, T, controlDim): pelvis x, y, z per frame in the clip's global frame, then a
// constrained-frame mask in {0, 1} as the last channel. Only the mask says which frames are
// constrained: values on unconstrained frames are multiplied by 0 before encoding.
#include "model/ccdit.hpp"
#include "model/config.hpp"

namespace come::model {

// Conv1D (controlDim -> hidden), then per layer a strided Conv1D (x1/2), SiLU, then Conv1D k=1 to
// the ccDIT width: (B, T, controlDim) -> (B, T / 2^layers, width), padded positions zeroed.
class ControlEncoderImpl : public torch::nn::Module {
  public:
    ControlEncoderImpl(const ControlNetConfig& config, int64_t width);
    torch::Tensor forward(const torch::Tensor& control, const torch::Tensor& latentMask);

  private:
    ControlNetConfig config_;
    torch::nn::Conv1d convIn_{nullptr}, proj_{nullptr};
    torch::nn::ModuleList down_{nullptr};
};
TORCH_MODULE(ControlEncoder);

// What stays fixed over a generation's steps: the trunk's prepared conditions and the encoded
// control signal.
struct ControlNetPrepared {
    CcditPrepared trunk;
    torch::Tensor controlTokens;  // (B, N, width)
    double scale = 1.0;
};

class ControlNetImpl : public torch::nn::Module {
  public:
    // A fresh ControlNet for a ccDIT of this configuration (trunk randomly initialised: call
    // copyFrom before training).
    ControlNetImpl(const CcditConfig& ccditConfig, const ControlNetConfig& config);

    // Copies the trunk weights of `source` (same configuration) into this ControlNet's trunk.
    void copyFrom(Ccdit source);

    // Same inputs as Ccdit::forward plus control (B, N * factor, controlDim); returns one
    // residual per block, multiplied by `scale`.
    ControlResiduals forward(const torch::Tensor& x, const torch::Tensor& t,
                             const torch::Tensor& sentence, const torch::Tensor& words,
                             const torch::Tensor& wordMask, const torch::Tensor& latentMask,
                             const torch::Tensor& control, double scale = 1.0);
    // forward() in two parts, as Ccdit's.
    ControlNetPrepared prepare(const torch::Tensor& sentence, const torch::Tensor& words,
                               const torch::Tensor& wordMask, const torch::Tensor& latentMask,
                               const torch::Tensor& control, double scale = 1.0);
    void precomputeTimesteps(ControlNetPrepared& prepared, const std::vector<double>& timesteps);
    ControlResiduals forward(const ControlNetPrepared& prepared, const torch::Tensor& x,
                             const torch::Tensor& t);

    const ControlNetConfig& config() const { return config_; }
    const CcditConfig& ccditConfig() const { return ccditConfig_; }

  private:
    CcditConfig ccditConfig_;
    ControlNetConfig config_;
    Ccdit trunk_{nullptr};
    ControlEncoder encoder_{nullptr};
    torch::nn::ModuleList zeroLinears_{nullptr};
};
TORCH_MODULE(ControlNet);

// A ControlNet initialised from `ccdit`'s weights (MotionLCM: the copy starts as the denoiser).
ControlNet makeControlNet(Ccdit ccdit, const ControlNetConfig& config);

// Builds the control signal (B, T, 4) from pelvis positions (B, T, 3) and a constrained-frame
// mask (B, T) bool.
torch::Tensor makeControlSignal(const torch::Tensor& pelvis, const torch::Tensor& constrained);

}  // namespace come::model
