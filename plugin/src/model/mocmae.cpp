#include "model/mocmae.hpp"

#include "model/masks.hpp"

#include <cmath>
#include <stdexcept>

namespace come::model {

torch::Tensor sampleHiddenFrames(const torch::Tensor& frameMask, double ratio,
                                 std::optional<at::Generator> generator) {
    if (!(ratio >= 0.0 && ratio < 1.0))
        throw std::runtime_error("sampleHiddenFrames: ratio must be in [0, 1)");
    const auto options = torch::TensorOptions().dtype(torch::kFloat).device(frameMask.device());
    const torch::Tensor scores = generator ? torch::rand(frameMask.sizes(), *generator, options)
                                           : torch::rand(frameMask.sizes(), options);
    // Round half up (not half to even): the count is round(ratio * L) as documented.
    // Padded frames sort last; the rank of each frame among its clip's valid frames.
    const torch::Tensor keyed = scores.masked_fill(frameMask.logical_not(), 2.0);
    const torch::Tensor ranks = keyed.argsort(int64_t{1}, false).argsort(int64_t{1}, false);
    const torch::Tensor lengths = frameMask.sum(1).to(torch::kDouble);
    const torch::Tensor counts =
        torch::minimum(torch::floor(lengths * ratio + 0.5), (lengths - 1).clamp_min(0))
            .to(torch::kLong);
    return (ranks < counts.unsqueeze(1)) & frameMask;
}

MoCmaeImpl::MoCmaeImpl(const MoCmaeConfig& config) : config_(config) {
    validate(config_);
    encoder_ = register_module("encoder", MoCmaeEncoder(config_));
    decoder_ = register_module("decoder", MoCmaeDecoder(config_));
    maskToken_ = register_parameter("mask_token", torch::zeros({config_.inputDim}));
}

MoCmaeEncoding MoCmaeImpl::encode(const torch::Tensor& x, const torch::Tensor& frameMask) {
    return encoder_(x, frameMask);
}

torch::Tensor MoCmaeImpl::decode(const torch::Tensor& z, const torch::Tensor& latentMask,
                                 const torch::Tensor& frameMask) {
    return decoder_(z, latentMask, frameMask);
}

torch::Tensor MoCmaeImpl::applyMaskToken(const torch::Tensor& x,
                                         const torch::Tensor& hiddenFrames) const {
    const torch::Tensor token = maskToken_.to(x.scalar_type()).reshape({1, 1, -1});
    return torch::where(hiddenFrames.unsqueeze(2), token.expand_as(x), x);
}

MoCmaeBranch MoCmaeImpl::runBranch(const torch::Tensor& x, const torch::Tensor& frameMask,
                                   const std::optional<at::Generator>& generator) {
    MoCmaeBranch branch;
    branch.encoding = encoder_(x, frameMask);
    branch.latent = branch.encoding.mean;
    if (config_.variational && is_training()) {
        // Reparameterisation: z = mean + exp(logvar / 2) * eps.
        const auto& mean = branch.encoding.mean;
        const torch::Tensor eps = generator ? torch::randn(mean.sizes(), *generator, mean.options())
                                            : torch::randn(mean.sizes(), mean.options());
        branch.latent = maskTokens(mean + torch::exp(0.5 * branch.encoding.logVariance) * eps,
                                   branch.encoding.latentMask);
    }
    branch.reconstruction = decoder_(branch.latent, branch.encoding.latentMask, frameMask);
    return branch;
}

MoCmaeTrainOutput MoCmaeImpl::forwardTrain(const torch::Tensor& x, const torch::Tensor& frameMask,
                                           std::optional<at::Generator> generator) {
    checkMotionInput(config_, x, frameMask);
    MoCmaeTrainOutput out;
    out.full = runBranch(x, frameMask, generator);
    if (config_.useMasking) {
        out.hiddenFrames = sampleHiddenFrames(frameMask, config_.maskRatio, generator);
        out.masked = runBranch(applyMaskToken(x, out.hiddenFrames), frameMask, generator);
    } else {
        out.hiddenFrames = torch::zeros_like(frameMask);
        // "w/o MMM": the contrastive pair is the clip against itself under dropout.
        if (config_.useContrastive) out.masked = runBranch(x, frameMask, generator);
    }
    return out;
}

}  // namespace come::model
