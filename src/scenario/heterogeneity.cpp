#include "scenario/heterogeneity.hpp"

#include <algorithm>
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

int poisson_count(Rng& rng, double mean) {
    if (!(mean >= 0.0) || mean > 700.0) throw std::invalid_argument("a Poisson mean must lie in [0, 700]");
    if (mean == 0.0) return 0;
    const double limit = std::exp(-mean);
    int k = 0;
    for (double product = rng.uniform(); product > limit; product *= rng.uniform()) ++k;
    return k;
}

Vec3 uniform_direction(Rng& rng) {
    for (;;) {
        const double u = rng.uniform(-1.0, 1.0);
        const double v = rng.uniform(-1.0, 1.0);
        const double s = u * u + v * v;
        if (s >= 1.0 || s == 0.0) continue;
        const double w = 2.0 * std::sqrt(1.0 - s);
        return Vec3(u * w, v * w, 1.0 - 2.0 * s);
    }
}

std::size_t weaken_bonds_across(BondStore& bonds, const ParticleStore& particles,
                                const std::vector<FlawPlane>& planes, double factor) {
    if (!(factor > 0.0 && factor <= 1.0))
        throw std::invalid_argument("a flaw's strength factor must lie in (0, 1]");
    std::size_t weakened = 0;
    if (planes.empty()) return weakened;
    for (std::size_t b = 0; b < bonds.size(); ++b) {
        const Vec3& xa = particles.position[particles.index_of(bonds.id_a[b])];
        const Vec3& xb = particles.position[particles.index_of(bonds.id_b[b])];
        const bool crosses = std::any_of(planes.begin(), planes.end(), [&](const FlawPlane& f) {
            return (f.normal.dot(xa - f.point) > 0.0) != (f.normal.dot(xb - f.point) > 0.0);
        });
        if (!crosses) continue;
        bonds.params[b].tensile_strength *= factor;
        bonds.params[b].shear_strength *= factor;
        ++weakened;
    }
    return weakened;
}

FlawDraw weaken_flaw_planes(BondStore& bonds, const ParticleStore& particles, const BondFlaws& flaws,
                            std::uint64_t seed) {
    FlawDraw out;
    if (flaws.mean_count == 0.0 || particles.size() == 0) return out;
    Rng count_rng(seed ^ flaw_count_stream);
    Rng plane_rng(seed ^ flaw_plane_stream);
    const int count = poisson_count(count_rng, flaws.mean_count);
    for (int k = 0; k < count; ++k) {
        const auto pick =
            std::min(particles.size() - 1,
                     static_cast<std::size_t>(plane_rng.uniform() * static_cast<double>(particles.size())));
        const Vec3 normal = uniform_direction(plane_rng);
        out.planes.push_back({particles.position[pick], normal});
    }
    out.bonds_weakened = weaken_bonds_across(bonds, particles, out.planes, flaws.strength_factor);
    return out;
}

}  // namespace ob
