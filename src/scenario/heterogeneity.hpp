#pragma once
// Heterogeneity: random factors of unit mean, for per-bond strength scatter (and other scatter of a
// strength, e.g. lump to lump).
//
// Weibull with shape (modulus) m and scale lambda = 1 / Gamma(1 + 1/m), by the inverse CDF:
//     F(f) = 1 - exp(-(f/lambda)^m),   f = lambda (-ln(1 - u))^(1/m),   u uniform on (0, 1),
//     E[f] = lambda Gamma(1 + 1/m) = 1,   CoV^2 = Gamma(1 + 2/m) / Gamma(1 + 1/m)^2 - 1.
// Lognormal with coefficient of variation c:
//     f = exp(mu + sigma z),  z standard normal,  sigma^2 = ln(1 + c^2),  mu = -sigma^2 / 2,
//     so E[f] = exp(mu + sigma^2/2) = 1 and Var[f] = (exp(sigma^2) - 1) E[f]^2 = c^2.
// References: Weibull (1951); Yade JCFpm's Weibull-distributed bond sections ("adding rock heterogeneity");
// ../shared/reference/dwt-validation.md, "Techniques with a record". Draws come from ob::Rng only (its
// stream is fixed by this code; std:: distributions differ between standard libraries).
#include "core/rng.hpp"
#include "scenario/bonding.hpp"
#include "state/bond_store.hpp"

#include <cstdint>

namespace ob {

/// A Weibull factor of mean 1 with modulus m > 0 (one or, with probability 2^-53, two uniform draws:
/// u = 0 is drawn again so that f > 0).
double unit_mean_weibull(Rng& rng, double modulus);

/// A lognormal factor of mean 1 and coefficient of variation cov > 0 (one Rng::normal() draw).
double unit_mean_lognormal(Rng& rng, double cov);

/// One factor of the scatter's distribution (1 for none, with no draw).
double unit_mean_factor(Rng& rng, const StrengthScatter& scatter);

/// The scatter's own stream: Rng(seed ^ this), apart from the packing's Rng(seed) and the random
/// rotation's Rng(seed ^ 0x5DEECE66D).
inline constexpr std::uint64_t strength_scatter_stream = 0xA5C396E1B07D4F29ull;

/// Multiplies each bond's tensile and shear strength by one factor f, drawn in bond order from
/// Rng(seed ^ strength_scatter_stream). Distribution none leaves the store untouched (no draw).
void scatter_bond_strengths(BondStore& bonds, const StrengthScatter& scatter, std::uint64_t seed);

}  // namespace ob
