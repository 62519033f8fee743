#include "train/optimizer.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace come::train {

void AdamWConfig::validate() const {
    auto check = [](bool ok, const char* field, const std::string& range) {
        if (!ok) throw std::runtime_error(std::string("AdamW: ") + field + " must be " + range);
    };
    check(std::isfinite(lr) && lr > 0.0 && lr <= 10.0, "lr", "in (0, 10]");
    check(std::isfinite(beta1) && beta1 >= 0.0 && beta1 < 1.0, "beta1", "in [0, 1)");
    check(std::isfinite(beta2) && beta2 >= 0.0 && beta2 < 1.0, "beta2", "in [0, 1)");
    check(std::isfinite(eps) && eps > 0.0 && eps < 1.0, "eps", "in (0, 1)");
    check(std::isfinite(weightDecay) && weightDecay >= 0.0 && weightDecay <= 10.0, "weight_decay",
          "in [0, 10]");
}

NamedTensors trainableParameters(const torch::nn::Module& module) {
    NamedTensors out;
    for (const auto& item : module.named_parameters(/*recurse=*/true))
        if (item.value().requires_grad()) out.emplace_back(item.key(), item.value());
    return out;
}

std::unique_ptr<torch::optim::AdamW> makeAdamW(const NamedTensors& params,
                                               const AdamWConfig& config) {
    config.validate();
    std::vector<torch::Tensor> matrices, vectors;
    for (const auto& [name, p] : params) (p.dim() >= 2 ? matrices : vectors).push_back(p);
    auto options = [&](double decay) {
        torch::optim::AdamWOptions o(config.lr);
        o.betas(std::make_tuple(config.beta1, config.beta2));
        o.eps(config.eps);
        o.weight_decay(decay);
        return o;
    };
    std::vector<torch::optim::OptimizerParamGroup> groups;
    // Both groups always exist (possibly empty) so that the group layout is a fixed function
    // of the configuration.
    groups.emplace_back(matrices,
                        std::make_unique<torch::optim::AdamWOptions>(options(config.weightDecay)));
    groups.emplace_back(vectors, std::make_unique<torch::optim::AdamWOptions>(
                                     options(config.decayVectors ? config.weightDecay : 0.0)));
    return std::make_unique<torch::optim::AdamW>(std::move(groups), options(config.weightDecay));
}

void setLearningRate(torch::optim::Optimizer& optimizer, double lr) {
    for (auto& group : optimizer.param_groups()) group.options().set_lr(lr);
}

double clipGradNorm(const std::vector<torch::Tensor>& params, double maxNorm) {
    torch::NoGradGuard noGrad;
    std::vector<torch::Tensor> squares;
    for (const auto& p : params)
        if (p.grad().defined()) squares.push_back(p.grad().to(torch::kDouble).pow(2).sum());
    if (squares.empty()) return 0.0;
    // Accumulated in double: the norm decides clipping, so it should not depend on summation
    // order noise.
    const double norm = std::sqrt(torch::stack(squares).sum().item<double>());
    if (!std::isfinite(norm) || maxNorm <= 0.0 || norm <= maxNorm) return norm;
    const double scale = maxNorm / (norm + 1e-6);
    for (const auto& p : params)
        if (p.grad().defined()) p.grad().mul_(scale);
    return norm;
}

}  // namespace come::train
