#include "diffusion/guidance.hpp"

#include <cmath>
#include <stdexcept>

namespace come::diffusion {

torch::Tensor combineGuidance(const torch::Tensor& conditional, const torch::Tensor& unconditional,
                              double scale) {
    if (!conditional.defined() || !unconditional.defined() ||
        conditional.sizes() != unconditional.sizes())
        throw std::invalid_argument("guidance: conditional and unconditional shapes differ");
    return unconditional + (conditional - unconditional) * scale;
}

Denoiser guided(BatchedModel model, double scale) {
    if (!model) throw std::invalid_argument("guidance: no model given");
    if (!std::isfinite(scale)) throw std::invalid_argument("guidance: scale must be finite");
    return [model = std::move(model), scale](const torch::Tensor& x, const torch::Tensor& t) {
        const int64_t batch = x.size(0);
        const torch::Tensor out = model(torch::cat({x, x}, 0), torch::cat({t, t}, 0));
        if (!out.defined() || out.dim() != x.dim() || out.size(0) != 2 * batch)
            throw std::runtime_error("guidance: the batched model must return 2B rows");
        return combineGuidance(out.narrow(0, 0, batch), out.narrow(0, batch, batch), scale);
    };
}

}  // namespace come::diffusion
