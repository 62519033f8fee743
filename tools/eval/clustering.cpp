#include "eval/clustering.hpp"

#include <algorithm>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>

#include "eval/matching.hpp"

namespace come::eval {
namespace {

// Labels remapped to 0..k-1; validates shapes and the class count.
std::vector<int64_t> denseLabels(const torch::Tensor& x, const std::vector<int64_t>& labels,
                                 const char* what, int64_t* classes) {
    if (!x.defined() || x.dim() != 2 || x.size(0) != static_cast<int64_t>(labels.size()))
        throw std::invalid_argument(std::string(what) + ": expected (N, D) and N labels");
    std::map<int64_t, int64_t> ids;
    for (int64_t l : labels) ids.emplace(l, 0);
    int64_t next = 0;
    for (auto& [label, id] : ids) id = next++;
    *classes = next;
    if (next < 2 || next > x.size(0) - 1)
        throw std::invalid_argument(std::string(what) + ": needs 2 <= classes <= N - 1, got " +
                                    std::to_string(next) + " classes for " +
                                    std::to_string(x.size(0)) + " samples");
    std::vector<int64_t> dense;
    dense.reserve(labels.size());
    for (int64_t l : labels) dense.push_back(ids[l]);
    return dense;
}

torch::Tensor centroids(const torch::Tensor& x, const std::vector<int64_t>& dense, int64_t classes,
                        std::vector<int64_t>& counts) {
    counts.assign(static_cast<size_t>(classes), 0);
    torch::Tensor c = torch::zeros({classes, x.size(1)}, torch::kFloat64);
    for (size_t i = 0; i < dense.size(); ++i) {
        c[dense[i]] += x[static_cast<int64_t>(i)];
        ++counts[static_cast<size_t>(dense[i])];
    }
    for (int64_t k = 0; k < classes; ++k)
        c[k] /= static_cast<double>(counts[static_cast<size_t>(k)]);
    return c;
}

}  // namespace

double silhouetteScore(const torch::Tensor& xIn, const std::vector<int64_t>& labels) {
    int64_t classes = 0;
    const auto dense = denseLabels(xIn, labels, "silhouetteScore", &classes);
    const torch::Tensor d = euclideanDistances(xIn, xIn);
    const int64_t n = xIn.size(0);
    const torch::Tensor onehot = torch::zeros({n, classes}, torch::kFloat64);
    for (int64_t i = 0; i < n; ++i) onehot[i][dense[static_cast<size_t>(i)]] = 1.0;
    const torch::Tensor sums = d.matmul(onehot);  // (N, classes): distance sums per class
    const torch::Tensor counts = onehot.sum(0);
    auto s = sums.accessor<double, 2>();
    auto cnt = counts.accessor<double, 1>();
    double total = 0.0;
    for (int64_t i = 0; i < n; ++i) {
        const int64_t own = dense[static_cast<size_t>(i)];
        if (cnt[own] <= 1.0) continue;  // singleton: 0
        const double a = s[i][own] / (cnt[own] - 1.0);
        double b = std::numeric_limits<double>::infinity();
        for (int64_t k = 0; k < classes; ++k)
            if (k != own) b = std::min(b, s[i][k] / cnt[k]);
        const double denom = std::max(a, b);
        total += denom > 0.0 ? (b - a) / denom : 0.0;
    }
    return total / static_cast<double>(n);
}

double calinskiHarabasz(const torch::Tensor& xIn, const std::vector<int64_t>& labels) {
    int64_t classes = 0;
    const auto dense = denseLabels(xIn, labels, "calinskiHarabasz", &classes);
    const torch::Tensor x = xIn.to(torch::kFloat64);
    std::vector<int64_t> counts;
    const torch::Tensor c = centroids(x, dense, classes, counts);
    const torch::Tensor mean = x.mean(0);
    double between = 0.0, within = 0.0;
    for (int64_t k = 0; k < classes; ++k)
        between += static_cast<double>(counts[static_cast<size_t>(k)]) *
                   (c[k] - mean).pow(2).sum().item<double>();
    const torch::Tensor idx = torch::tensor(dense, torch::kLong);
    within = (x - c.index_select(0, idx)).pow(2).sum().item<double>();
    const double n = static_cast<double>(x.size(0)), k = static_cast<double>(classes);
    if (within == 0.0) return 1.0;  // sklearn's convention for zero within-class dispersion
    return (between / (k - 1.0)) / (within / (n - k));
}

double daviesBouldin(const torch::Tensor& xIn, const std::vector<int64_t>& labels) {
    int64_t classes = 0;
    const auto dense = denseLabels(xIn, labels, "daviesBouldin", &classes);
    const torch::Tensor x = xIn.to(torch::kFloat64);
    std::vector<int64_t> counts;
    const torch::Tensor c = centroids(x, dense, classes, counts);
    const torch::Tensor idx = torch::tensor(dense, torch::kLong);
    const torch::Tensor toCentroid = (x - c.index_select(0, idx)).pow(2).sum(1).sqrt();
    std::vector<double> spread(static_cast<size_t>(classes), 0.0);
    auto t = toCentroid.accessor<double, 1>();
    for (size_t i = 0; i < dense.size(); ++i)
        spread[static_cast<size_t>(dense[i])] += t[static_cast<int64_t>(i)];
    for (int64_t k = 0; k < classes; ++k)
        spread[static_cast<size_t>(k)] /= static_cast<double>(counts[static_cast<size_t>(k)]);
    const torch::Tensor cd = euclideanDistances(c, c);
    auto dd = cd.accessor<double, 2>();
    double total = 0.0;
    for (int64_t i = 0; i < classes; ++i) {
        double worst = 0.0;
        for (int64_t j = 0; j < classes; ++j) {
            if (j == i) continue;
            const double sep = dd[i][j];
            const double r =
                sep > 0.0 ? (spread[static_cast<size_t>(i)] + spread[static_cast<size_t>(j)]) / sep
                          : std::numeric_limits<double>::infinity();
            worst = std::max(worst, r);
        }
        total += worst;
    }
    return total / static_cast<double>(classes);
}

double knnAccuracy(const torch::Tensor& xIn, const std::vector<int64_t>& labels, int64_t k) {
    int64_t classes = 0;
    const auto dense = denseLabels(xIn, labels, "knnAccuracy", &classes);
    const int64_t n = xIn.size(0);
    if (k < 1 || k > n - 1) throw std::invalid_argument("knnAccuracy: k must be in 1..N-1");
    torch::Tensor d = euclideanDistances(xIn, xIn);
    d.diagonal().fill_(std::numeric_limits<double>::infinity());
    const torch::Tensor nearest = std::get<1>(d.topk(k, 1, /*largest=*/false, /*sorted=*/true));
    auto nn = nearest.accessor<int64_t, 2>();
    int64_t right = 0;
    for (int64_t i = 0; i < n; ++i) {
        std::map<int64_t, int64_t> votes;
        int64_t best = -1, bestVotes = 0;
        for (int64_t j = 0; j < k; ++j) ++votes[dense[static_cast<size_t>(nn[i][j])]];
        for (int64_t j = 0; j < k; ++j) {  // nearest first: earlier wins ties
            const int64_t label = dense[static_cast<size_t>(nn[i][j])];
            if (votes[label] > bestVotes) {
                best = label;
                bestVotes = votes[label];
            }
        }
        if (best == dense[static_cast<size_t>(i)]) ++right;
    }
    return static_cast<double>(right) / static_cast<double>(n);
}

}  // namespace come::eval
