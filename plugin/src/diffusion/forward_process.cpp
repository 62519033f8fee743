#include "diffusion/forward_process.hpp"

#include <stdexcept>

namespace come::diffusion {

PredictionType parsePredictionType(const std::string& name) {
    if (name == "v" || name == "v_prediction") return PredictionType::V;
    if (name == "epsilon" || name == "eps") return PredictionType::Epsilon;
    if (name == "x0" || name == "sample") return PredictionType::Sample;
    throw std::invalid_argument("unknown prediction type '" + name +
                                "' (expected v, epsilon or x0)");
}

std::string predictionTypeName(PredictionType type) {
    switch (type) {
        case PredictionType::V:
            return "v";
        case PredictionType::Epsilon:
            return "epsilon";
        case PredictionType::Sample:
            return "x0";
    }
    return "?";
}

AlphaSigma alphaSigma(const NoiseSchedule& schedule, const torch::Tensor& timesteps,
                      const torch::Tensor& like) {
    if (!timesteps.defined() || timesteps.dim() != 1 || !like.defined() || like.dim() < 1 ||
        timesteps.size(0) != like.size(0))
        throw std::invalid_argument("alphaSigma: timesteps must have shape [B] matching the batch");
    if (at::isFloatingType(timesteps.scalar_type()) || timesteps.scalar_type() == torch::kBool)
        throw std::invalid_argument("alphaSigma: timesteps must be integers");
    const torch::Tensor t = timesteps.to(torch::kCPU, torch::kLong);
    if (t.numel() > 0 &&
        (t.min().item<int64_t>() < 0 || t.max().item<int64_t>() >= schedule.size()))
        throw std::out_of_range("alphaSigma: timestep outside [0, " +
                                std::to_string(schedule.size()) + ")");
    // As diffusers' add_noise: alpha_bar cast to the sample's dtype first, then the roots.
    const torch::Tensor ac = schedule.alphasCumprod().index_select(0, t).to(like.scalar_type());
    std::vector<int64_t> shape(static_cast<size_t>(like.dim()), 1);
    shape[0] = like.size(0);
    return {torch::pow(ac, 0.5).view(shape).to(like.device()),
            torch::pow(1 - ac, 0.5).view(shape).to(like.device())};
}

namespace {
void checkSameShape(const torch::Tensor& a, const torch::Tensor& b, const char* what) {
    if (!a.defined() || !b.defined() || a.sizes() != b.sizes())
        throw std::invalid_argument(std::string(what) + ": x0 and noise must have the same shape");
}
}  // namespace

torch::Tensor qSample(const NoiseSchedule& schedule, const torch::Tensor& x0,
                      const torch::Tensor& noise, const torch::Tensor& timesteps) {
    checkSameShape(x0, noise, "qSample");
    const AlphaSigma c = alphaSigma(schedule, timesteps, x0);
    return c.alpha * x0 + c.sigma * noise;
}

torch::Tensor velocity(const NoiseSchedule& schedule, const torch::Tensor& x0,
                       const torch::Tensor& noise, const torch::Tensor& timesteps) {
    checkSameShape(x0, noise, "velocity");
    const AlphaSigma c = alphaSigma(schedule, timesteps, x0);
    return c.alpha * noise - c.sigma * x0;
}

torch::Tensor trainingTarget(PredictionType type, const NoiseSchedule& schedule,
                             const torch::Tensor& x0, const torch::Tensor& noise,
                             const torch::Tensor& timesteps) {
    switch (type) {
        case PredictionType::V:
            return velocity(schedule, x0, noise, timesteps);
        case PredictionType::Epsilon:
            checkSameShape(x0, noise, "trainingTarget");
            return noise;
        case PredictionType::Sample:
            checkSameShape(x0, noise, "trainingTarget");
            return x0;
    }
    throw std::invalid_argument("trainingTarget: bad prediction type");
}

torch::Tensor convertPrediction(PredictionType from, PredictionType to,
                                const torch::Tensor& prediction, const torch::Tensor& xt,
                                const AlphaSigma& c) {
    if (!prediction.defined() || !xt.defined() || prediction.sizes() != xt.sizes())
        throw std::invalid_argument(
            "convertPrediction: prediction and x_t must have the same shape");
    if (from == to) return prediction;
    // With alpha^2 + sigma^2 = 1: x_t = alpha x0 + sigma eps and v = alpha eps - sigma x0, so
    // x0 = alpha x_t - sigma v and eps = sigma x_t + alpha v.
    torch::Tensor x0, eps;
    switch (from) {
        case PredictionType::V:
            x0 = c.alpha * xt - c.sigma * prediction;
            eps = c.sigma * xt + c.alpha * prediction;
            break;
        case PredictionType::Epsilon:
            eps = prediction;
            x0 = (xt - c.sigma * eps) / c.alpha;
            break;
        case PredictionType::Sample:
            x0 = prediction;
            eps = (xt - c.alpha * x0) / c.sigma;
            break;
    }
    switch (to) {
        case PredictionType::Sample:
            return x0;
        case PredictionType::Epsilon:
            return eps;
        case PredictionType::V:
            return c.alpha * eps - c.sigma * x0;
    }
    throw std::invalid_argument("convertPrediction: bad prediction type");
}

}  // namespace come::diffusion
