#pragma once
// The Kolmogorov-Smirnov statistic of a sample against a continuous CDF, for tests of samplers:
// D = sup |F_n(x) - F(x)|; Kolmogorov's limit gives P(sqrt(n) D > 1.628) = 0.01.
#include <algorithm>
#include <functional>
#include <vector>

namespace ob::test {

inline double ks_statistic(std::vector<double> x, const std::function<double(double)>& cdf) {
    std::sort(x.begin(), x.end());
    const double n = static_cast<double>(x.size());
    double d = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) {
        const double f = cdf(x[i]);
        d = std::max({d, static_cast<double>(i + 1) / n - f, f - static_cast<double>(i) / n});
    }
    return d;
}

}  // namespace ob::test
