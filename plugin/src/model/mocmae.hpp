#pragma once
// MoCMAE: the masked contrastive motion autoencoder (paper Sec. 4.1). One encoder and one decoder
// shared by two branches: the full clip, and the same clip with a fraction of its valid frames
// replaced by a learned mask token (masked motion modelling). The pooled latents of the two
// branches are aligned by InfoNCE (see mocmae_loss.hpp).
//
// Mask token choice: a learned 263-dim vector initialised to zeros (the mean pose in normalised
// feature space, so training starts from "mean-filling"), rather than fixed zeros, so the encoder
// can tell masked frames from genuinely average ones.
#include "model/config.hpp"
#include "model/mocmae_decoder.hpp"
#include "model/mocmae_encoder.hpp"

#include <optional>

namespace come::model {

struct MoCmaeBranch {
    MoCmaeEncoding encoding;       // mean / log-variance / latent mask
    torch::Tensor latent;          // what the decoder saw: the mean, or a sample (variational)
    torch::Tensor reconstruction;  // (B, T, inputDim)
};

struct MoCmaeTrainOutput {
    MoCmaeBranch full;
    std::optional<MoCmaeBranch> masked;  // absent when neither masking nor contrast is on
    torch::Tensor hiddenFrames;          // (B, T) bool: frames the masked branch saw as the token
};

class MoCmaeImpl : public torch::nn::Module {
  public:
    explicit MoCmaeImpl(const MoCmaeConfig& config);

    // Deterministic encoding: the latent the diffusion model learns (the mean for MoCMVAE).
    MoCmaeEncoding encode(const torch::Tensor& x, const torch::Tensor& frameMask);
    torch::Tensor decode(const torch::Tensor& z, const torch::Tensor& latentMask,
                         const torch::Tensor& frameMask = {});

    // Both branches for one training step. `generator` (optional) drives the frame masking and
    // the variational sampling, for reproducible runs.
    MoCmaeTrainOutput forwardTrain(const torch::Tensor& x, const torch::Tensor& frameMask,
                                   std::optional<at::Generator> generator = std::nullopt);

    // x with the hidden frames replaced by the mask token.
    torch::Tensor applyMaskToken(const torch::Tensor& x, const torch::Tensor& hiddenFrames) const;

    const MoCmaeConfig& config() const { return config_; }
    MoCmaeEncoder encoder() const { return encoder_; }
    MoCmaeDecoder decoder() const { return decoder_; }

  private:
    MoCmaeBranch runBranch(const torch::Tensor& x, const torch::Tensor& frameMask,
                           const std::optional<at::Generator>& generator);

    MoCmaeConfig config_;
    MoCmaeEncoder encoder_{nullptr};
    MoCmaeDecoder decoder_{nullptr};
    torch::Tensor maskToken_;
};
TORCH_MODULE(MoCmae);

// Chooses round(ratio * L_i) of the L_i valid frames of each clip, uniformly at random (at least
// one frame stays visible). frameMask (B, T) bool -> hidden (B, T) bool, a subset of frameMask.
torch::Tensor sampleHiddenFrames(const torch::Tensor& frameMask, double ratio,
                                 std::optional<at::Generator> generator = std::nullopt);

}  // namespace come::model
