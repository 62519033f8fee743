#include "eval/statistics.hpp"

#include <cmath>
#include <stdexcept>

namespace come::eval {

MeanCi meanCi(const std::vector<double>& values) {
    if (values.empty()) throw std::invalid_argument("meanCi: no values");
    double sum = 0.0;
    for (double v : values) {
        if (!std::isfinite(v)) throw std::invalid_argument("meanCi: a value is not finite");
        sum += v;
    }
    const double n = static_cast<double>(values.size());
    const double mean = sum / n;
    double squares = 0.0;
    for (double v : values) squares += (v - mean) * (v - mean);
    const double stdDev = std::sqrt(squares / n);  // ddof 0
    return {mean, 1.96 * stdDev / std::sqrt(n)};
}

}  // namespace come::eval
