#include "train/ema.hpp"

#include <cmath>
#include <stdexcept>

namespace come::train {

Ema::Ema(const NamedTensors& params, double decay) : params_(params), decay_(decay) {
    if (!std::isfinite(decay) || decay < 0.0 || decay >= 1.0)
        throw std::runtime_error("EMA: decay " + std::to_string(decay) + " must be in [0, 1)");
    torch::NoGradGuard noGrad;
    for (const auto& [name, p] : params_) shadow_.emplace_back(name, p.detach().clone());
}

void Ema::update() {
    torch::NoGradGuard noGrad;
    for (size_t i = 0; i < params_.size(); ++i)
        shadow_[i].second.mul_(decay_).add_(params_[i].second.detach(), 1.0 - decay_);
}

void Ema::load(const std::map<std::string, torch::Tensor>& tensors, const std::string& source) {
    if (tensors.size() != shadow_.size())
        throw std::runtime_error(source + ": EMA holds " + std::to_string(tensors.size()) +
                                 " tensors, the model has " + std::to_string(shadow_.size()) +
                                 " trainable parameters");
    torch::NoGradGuard noGrad;
    for (auto& [name, s] : shadow_) {
        auto it = tensors.find(name);
        if (it == tensors.end()) throw std::runtime_error(source + ": EMA lacks " + name);
        if (it->second.sizes() != s.sizes())
            throw std::runtime_error(source + ": EMA tensor " + name + " has shape " +
                                     c10::str(it->second.sizes()) + ", expected " +
                                     c10::str(s.sizes()));
        s.copy_(it->second);
    }
}

Ema::Applied::Applied(Ema& ema) : ema_(ema) {
    torch::NoGradGuard noGrad;
    for (size_t i = 0; i < ema_.params_.size(); ++i) {
        auto& p = ema_.params_[i].second;
        backup_.push_back(p.detach().clone());
        p.detach().copy_(ema_.shadow_[i].second);
    }
}

Ema::Applied::~Applied() {
    torch::NoGradGuard noGrad;
    for (size_t i = 0; i < backup_.size(); ++i) ema_.params_[i].second.detach().copy_(backup_[i]);
}

}  // namespace come::train
