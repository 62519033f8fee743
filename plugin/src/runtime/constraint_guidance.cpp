#include "runtime/constraint_guidance.hpp"

#include <stdexcept>

#include "come/skeleton/humanml3d.hpp"
#include "model/root_trajectory.hpp"
#include "runtime/latent_codec.hpp"

namespace come {

namespace {

// A copy autograd may record (tensors made under InferenceMode may not be saved for backward).
torch::Tensor autogradCopy(const torch::Tensor& t) {
    return t.defined() ? t.clone() : t;
}

void checkPair(const torch::Tensor& positions, const torch::Tensor& weights, int64_t batch,
               int64_t frames) {
    if (!positions.defined() && !weights.defined()) return;
    const std::vector<int64_t> shape{batch, frames, kNumJoints, 3};
    if (positions.sizes() != torch::IntArrayRef(shape) ||
        weights.sizes() != torch::IntArrayRef(shape))
        throw std::invalid_argument("joint targets must be (B, T, 22, 3) like the clips");
}

void checkTargets(const JointTargets& targets, int64_t batch, int64_t frames) {
    checkPair(targets.positions, targets.weights, batch, frames);
    checkPair(targets.bodyPositions, targets.bodyWeights, batch, frames);
}

bool anyWeight(const torch::Tensor& weights) {
    return weights.defined() && (weights > 0).any().item<bool>();
}

// Weighted squared distances summed per clip, and the weights' sum.
std::pair<torch::Tensor, torch::Tensor> weightedSquares(const torch::Tensor& joints,
                                                        const torch::Tensor& positions,
                                                        const torch::Tensor& weights) {
    const auto w = weights.to(joints.device(), joints.scalar_type());
    const auto d = joints - positions.to(joints.device(), joints.scalar_type());
    return {(w * d * d).sum({1, 2, 3}), w.sum({1, 2, 3})};
}

}  // namespace

bool JointTargets::empty() const {
    return !anyWeight(weights) && !anyWeight(bodyWeights);
}

torch::Tensor bodyJointsFromFeatures(const torch::Tensor& features) {
    if (features.dim() != 3 || features.size(2) != kFeatureDim)
        throw std::invalid_argument("bodyJointsFromFeatures: expected (B, T, 263) features");
    const int64_t batch = features.size(0), frames = features.size(1);
    const auto height = features.narrow(2, columns::kRootHeight, 1);
    const auto zero = torch::zeros_like(height);
    const auto pelvis = torch::cat({zero, height, zero}, 2).unsqueeze(2);
    const auto ric = features.narrow(2, columns::kJointPositions, 3 * (kNumJoints - 1))
                         .reshape({batch, frames, kNumJoints - 1, 3});
    return torch::cat({pelvis, ric}, 2);
}

torch::Tensor targetError(const torch::Tensor& features, const JointTargets& targets) {
    torch::Tensor total = torch::zeros({features.size(0)}, features.options());
    torch::Tensor weight = total.clone();
    if (targets.weights.defined()) {
        const auto [sum, w] = weightedSquares(model::jointPositionsFromFeatures(features),
                                              targets.positions, targets.weights);
        total = total + sum;
        weight = weight + w;
    }
    if (targets.bodyWeights.defined()) {
        const auto [sum, w] = weightedSquares(bodyJointsFromFeatures(features),
                                              targets.bodyPositions, targets.bodyWeights);
        total = total + sum;
        weight = weight + w;
    }
    return total / weight.clamp_min(1e-12);
}

torch::Tensor moveTowardTargets(const LatentDecoder& decode, const torch::Tensor& z0,
                                const JointTargets& targets, const GuidanceSettings& settings,
                                int iterations) {
    if (settings.strength <= 0.0f || iterations < 1 || targets.empty()) return z0;
    c10::InferenceMode off(false);
    torch::AutoGradMode gradients(true);
    const JointTargets t{autogradCopy(targets.positions), autogradCopy(targets.weights),
                         autogradCopy(targets.bodyPositions), autogradCopy(targets.bodyWeights)};
    torch::Tensor active = torch::zeros({z0.size(0)}, torch::kBool).to(z0.device());
    for (const auto* w : {&t.weights, &t.bodyWeights})
        if (w->defined()) active = active | (*w > 0).flatten(1).any(1).to(z0.device());
    const double elements = double(z0[0].numel());
    torch::Tensor z = autogradCopy(z0).detach();
    for (int k = 0; k < iterations; ++k) {
        z.set_requires_grad(true);
        const torch::Tensor features = decode(z);
        if (k == 0) checkTargets(t, z0.size(0), features.size(1));
        const torch::Tensor error = targetError(features, t);  // (B)
        if (settings.tolerance > 0.0f) {
            active = active & (error.detach() > settings.tolerance * settings.tolerance);
            if (!active.any().item<bool>()) break;
        }
        const torch::Tensor g = torch::autograd::grad({error.sum()}, {z})[0];
        torch::NoGradGuard noGrad;
        // Polyak: error / |g|^2 along -g reaches zero error to first order.
        const torch::Tensor g2 = (g * g).sum({1, 2}).clamp_min(1e-20);
        torch::Tensor scale = settings.strength * error.detach() / g2;
        // The cap on the step's root mean square: |step| = scale |g|.
        const torch::Tensor cap = settings.maxStep * std::sqrt(elements) / g2.sqrt();
        scale = torch::minimum(scale, cap) * active.to(scale.scalar_type());
        z = (z - scale.view({-1, 1, 1}) * g).detach();
    }
    return z;
}

LatentDecoder maskedDecoder(const LoadedModel& model, const torch::Tensor& latentMask,
                            const torch::Tensor& frameMask) {
    torch::Tensor lm, fm;
    {
        c10::InferenceMode off(false);
        lm = autogradCopy(latentMask);
        fm = autogradCopy(frameMask);
    }
    return [&model, lm, fm](const torch::Tensor& z) { return decodeLatents(model, z, lm, fm); };
}

torch::Tensor moveTowardTargets(const LoadedModel& model, const torch::Tensor& z0,
                                const JointTargets& targets, const torch::Tensor& latentMask,
                                const torch::Tensor& frameMask, const GuidanceSettings& settings,
                                int iterations) {
    if (settings.strength <= 0.0f || iterations < 1 || targets.empty()) return z0;
    return moveTowardTargets(maskedDecoder(model, latentMask, frameMask), z0, targets, settings,
                             iterations);
}

diffusion::Denoiser guideTowardTargets(diffusion::Denoiser denoiser, const LoadedModel& model,
                                       LatentDecoder decode, const JointTargets& targets,
                                       diffusion::PredictionType prediction,
                                       const GuidanceSettings& settings) {
    if (settings.strength <= 0.0f || settings.iterations < 1 || targets.empty()) return denoiser;
    auto schedule = std::make_shared<diffusion::NoiseSchedule>(model.manifest.schedule);
    return [=](const torch::Tensor& x, const torch::Tensor& t) {
        const torch::Tensor out = denoiser(x, t);
        // Euler's timesteps are fractional; the nearest one's coefficients convert both ways,
        // so an unmoved prediction comes back unchanged.
        const auto c = diffusion::alphaSigma(*schedule, t.round().to(torch::kLong), x);
        // An epsilon prediction says nothing about x0 at a zero-SNR end.
        if (prediction == diffusion::PredictionType::Epsilon &&
            (c.alpha.abs() < 1e-4).any().item<bool>())
            return out;
        const torch::Tensor x0 =
            diffusion::convertPrediction(prediction, diffusion::PredictionType::Sample, out, x, c);
        const torch::Tensor moved =
            moveTowardTargets(decode, x0, targets, settings, settings.iterations);
        return diffusion::convertPrediction(diffusion::PredictionType::Sample, prediction,
                                            moved.to(out.scalar_type()), x, c);
    };
}

diffusion::Denoiser guideTowardTargets(diffusion::Denoiser denoiser, const LoadedModel& model,
                                       const JointTargets& targets, const torch::Tensor& latentMask,
                                       const torch::Tensor& frameMask,
                                       diffusion::PredictionType prediction,
                                       const GuidanceSettings& settings) {
    if (settings.strength <= 0.0f || settings.iterations < 1 || targets.empty()) return denoiser;
    checkTargets(targets, latentMask.size(0), frameMask.size(1));
    return guideTowardTargets(std::move(denoiser), model,
                              maskedDecoder(model, latentMask, frameMask), targets, prediction,
                              settings);
}

}  // namespace come
