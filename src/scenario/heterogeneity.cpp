#include "scenario/heterogeneity.hpp"

#include <cmath>
#include <stdexcept>

namespace ob {

double unit_mean_weibull(Rng& rng, double modulus) {
    if (!(modulus > 0.0)) throw std::invalid_argument("the Weibull modulus must be positive");
    const double lambda = 1.0 / std::tgamma(1.0 + 1.0 / modulus);
    double u = rng.uniform();
    while (u == 0.0) u = rng.uniform();  // f = 0 would be a bond that holds nothing
    return lambda * std::pow(-std::log1p(-u), 1.0 / modulus);
}

double unit_mean_lognormal(Rng& rng, double cov) {
    if (!(cov > 0.0)) throw std::invalid_argument("the coefficient of variation must be positive");
    const double sigma2 = std::log1p(cov * cov);
    return std::exp(-0.5 * sigma2 + std::sqrt(sigma2) * rng.normal());
}

double unit_mean_factor(Rng& rng, const StrengthScatter& s) {
    switch (s.distribution) {
        case StrengthScatter::Distribution::none:
            return 1.0;
        case StrengthScatter::Distribution::weibull:
            return unit_mean_weibull(rng, s.weibull_modulus);
        case StrengthScatter::Distribution::lognormal:
            return unit_mean_lognormal(rng, s.cov);
    }
    return 1.0;
}

void scatter_bond_strengths(BondStore& bonds, const StrengthScatter& scatter, std::uint64_t seed) {
    if (scatter.distribution == StrengthScatter::Distribution::none) return;
    Rng rng(seed ^ strength_scatter_stream);
    for (BondParameters& p : bonds.params) {
        const double f = unit_mean_factor(rng, scatter);
        p.tensile_strength *= f;
        p.shear_strength *= f;
    }
}

}  // namespace ob
