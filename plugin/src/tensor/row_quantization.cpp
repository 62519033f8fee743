#include "tensor/row_quantization.hpp"

#include <stdexcept>

namespace come {

NamedTensors quantizeRows(const NamedTensors& tensors, int64_t minElements) {
    NamedTensors out;
    for (const auto& [name, tensor] : tensors) {
        const auto t = tensor.detach().to(torch::kCPU).contiguous();
        if (!t.is_floating_point()) {
            out.emplace_back(name, t);
            continue;
        }
        if (t.dim() < 2 || t.numel() < minElements) {
            out.emplace_back(name, t.to(torch::kFloat16));
            continue;
        }
        const auto rows = t.to(torch::kFloat32).reshape({t.size(0), -1});
        // A zero row keeps scale 1 (its values quantise to 0 either way).
        auto scale = rows.abs().amax(1) / 127.0;
        scale = torch::where(scale > 0, scale, torch::ones_like(scale));
        const auto q = (rows / scale.unsqueeze(1)).round().clamp(-127, 127).to(torch::kInt8);
        out.emplace_back(name, q.reshape(t.sizes()));
        out.emplace_back(name + kRowScaleSuffix, scale.contiguous());
    }
    return out;
}

std::map<std::string, torch::Tensor> dequantizeRows(std::map<std::string, torch::Tensor> tensors,
                                                    const std::string& source) {
    const std::string suffix = kRowScaleSuffix;
    std::vector<std::string> scales;
    for (const auto& [name, t] : tensors)
        if (name.size() > suffix.size() &&
            name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0)
            scales.push_back(name);
    for (const std::string& scaleName : scales) {
        const std::string name = scaleName.substr(0, scaleName.size() - suffix.size());
        const auto it = tensors.find(name);
        const std::string where = source + ": tensor '" + name + "'";
        if (it == tensors.end())
            throw std::runtime_error(where + ": row scales without the quantised tensor");
        const torch::Tensor q = it->second, scale = tensors.at(scaleName).to(torch::kFloat32);
        if (q.scalar_type() != torch::kInt8 || q.dim() < 2)
            throw std::runtime_error(where + ": row scales need an int8 tensor of rank >= 2");
        if (scale.dim() != 1 || scale.size(0) != q.size(0))
            throw std::runtime_error(where + ": " + std::to_string(scale.numel()) +
                                     " row scales for " + std::to_string(q.size(0)) + " rows");
        if (!torch::isfinite(scale).all().item<bool>())
            throw std::runtime_error(where + ": non-finite row scale");
        const auto rows = q.reshape({q.size(0), -1}).to(torch::kFloat32) * scale.unsqueeze(1);
        it->second = rows.reshape(q.sizes()).contiguous();
        tensors.erase(scaleName);
    }
    return tensors;
}

}  // namespace come
