#include "tensor/module_state.hpp"

#include <set>
#include <stdexcept>

namespace come {

NamedTensors moduleState(const torch::nn::Module& module, const std::string& prefix) {
    NamedTensors out;
    for (const auto& p : module.named_parameters(/*recurse=*/true))
        out.emplace_back(prefix + p.key(), p.value().detach());
    for (const auto& b : module.named_buffers(/*recurse=*/true))
        out.emplace_back(prefix + b.key(), b.value().detach());
    return out;
}

void loadModuleState(torch::nn::Module& module, const std::map<std::string, torch::Tensor>& tensors,
                     const std::string& source, const std::string& prefix) {
    torch::NoGradGuard noGrad;
    std::set<std::string> used;
    auto assign = [&](const std::string& name, torch::Tensor& target) {
        const std::string key = prefix + name;
        auto it = tensors.find(key);
        if (it == tensors.end())
            throw std::runtime_error(source + ": tensor '" + key + "' is missing");
        const torch::Tensor& value = it->second;
        if (value.sizes() != target.sizes())
            throw std::runtime_error(source + ": tensor '" + key + "' has shape " +
                                     c10::str(value.sizes()) + ", the model expects " +
                                     c10::str(target.sizes()));
        if (!value.is_floating_point() && target.is_floating_point())
            throw std::runtime_error(source + ": tensor '" + key + "' is not floating point");
        target.copy_(value.to(target.dtype()));
        used.insert(key);
    };
    for (auto& p : module.named_parameters(true)) assign(p.key(), p.value());
    for (auto& b : module.named_buffers(true)) assign(b.key(), b.value());
    for (const auto& [name, value] : tensors) {
        if (name.rfind(prefix, 0) == 0 && !used.count(name))
            throw std::runtime_error(source + ": tensor '" + name + "' is not part of the model");
    }
}

namespace {

// Whether `from` fits inside `to` dimension by dimension (same rank).
bool fitsInside(const torch::Tensor& from, const torch::Tensor& to) {
    if (from.dim() != to.dim()) return false;
    for (int64_t d = 0; d < from.dim(); ++d)
        if (from.size(d) > to.size(d)) return false;
    return true;
}

std::vector<std::string> copyState(const torch::nn::Module& source, torch::nn::Module& target,
                                   bool widen) {
    torch::NoGradGuard noGrad;
    std::vector<std::string> missing;
    const auto parameters = source.named_parameters(true);
    for (auto& p : target.named_parameters(true)) {
        const torch::Tensor* from = parameters.find(p.key());
        if (from && from->sizes() == p.value().sizes()) {
            p.value().copy_(*from);
        } else if (from && widen && fitsInside(*from, p.value())) {
            torch::Tensor block = p.value();
            p.value().zero_();
            for (int64_t d = 0; d < from->dim(); ++d) block = block.narrow(d, 0, from->size(d));
            block.copy_(*from);
        } else {
            missing.push_back(p.key());
        }
    }
    const auto buffers = source.named_buffers(true);
    for (auto& b : target.named_buffers(true)) {
        const torch::Tensor* from = buffers.find(b.key());
        if (from && from->sizes() == b.value().sizes()) b.value().copy_(*from);
    }
    return missing;
}

}  // namespace

std::vector<std::string> copyMatchingState(const torch::nn::Module& source,
                                           torch::nn::Module& target) {
    return copyState(source, target, false);
}

std::vector<std::string> copyWideningState(const torch::nn::Module& source,
                                           torch::nn::Module& target) {
    return copyState(source, target, true);
}

}  // namespace come
