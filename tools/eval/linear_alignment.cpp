#include "eval/linear_alignment.hpp"

#include <stdexcept>

namespace come::eval {
namespace {

torch::Tensor withOnes(const torch::Tensor& x) {
    return torch::cat({x.to(torch::kFloat64), torch::ones({x.size(0), 1}, torch::kFloat64)}, 1);
}

}  // namespace

torch::Tensor LinearMap::apply(const torch::Tensor& x) const {
    if (x.dim() != 2 || x.size(1) + 1 != weight.size(0))
        throw std::invalid_argument("LinearMap: input width differs from the fitted map");
    return withOnes(x).matmul(weight);
}

LinearMap fitRidge(const torch::Tensor& x, const torch::Tensor& y, double lambda) {
    if (x.dim() != 2 || y.dim() != 2 || x.size(0) != y.size(0) || x.size(0) < 2)
        throw std::invalid_argument("fitRidge: expected (N, Din) and (N, Dout) with N >= 2");
    if (!(lambda >= 0.0)) throw std::invalid_argument("fitRidge: lambda must be >= 0");
    const torch::Tensor a = withOnes(x);
    torch::Tensor gram = a.t().matmul(a);
    torch::Tensor penalty =
        torch::eye(a.size(1), torch::kFloat64) * lambda * static_cast<double>(x.size(0));
    penalty[a.size(1) - 1][a.size(1) - 1] = 0.0;
    gram = gram + penalty + torch::eye(a.size(1), torch::kFloat64) * 1e-9;
    return {torch::linalg_solve(gram, a.t().matmul(y.to(torch::kFloat64)))};
}

torch::Tensor unitRows(const torch::Tensor& x) {
    const torch::Tensor xd = x.to(torch::kFloat64);
    return xd / xd.norm(2, 1, true).clamp_min(1e-12);
}

}  // namespace come::eval
