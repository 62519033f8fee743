#pragma once
// Mean and 95% confidence interval over the repeats of an evaluation, as T2M's
// get_metric_statistics: ci95 = 1.96 * std / sqrt(n) with the population standard deviation
// (np.std, ddof 0).
#include <vector>

namespace come::eval {

struct MeanCi {
    double mean = 0.0;
    double ci95 = 0.0;
};

MeanCi meanCi(const std::vector<double>& values);  // throws on an empty or non-finite input

}  // namespace come::eval
