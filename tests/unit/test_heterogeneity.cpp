// Per-bond strength scatter (scenario/heterogeneity): the unit-mean Weibull and lognormal factors against
// their analytical distributions, and the seeded, bond-ordered application to a bond store and to a built
// specimen.
// References: the Weibull CDF F(f) = 1 - exp(-(f/lambda)^m) with lambda = 1/Gamma(1 + 1/m); the lognormal
// CDF Phi((ln f - mu)/sigma) with sigma^2 = ln(1 + c^2), mu = -sigma^2/2 (both of mean 1); the
// Kolmogorov-Smirnov test's asymptotic critical value 1.628/sqrt(n) at alpha = 0.01.
#include "core/rng.hpp"
#include "scenario/heterogeneity.hpp"
#include "scenario/specimen.hpp"

#include "support/ks_statistic.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

using namespace ob;
using ob::test::ks_statistic;

namespace {

constexpr std::size_t n_draws = 20000;
// Kolmogorov's limit distribution: P(sqrt(n) D > 1.628) = 0.01. The draws are fixed by their seeds, so a
// correct sampler passes or fails each case once and for all; alpha = 0.01 makes a false alarm unlikely
// across the six cases, while a wrong shape or scale (tests below) gives D far above the limit.
const double ks_limit = 1.628 / std::sqrt(static_cast<double>(n_draws));

double weibull_cdf(double f, double m) {
    const double lambda = 1.0 / std::tgamma(1.0 + 1.0 / m);
    return f <= 0.0 ? 0.0 : -std::expm1(-std::pow(f / lambda, m));
}

double lognormal_cdf(double f, double cov) {
    const double s2 = std::log1p(cov * cov);
    return f <= 0.0 ? 0.0 : 0.5 * std::erfc(-(std::log(f) + 0.5 * s2) / std::sqrt(2.0 * s2));
}

double mean(const std::vector<double>& x) {
    double s = 0.0;
    for (double v : x) s += v;
    return s / static_cast<double>(x.size());
}

double weibull_cov(double m) {
    const double g1 = std::tgamma(1.0 + 1.0 / m);
    return std::sqrt(std::tgamma(1.0 + 2.0 / m) / (g1 * g1) - 1.0);
}

// The Weibull factor's draws follow F(f) = 1 - exp(-(f/lambda)^m), lambda = 1/Gamma(1 + 1/m), for moduli
// 3, 5 and 10 (rock's range). Tolerances: KS at alpha = 0.01; the mean within 5 standard errors
// (CoV/sqrt(n), 0.0016-0.0026 here), so only a wrong scale or a biased sampler fails it.
TEST(Heterogeneity, WeibullFactorsFollowTheirCdfWithMeanOne) {
    for (double m : {3.0, 5.0, 10.0}) {
        Rng rng(2024 + static_cast<std::uint64_t>(m));
        std::vector<double> x(n_draws);
        for (double& v : x) v = unit_mean_weibull(rng, m);
        EXPECT_LT(ks_statistic(x, [m](double f) { return weibull_cdf(f, m); }), ks_limit) << "m = " << m;
        const double se = weibull_cov(m) / std::sqrt(static_cast<double>(n_draws));
        EXPECT_NEAR(mean(x), 1.0, 5.0 * se) << "m = " << m;
        EXPECT_GT(*std::min_element(x.begin(), x.end()), 0.0);
        // The check is sharp enough: with scale 1 instead of 1/Gamma(1 + 1/m) the mean would be
        // Gamma(1 + 1/m) (0.951 at m = 10, 0.893 at m = 3), many standard errors away.
        EXPECT_GT(std::abs(std::tgamma(1.0 + 1.0 / m) - 1.0), 10.0 * se);
    }
}

// The lognormal factor's draws follow Phi((ln f - mu)/sigma), sigma^2 = ln(1 + c^2), mu = -sigma^2/2, for
// c = 0.1, 0.3 and 0.6. Tolerances as above (standard error c/sqrt(n)).
TEST(Heterogeneity, LognormalFactorsFollowTheirCdfWithMeanOne) {
    for (double c : {0.1, 0.3, 0.6}) {
        Rng rng(77 + static_cast<std::uint64_t>(10 * c));
        std::vector<double> x(n_draws);
        for (double& v : x) v = unit_mean_lognormal(rng, c);
        EXPECT_LT(ks_statistic(x, [c](double f) { return lognormal_cdf(f, c); }), ks_limit) << "cov = " << c;
        const double se = c / std::sqrt(static_cast<double>(n_draws));
        EXPECT_NEAR(mean(x), 1.0, 5.0 * se) << "cov = " << c;
        // mu = 0 instead of -sigma^2/2 would give the mean sqrt(1 + c^2), more than 5 standard errors off.
        EXPECT_GT(std::sqrt(1.0 + c * c) - 1.0, 5.0 * se);
    }
}

// The KS check rejects a wrong distribution: Weibull draws of modulus 5 against the modulus-4 CDF, and
// against the right shape with scale 1 (the missing 1/Gamma factor). Reference: D is then ~0.02-0.1,
// against the limit 0.0115.
TEST(Heterogeneity, KolmogorovSmirnovRejectsAWrongShapeOrScale) {
    Rng rng(5);
    std::vector<double> x(n_draws);
    for (double& v : x) v = unit_mean_weibull(rng, 5.0);
    EXPECT_GT(ks_statistic(x, [](double f) { return weibull_cdf(f, 4.0); }), ks_limit);
    EXPECT_GT(ks_statistic(x, [](double f) { return -std::expm1(-std::pow(f, 5.0)); }), ks_limit);
}

BondStore bond_row(std::size_t n) {
    BondStore b;
    for (std::size_t k = 0; k < n; ++k)
        b.add(static_cast<ParticleId>(k), static_cast<ParticleId>(k + 1),
              BondParameters{.radius = 1e-3,
                             .normal_stiffness = 1e12,
                             .shear_stiffness = 4e11,
                             .tensile_strength = 3e7,
                             .shear_strength = 4.5e7});
    return b;
}

// scatter_bond_strengths: bond k's sigma_c and tau_c are both multiplied by the k-th factor of
// Rng(seed ^ strength_scatter_stream) (exact: the same operations); the same seed gives the same bits,
// another seed other strengths; "none" changes nothing. Regression of the stream only, no tolerance.
TEST(Heterogeneity, ScatterIsSeededPerBondInBondOrder) {
    const StrengthScatter weibull{StrengthScatter::Distribution::weibull, 6.0, 0.0};
    const StrengthScatter lognormal{StrengthScatter::Distribution::lognormal, 0.0, 0.4};
    for (const StrengthScatter& s : {weibull, lognormal}) {
        BondStore a = bond_row(500), b = bond_row(500), c = bond_row(500);
        scatter_bond_strengths(a, s, 11);
        scatter_bond_strengths(b, s, 11);
        scatter_bond_strengths(c, s, 12);
        Rng rng(11 ^ strength_scatter_stream);
        std::size_t differ = 0;
        for (std::size_t k = 0; k < a.size(); ++k) {
            const double f = unit_mean_factor(rng, s);
            EXPECT_EQ(a.params[k].tensile_strength, 3e7 * f);
            EXPECT_EQ(a.params[k].shear_strength, 4.5e7 * f);
            EXPECT_EQ(a.params[k].normal_stiffness, 1e12);  // stiffness and radius untouched
            EXPECT_EQ(a.params[k].radius, 1e-3);
            EXPECT_EQ(a.params[k].tensile_strength, b.params[k].tensile_strength);
            EXPECT_EQ(a.params[k].shear_strength, b.params[k].shear_strength);
            differ += a.params[k].tensile_strength != c.params[k].tensile_strength;
        }
        EXPECT_EQ(differ, a.size());
    }
    BondStore none = bond_row(10);
    scatter_bond_strengths(none, StrengthScatter{}, 11);
    for (const BondParameters& p : none.params) {
        EXPECT_EQ(p.tensile_strength, 3e7);
        EXPECT_EQ(p.shear_strength, 4.5e7);
    }
}

// build_specimen applies the scatter after forming the bonds: the same packing and bonds as without it,
// each bond's strengths scaled by one common factor, the same seed giving the same bits (1 or 2 threads),
// another seed other strengths; "none" leaves every bond at the rule's strengths exactly. The mean factor
// over the specimen's bonds is near 1 (a few hundred bonds: within 5 standard errors).
TEST(Heterogeneity, SpecimenBuilderScattersTheBondsFromItsSeed) {
    const std::vector<BasicType> types{{"d1", 1e-3, 0}, {"d2", 2e-3, 0}, {"d3", 3e-3, 0}};
    Material m{.name = "ore",
               .density = 2700,
               .youngs_modulus = 1e9,
               .poisson_ratio = 0.25,
               .restitution = 0.5,
               .friction = 0.5};
    const MaterialTable mt({m}, {}, NormalDamping::no_tension);
    BondFormationRules plain;
    plain.type_names = {"d1", "d2", "d3"};
    plain.contact_radius_offset = 1e-4;
    for (std::uint16_t a = 0; a < 3; ++a)
        for (std::uint16_t b = a; b < 3; ++b)
            plain.pairs.push_back(BondPairRule{.type_a = a,
                                               .type_b = b,
                                               .normal_stiffness = 5e7,
                                               .shear_stiffness = 2e7,
                                               .tensile_strength = 3e4,
                                               .shear_strength = 6e4,
                                               .bond_radius_factor = 1.0});
    BondFormationRules scattered = plain;
    scattered.strength_scatter = {StrengthScatter::Distribution::weibull, 4.0, 0.0};
    SpecimenSpec spec;
    spec.envelope = Envelope{Envelope::Shape::prism, Vec3(0.012, 0.012, 0.012)};
    spec.counts = {60, 40, 50};
    spec.seed = 9;

    const Specimen p = build_specimen(spec, types, mt, plain, 1);
    const Specimen s = build_specimen(spec, types, mt, scattered, 1);
    const Specimen s2 = build_specimen(spec, types, mt, scattered, 2);
    SpecimenSpec other = spec;
    other.seed = 10;
    const Specimen o = build_specimen(other, types, mt, scattered, 1);
    ASSERT_GT(p.bonds.size(), 100u);
    ASSERT_EQ(s.bonds.size(), p.bonds.size());
    EXPECT_EQ(s.particles.position, p.particles.position);
    double sum = 0.0;
    for (std::size_t k = 0; k < p.bonds.size(); ++k) {
        EXPECT_EQ(p.bonds.params[k].tensile_strength, 3e4);
        EXPECT_EQ(p.bonds.params[k].shear_strength, 6e4);
        EXPECT_EQ(s.bonds.id_a[k], p.bonds.id_a[k]);
        const double f = s.bonds.params[k].tensile_strength / 3e4;
        EXPECT_NEAR(s.bonds.params[k].shear_strength / 6e4, f, 1e-15 * f);
        EXPECT_EQ(s.bonds.params[k].tensile_strength, s2.bonds.params[k].tensile_strength);
        EXPECT_EQ(s.bonds.params[k].shear_strength, s2.bonds.params[k].shear_strength);
        sum += f;
    }
    const double n = static_cast<double>(p.bonds.size());
    EXPECT_NEAR(sum / n, 1.0, 5.0 * weibull_cov(4.0) / std::sqrt(n));
    std::size_t same = 0;
    for (std::size_t k = 0; k < std::min(o.bonds.size(), s.bonds.size()); ++k)
        same += o.bonds.params[k].tensile_strength == s.bonds.params[k].tensile_strength;
    EXPECT_EQ(same, 0u);

    // Flaw planes come after the scatter, from their own stream: the scattered specimen's bonds weakened by
    // weaken_flaw_planes with the same seed are the flawed specimen's, bit for bit; its counts are
    // recorded; without flaws nothing is drawn (the scattered specimen above has none).
    BondFormationRules flawed = scattered;
    flawed.flaws = {.mean_count = 2.0, .strength_factor = 0.3};
    const Specimen f = build_specimen(spec, types, mt, flawed, 1);
    BondStore expected = s.bonds;
    const FlawDraw d = weaken_flaw_planes(expected, s.particles, flawed.flaws, spec.seed);
    EXPECT_EQ(f.flaw_planes, d.planes.size());
    EXPECT_EQ(f.flaw_bonds, d.bonds_weakened);
    EXPECT_EQ(s.flaw_planes, 0u);
    EXPECT_EQ(s.flaw_bonds, 0u);
    ASSERT_EQ(f.bonds.size(), expected.size());
    for (std::size_t k = 0; k < f.bonds.size(); ++k) {
        EXPECT_EQ(f.bonds.params[k].tensile_strength, expected.params[k].tensile_strength);
        EXPECT_EQ(f.bonds.params[k].shear_strength, expected.params[k].shear_strength);
    }
}

}  // namespace

// The Poisson count against its distribution, for means 0.5, 2 and 6 (a lump's flaw planes): the mean and
// the variance both equal the mean, and P(0) = exp(-mean). Tolerances: 5 standard errors of each estimate
// over n draws (mean: sqrt(mean / n); variance: sqrt((mean + 2 mean^2) / n), the Poisson's fourth central
// moment being mean + 3 mean^2; P(0): sqrt(p (1 - p) / n)); a mean of 0 gives 0 without a draw.
TEST(Heterogeneity, PoissonCountsFollowTheirDistribution) {
    for (double lambda : {0.5, 2.0, 6.0}) {
        Rng rng(400 + static_cast<std::uint64_t>(10 * lambda));
        const double n = static_cast<double>(n_draws);
        double sum = 0.0, sum2 = 0.0, zeros = 0.0;
        for (std::size_t k = 0; k < n_draws; ++k) {
            const int c = poisson_count(rng, lambda);
            ASSERT_GE(c, 0);
            sum += c;
            sum2 += static_cast<double>(c) * c;
            zeros += c == 0;
        }
        const double m = sum / n, var = sum2 / n - m * m, p0 = std::exp(-lambda);
        EXPECT_NEAR(m, lambda, 5.0 * std::sqrt(lambda / n)) << "mean " << lambda;
        EXPECT_NEAR(var, lambda, 5.0 * std::sqrt((lambda + 2.0 * lambda * lambda) / n)) << "mean " << lambda;
        EXPECT_NEAR(zeros / n, p0, 5.0 * std::sqrt(p0 * (1.0 - p0) / n)) << "mean " << lambda;
    }
    Rng a(1), b(1);
    EXPECT_EQ(poisson_count(a, 0.0), 0);
    EXPECT_EQ(a.next(), b.next());  // no draw
}

// uniform_direction is uniform on the sphere: unit length; by Archimedes' theorem each component is
// uniform on [-1, 1] (KS at alpha = 0.01, for z and x); the mean vector is 0 within 5 standard errors
// (sqrt(1/3 / n) per component); polar angles drawn uniformly fail the KS check.
TEST(Heterogeneity, FlawNormalsAreUniformOnTheSphere) {
    Rng rng(31);
    std::vector<double> x(n_draws), z(n_draws);
    Vec3 sum = Vec3::Zero();
    for (std::size_t k = 0; k < n_draws; ++k) {
        const Vec3 n = uniform_direction(rng);
        ASSERT_NEAR(n.norm(), 1.0, 1e-12);
        x[k] = n.x();
        z[k] = n.z();
        sum += n;
    }
    auto uniform_cdf = [](double v) { return std::clamp(0.5 * (v + 1.0), 0.0, 1.0); };
    EXPECT_LT(ks_statistic(z, uniform_cdf), ks_limit);
    EXPECT_LT(ks_statistic(x, uniform_cdf), ks_limit);
    const double se = std::sqrt(1.0 / 3.0 / static_cast<double>(n_draws));
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(sum[c] / static_cast<double>(n_draws), 0.0, 5.0 * se);
    // The classic mistake, a polar angle drawn uniformly on [0, pi], crowds the poles: z = cos(theta) then
    // has the arcsine law, D about 0.1 against the uniform CDF.
    std::vector<double> wrong(n_draws);
    Rng other(32);
    for (double& v : wrong) v = std::cos(3.141592653589793 * other.uniform());
    EXPECT_GT(ks_statistic(wrong, uniform_cdf), ks_limit);
}

// weaken_flaw_planes on a cubic lattice of bonded points: exactly the bonds whose ends lie on different
// sides of a drawn plane get both strengths times the factor, once however many planes they cross; the
// planes pass through particle centres; the same seed draws the same planes, a mean of 0 changes nothing;
// a higher mean keeps the planes of a lower one (the count and the planes have their own streams).
// Reference: the geometry recomputed here, and a hand-placed plane whose bonds are known (below).
// Tolerance: exact.
TEST(Heterogeneity, FlawPlanesWeakenExactlyTheBondsAcrossThem) {
    ParticleStore p;
    const int side = 8;
    for (int i = 0; i < side; ++i)
        for (int j = 0; j < side; ++j)
            for (int k = 0; k < side; ++k) {
                ParticleInit init;
                init.position = Vec3(i, j, k) * 1e-3 + Vec3(0.3e-3, -0.2e-3, 0.1e-3);
                init.radius = 0.5e-3;
                init.density = 2700.0;
                p.add(init);
            }
    auto lattice_bonds = [&] {
        BondStore b;
        const BondParameters bp{.radius = 0.5e-3,
                                .normal_stiffness = 1e12,
                                .shear_stiffness = 4e11,
                                .tensile_strength = 3e7,
                                .shear_strength = 4.5e7};
        auto id = [&](int i, int j, int k) { return static_cast<ParticleId>((i * side + j) * side + k); };
        for (int i = 0; i < side; ++i)
            for (int j = 0; j < side; ++j)
                for (int k = 0; k < side; ++k) {
                    if (i + 1 < side) b.add(id(i, j, k), id(i + 1, j, k), bp);
                    if (j + 1 < side) b.add(id(i, j, k), id(i, j + 1, k), bp);
                    if (k + 1 < side) b.add(id(i, j, k), id(i, j, k + 1), bp);
                }
        return b;
    };
    const BondFlaws flaws{.mean_count = 3.0, .strength_factor = 0.25};
    std::size_t planes_seen = 0, multiply_crossed = 0;
    for (std::uint64_t seed = 1; seed <= 6; ++seed) {
        BondStore b = lattice_bonds(), again = lattice_bonds();
        const FlawDraw d = weaken_flaw_planes(b, p, flaws, seed);
        const FlawDraw d2 = weaken_flaw_planes(again, p, flaws, seed);
        ASSERT_EQ(d.planes.size(), d2.planes.size());
        planes_seen += d.planes.size();
        std::size_t weakened = 0;
        for (std::size_t k = 0; k < b.size(); ++k) {
            const Vec3& xa = p.position[p.index_of(b.id_a[k])];
            const Vec3& xb = p.position[p.index_of(b.id_b[k])];
            int crossings = 0;
            for (const FlawPlane& f : d.planes) {
                const double sa = f.normal.dot(xa - f.point), sb = f.normal.dot(xb - f.point);
                crossings += (sa > 0.0) != (sb > 0.0);
            }
            multiply_crossed += crossings > 1;
            const double f = crossings > 0 ? 0.25 : 1.0;
            EXPECT_EQ(b.params[k].tensile_strength, 3e7 * f) << "bond " << k;
            EXPECT_EQ(b.params[k].shear_strength, 4.5e7 * f) << "bond " << k;
            EXPECT_EQ(b.params[k].normal_stiffness, 1e12);
            EXPECT_EQ(b.params[k].tensile_strength, again.params[k].tensile_strength);
            weakened += crossings > 0;
        }
        EXPECT_EQ(d.bonds_weakened, weakened);
        for (const FlawPlane& f : d.planes) {
            EXPECT_NEAR(f.normal.norm(), 1.0, 1e-12);
            EXPECT_TRUE(std::find(p.position.begin(), p.position.end(), f.point) != p.position.end());
        }
        if (!d.planes.empty()) {
            EXPECT_GT(weakened, 0u);
        }
    }
    EXPECT_GT(planes_seen, 6u);       // the six seeds drew planes (3 expected each)
    EXPECT_GT(multiply_crossed, 0u);  // and some bonds crossed two of them: weakened once
    // A hand-placed plane x = 3.5 mm (+ the lattice's offset) between layers i = 3 and i = 4: exactly the
    // side * side = 64 bonds joining those layers cross it; a second plane through the same bonds adds
    // nothing; a plane through a row of centres (x of layer 3 exactly) puts that layer on its negative side.
    {
        BondStore b = lattice_bonds();
        const Vec3 n = Vec3::UnitX();
        const std::vector<FlawPlane> planes{{Vec3(3.8e-3, 0, 0), n}, {Vec3(3.6e-3, 0, 0), n}};
        EXPECT_EQ(weaken_bonds_across(b, p, planes, 0.5), static_cast<std::size_t>(side * side));
        for (std::size_t k = 0; k < b.size(); ++k) {
            const double xa = p.position[p.index_of(b.id_a[k])].x(),
                         xb = p.position[p.index_of(b.id_b[k])].x();
            const bool across = std::min(xa, xb) < 3.6e-3 && std::max(xa, xb) > 3.8e-3;
            EXPECT_EQ(b.params[k].tensile_strength, across ? 1.5e7 : 3e7) << "bond " << k;
        }
        BondStore c = lattice_bonds();
        const double layer3 = p.position[p.index_of(static_cast<ParticleId>(3 * side * side))].x();
        EXPECT_EQ(weaken_bonds_across(c, p, {{Vec3(layer3, 0, 0), n}}, 0.5),
                  static_cast<std::size_t>(side * side));  // the 3-4 bonds, not the 2-3 ones
    }
    // Nesting: with the same seed, the planes drawn at mean 2 are the first ones drawn at mean 6.
    for (std::uint64_t seed = 1; seed <= 6; ++seed) {
        BondStore b2 = lattice_bonds(), b6 = lattice_bonds();
        const FlawDraw d2 = weaken_flaw_planes(b2, p, {.mean_count = 2.0, .strength_factor = 0.5}, seed);
        const FlawDraw d6 = weaken_flaw_planes(b6, p, {.mean_count = 6.0, .strength_factor = 0.5}, seed);
        ASSERT_LE(d2.planes.size(), d6.planes.size());
        for (std::size_t k = 0; k < d2.planes.size(); ++k) {
            EXPECT_EQ(d2.planes[k].point, d6.planes[k].point);
            EXPECT_EQ(d2.planes[k].normal, d6.planes[k].normal);
        }
    }
    BondStore untouched = lattice_bonds();
    const FlawDraw none = weaken_flaw_planes(untouched, p, BondFlaws{}, 1);
    EXPECT_TRUE(none.planes.empty());
    EXPECT_EQ(none.bonds_weakened, 0u);
    for (const BondParameters& q : untouched.params) EXPECT_EQ(q.tensile_strength, 3e7);
}
