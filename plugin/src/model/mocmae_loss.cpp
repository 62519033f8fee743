#include "model/mocmae_loss.hpp"

#include "model/masks.hpp"

namespace come::model {

torch::Tensor maskedSmoothL1(const torch::Tensor& a, const torch::Tensor& b,
                             const torch::Tensor& mask, double beta) {
    const torch::Tensor elementwise = torch::nn::functional::smooth_l1_loss(
        a, b, torch::nn::functional::SmoothL1LossFuncOptions().reduction(torch::kNone).beta(beta));
    const torch::Tensor m = mask.unsqueeze(2).to(a.scalar_type());
    const torch::Tensor count = m.sum() * a.size(2);
    return (elementwise * m).sum() / count.clamp_min(1.0);
}

torch::Tensor maskedVelocitySmoothL1(const torch::Tensor& a, const torch::Tensor& b,
                                     const torch::Tensor& mask, double beta) {
    const int64_t t = a.size(1);
    if (t < 2) return torch::zeros({}, a.options());
    const auto diff = [t](const torch::Tensor& x) {
        return x.slice(1, 1, t) - x.slice(1, 0, t - 1);
    };
    const torch::Tensor pairMask = mask.slice(1, 1, t) & mask.slice(1, 0, t - 1);
    return maskedSmoothL1(diff(a), diff(b), pairMask, beta);
}

torch::Tensor infoNce(const torch::Tensor& pooledMasked, const torch::Tensor& pooledFull,
                      double temperature) {
    const auto normalize = [](const torch::Tensor& x) {
        return torch::nn::functional::normalize(
            x, torch::nn::functional::NormalizeFuncOptions().dim(1).eps(1e-8));
    };
    const torch::Tensor logits =
        torch::matmul(normalize(pooledMasked), normalize(pooledFull).t()) / temperature;
    const torch::Tensor labels = torch::arange(
        logits.size(0), torch::TensorOptions().dtype(torch::kLong).device(logits.device()));
    return 0.5 * (torch::nn::functional::cross_entropy(logits, labels) +
                  torch::nn::functional::cross_entropy(logits.t(), labels));
}

torch::Tensor maskedKl(const torch::Tensor& mean, const torch::Tensor& logVariance,
                       const torch::Tensor& mask) {
    const torch::Tensor elementwise =
        0.5 * (mean.pow(2) + torch::exp(logVariance) - 1.0 - logVariance);
    const torch::Tensor m = mask.unsqueeze(2).to(mean.scalar_type());
    return (elementwise * m).sum() / (m.sum() * mean.size(2)).clamp_min(1.0);
}

MoCmaeLosses mocmaeLoss(const MoCmaeConfig& config, const torch::Tensor& x,
                        const torch::Tensor& frameMask, const MoCmaeTrainOutput& output) {
    const double beta = config.smoothL1Beta;
    const torch::Tensor zero = torch::zeros({}, x.options());
    MoCmaeLosses l;
    l.reconstruction = maskedSmoothL1(output.full.reconstruction, x, frameMask, beta);
    l.velocity = maskedVelocitySmoothL1(output.full.reconstruction, x, frameMask, beta);
    l.total = l.reconstruction + config.velocityWeight * l.velocity;
    l.maskedReconstruction = zero;
    l.maskedVelocity = zero;
    l.contrastive = zero;
    l.kl = zero;
    if (output.masked) {
        const MoCmaeBranch& m = *output.masked;
        if (config.useMasking) {
            l.maskedReconstruction = maskedSmoothL1(m.reconstruction, x, frameMask, beta);
            l.maskedVelocity = maskedVelocitySmoothL1(m.reconstruction, x, frameMask, beta);
            l.total =
                l.total + config.maskedReconstructionWeight *
                              (l.maskedReconstruction + config.velocityWeight * l.maskedVelocity);
        }
        if (config.useContrastive) {
            // Pool the deterministic means: the contrast shapes the latent the diffusion sees.
            const torch::Tensor pm = maskedMeanTokens(m.encoding.mean, m.encoding.latentMask);
            const torch::Tensor pf =
                maskedMeanTokens(output.full.encoding.mean, output.full.encoding.latentMask);
            l.contrastive = infoNce(pm, pf, config.temperature);
            l.total = l.total + config.contrastiveWeight * l.contrastive;
        }
    }
    if (config.variational) {
        l.kl = maskedKl(output.full.encoding.mean, output.full.encoding.logVariance,
                        output.full.encoding.latentMask);
        l.total = l.total + config.klWeight * l.kl;
    }
    return l;
}

}  // namespace come::model
