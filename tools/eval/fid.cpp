#include "eval/fid.hpp"

#include <stdexcept>
#include <string>

namespace come::eval {
namespace {

void requireMatrix(const torch::Tensor& x, const char* what) {
    if (!x.defined() || x.dim() != 2)
        throw std::invalid_argument(std::string(what) + ": expected an (N, D) feature matrix");
    if (x.size(0) < 2) throw std::invalid_argument(std::string(what) + ": needs at least 2 rows");
    if (!torch::isfinite(x).all().item<bool>())
        throw std::invalid_argument(std::string(what) + ": features are not finite");
}

// Square root of a symmetric positive semi-definite matrix; negative round-off eigenvalues are
// clamped to zero.
torch::Tensor symmetricSqrt(const torch::Tensor& m) {
    const torch::Tensor sym = 0.5 * (m + m.t());
    auto [values, vectors] = torch::linalg_eigh(sym, "L");
    return vectors.matmul(torch::diag(values.clamp_min(0.0).sqrt())).matmul(vectors.t());
}

}  // namespace

GaussianStats gaussianStats(const torch::Tensor& features) {
    requireMatrix(features, "gaussianStats");
    const torch::Tensor x = features.to(torch::kCPU, torch::kFloat64);
    const torch::Tensor mean = x.mean(0);
    const torch::Tensor centred = x - mean;
    const torch::Tensor cov = centred.t().matmul(centred) / static_cast<double>(x.size(0) - 1);
    return {mean, cov};
}

double frechetDistance(const GaussianStats& a, const GaussianStats& b) {
    if (!a.mean.defined() || !b.mean.defined() || a.mean.dim() != 1 ||
        a.mean.sizes() != b.mean.sizes() || a.cov.dim() != 2 || a.cov.sizes() != b.cov.sizes() ||
        a.cov.size(0) != a.mean.size(0) || a.cov.size(1) != a.mean.size(0))
        throw std::invalid_argument("frechetDistance: statistics of different shapes");
    const torch::Tensor m1 = a.mean.to(torch::kFloat64), m2 = b.mean.to(torch::kFloat64);
    const torch::Tensor s1 = a.cov.to(torch::kFloat64), s2 = b.cov.to(torch::kFloat64);
    const torch::Tensor root1 = symmetricSqrt(s1);
    const torch::Tensor inner = root1.matmul(s2).matmul(root1);
    const torch::Tensor innerSym = 0.5 * (inner + inner.t());
    const torch::Tensor eig = torch::linalg_eigvalsh(innerSym, "L").clamp_min(0.0);
    const double traceSqrt = eig.sqrt().sum().item<double>();
    const double meanTerm = (m1 - m2).pow(2).sum().item<double>();
    const double value =
        meanTerm + s1.trace().item<double>() + s2.trace().item<double>() - 2.0 * traceSqrt;
    return value < 0.0 ? 0.0 : value;
}

double fid(const torch::Tensor& a, const torch::Tensor& b) {
    return frechetDistance(gaussianStats(a), gaussianStats(b));
}

}  // namespace come::eval
