#include "model/parallel_linear.hpp"

#include <ATen/Parallel.h>

#include <algorithm>

namespace come::model {
namespace {

constexpr int64_t kMaxSplitRows = 1024;  // beyond, the BLAS's own threading does as well
constexpr int64_t kColumnAlign = 16;     // whole SIMD blocks per thread

bool splitPays(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias) {
    if (torch::GradMode::is_enabled() || at::get_num_threads() < 2 || at::in_parallel_region())
        return false;
    if (!x.is_cpu() || x.scalar_type() != torch::kFloat || weight.scalar_type() != torch::kFloat ||
        !bias.defined() || weight.dim() != 2 || x.dim() < 2)
        return false;
    const int64_t rows = x.numel() / std::max<int64_t>(1, x.size(-1));
    return rows >= 1 && rows <= kMaxSplitRows && weight.size(0) >= 2 * kColumnAlign;
}

}  // namespace

torch::Tensor linear(const torch::Tensor& x, const torch::Tensor& weight,
                     const torch::Tensor& bias) {
    if (!splitPays(x, weight, bias)) return torch::linear(x, weight, bias);
    const int64_t in = x.size(-1), out = weight.size(0);
    if (weight.size(1) != in) return torch::linear(x, weight, bias);  // its error message
    const torch::Tensor x2 = x.reshape({-1, in});
    torch::Tensor result = torch::empty({x2.size(0), out}, x.options());
    const int64_t parts = std::min<int64_t>(at::get_num_threads(), out / kColumnAlign);
    const int64_t width =
        ((out + parts - 1) / parts + kColumnAlign - 1) / kColumnAlign * kColumnAlign;
    // The workers do not inherit the caller's thread-local autograd state: set it again.
    const bool inference = c10::InferenceMode::is_enabled();
    at::parallel_for(0, parts, 1, [&](int64_t begin, int64_t end) {
        c10::InferenceMode mode(inference);
        torch::NoGradGuard noGrad;
        for (int64_t p = begin; p < end; ++p) {
            const int64_t first = p * width, count = std::min(out, first + width) - first;
            if (count <= 0) continue;
            torch::Tensor block = result.narrow(1, first, count);
            at::addmm_out(block, bias.narrow(0, first, count), x2,
                          weight.narrow(0, first, count).t());
        }
    });
    auto shape = x.sizes().vec();
    shape.back() = out;
    return result.view(shape);
}

torch::Tensor linear(const torch::nn::Linear& layer, const torch::Tensor& x) {
    return linear(x, layer->weight, layer->bias);
}

}  // namespace come::model
