// The spectral bond criterion (integrate/bond_spectrum.hpp) against the parallel bond law, closed forms and
// a dense eigensolver, and against the integrator it is for: velocity Verlet on a bonded cluster stays
// bounded just below the critical step 2 / omega_max and blows up just above it.
#include "integrate/bond_spectrum.hpp"

#include "core/error.hpp"
#include "engine/simulation.hpp"
#include "integrate/time_step.hpp"
#include "physics/bond/parallel_bond.hpp"
#include "state/bond_store.hpp"
#include "state/particle_store.hpp"

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

using namespace ob;

namespace {

constexpr double RHO = 2700.0;

BondParameters bond(double radius, double sn, double st) {
    return {.radius = radius,
            .normal_stiffness = sn,
            .shear_stiffness = st,
            .tensile_strength = 1e15,
            .shear_strength = 1e15};
}

/// Spheres of 0.5, 1 and 1.5 mm on a jittered 4 x 3 x 3 lattice (2 mm apart less a gap, so none touch),
/// bonded to every neighbour within 1.25 lattice spacings: a small network with mixed masses.
struct Cluster {
    ParticleStore p;
    BondStore b;
};

Cluster random_cluster(unsigned seed) {
    Cluster c;
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> jitter(-0.05e-3, 0.05e-3);
    const double radii[] = {0.5e-3, 1.0e-3, 1.5e-3};
    const double spacing = 3.2e-3;
    std::vector<Vec3> x;
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 3; ++j)
            for (int k = 0; k < 3; ++k) {
                x.emplace_back(i * spacing + jitter(rng), j * spacing + jitter(rng),
                               k * spacing + jitter(rng));
                c.p.add({.position = x.back(), .radius = radii[(i + 2 * j + k) % 3], .density = RHO});
            }
    for (std::size_t a = 0; a < x.size(); ++a)
        for (std::size_t q = a + 1; q < x.size(); ++q)
            if ((x[a] - x[q]).norm() < 1.25 * spacing)
                c.b.add(static_cast<ParticleId>(a), static_cast<ParticleId>(q),
                        bond(0.4e-3 + 0.1e-3 * static_cast<double>((a + q) % 3), 2e13, 8e12));
    return c;
}

/// The dense M^-1/2 K M^-1/2, column by column from bond_stiffness_times.
Eigen::MatrixXd dense_dynamic_matrix(const ParticleStore& p, const BondStore& b) {
    const std::size_t n = 6 * p.size();
    Eigen::MatrixXd a(n, n);
    std::vector<double> q(n), y;
    auto scale = [&](std::size_t k) { return 1.0 / std::sqrt(k % 6 < 3 ? p.mass[k / 6] : p.inertia[k / 6]); };
    for (std::size_t c = 0; c < n; ++c) {
        std::fill(q.begin(), q.end(), 0.0);
        q[c] = scale(c);
        bond_stiffness_times(p, b, q, y);
        for (std::size_t r = 0; r < n; ++r) a(r, c) = scale(r) * y[r];
    }
    return a;
}

// K q equals minus the force and torques that the parallel bond law (respond(), the engine's one update)
// produces in its first step from rest when the spheres move by q in that step. Two unequal spheres with a
// gap, at a generic orientation; random q. Tolerance: round-off (1e-12 of the largest component).
TEST(BondSpectrum, StiffnessProductIsTheBondLawsFirstStep) {
    ParticleStore p;
    const Vec3 xi(1.1e-3, 0.4e-3, -0.3e-3), xj(-0.6e-3, -0.2e-3, 0.5e-3);
    const double ri = 0.8e-3, rj = 0.6e-3;
    p.add({.position = xi, .radius = ri, .density = RHO});
    p.add({.position = xj, .radius = rj, .density = RHO});
    BondStore b;
    const BondParameters bp = bond(0.5e-3, 3e13, 1.1e13);
    b.add(0, 1, bp);
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int trial = 0; trial < 5; ++trial) {
        std::vector<double> q(12), y;
        for (int k = 0; k < 12; ++k) q[k] = (k % 6 < 3 ? 1e-7 : 1e-4) * u(rng);
        bond_stiffness_times(p, b, q, y);
        auto v3 = [&](int k) { return Vec3(q[k], q[k + 1], q[k + 2]); };
        const BondMotion<double> m =
            bond_motion<double>(lanes_of<double>(xi), lanes_of<double>(xj), ri, rj, lanes_of<double>(v3(0)),
                                lanes_of<double>(v3(6)), lanes_of<double>(v3(3)), lanes_of<double>(v3(9)));
        BondKinematics k;
        k.normal = vec3_of(m.normal);
        k.lever_i = vec3_of(m.lever_i);
        k.lever_j = vec3_of(m.lever_j);
        k.relative_velocity = vec3_of(m.relative_velocity);
        k.relative_angular_velocity = vec3_of(m.relative_angular_velocity);
        k.mean_angular_velocity = Vec3::Zero();  // a spin of the frame acts on the history, empty here
        BondState s;
        const BondResponse r = ParallelBond{}.respond(k, bp, s, 1.0);
        ASSERT_EQ(r.failure, BondFailure::none);
        const double fs = std::max(std::abs(y[0]), std::max(std::abs(y[1]), std::abs(y[2])));
        const double ts = std::max(std::abs(y[3]), std::max(std::abs(y[4]), std::abs(y[5])));
        for (int c = 0; c < 3; ++c) {
            EXPECT_NEAR(y[c], -r.force[c], 1e-12 * fs);
            EXPECT_NEAR(y[6 + c], r.force[c], 1e-12 * fs);
            EXPECT_NEAR(y[3 + c], -r.torque_i[c], 1e-12 * ts);
            EXPECT_NEAR(y[9 + c], -r.torque_j[c], 1e-12 * ts);
        }
    }
}

// Two equal spheres (mass m, inertia I, levers a = r + gap / 2) bonded along x have four kinds of mode:
// stretching 2 k_n / m, twisting 2 k_twist / I, counter-rotation 2 k_bend / I, and shear with rotation
// 2 k_s (1 / m + a^2 / I) (the contact point's effective mass). The largest is omega_max^2. Two stiffness
// ratios, so that the shear mode and the stretching mode each govern once. Tolerance 1e-9: Lanczos on a
// 12-dimensional space converges exactly.
TEST(BondSpectrum, TwoEqualSpheresMatchTheClosedForm) {
    const double r = 1e-3, gap = 2e-5, rb = 0.7e-3;
    for (const double st : {8e12, 1e11}) {
        ParticleStore p;
        p.add({.position = Vec3(0, 0, 0), .radius = r, .density = RHO});
        p.add({.position = Vec3(2 * r + gap, 0, 0), .radius = r, .density = RHO});
        BondStore b;
        const BondParameters bp = bond(rb, 2e13, st);
        b.add(0, 1, bp);
        const double m = p.mass[0], inertia = p.inertia[0], a = r + 0.5 * gap;
        const double kn = bp.normal_stiffness * bp.area(), ks = bp.shear_stiffness * bp.area();
        const double kb = bp.normal_stiffness * bp.bending_inertia(),
                     kt = bp.shear_stiffness * bp.polar_inertia();
        const double expected =
            std::max({2 * kn / m, 2 * kt / inertia, 2 * kb / inertia, 2 * ks * (1 / m + a * a / inertia)});
        const BondSpectrum s = bond_network_spectrum(p, b);
        EXPECT_TRUE(s.converged);
        EXPECT_NEAR(s.omega_max_squared, expected, 1e-9 * expected) << "S_t = " << st;
        EXPECT_NEAR(s.critical_step(), 2.0 / std::sqrt(expected), 1e-9 * s.critical_step());
    }
}

// On a random cluster of 36 spheres of three sizes the Lanczos value matches the dense eigensolver's
// largest eigenvalue, from above (the top Ritz value plus its residual) and from below (the Ritz value
// itself). Tolerance 1e-6 relative: the residual criterion.
TEST(BondSpectrum, LanczosMatchesADenseEigensolverOnARandomCluster) {
    for (const unsigned seed : {1u, 2u, 3u}) {
        const Cluster c = random_cluster(seed);
        ASSERT_GT(c.b.size(), 60u);
        const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(dense_dynamic_matrix(c.p, c.b),
                                                                Eigen::EigenvaluesOnly);
        const double lambda = es.eigenvalues().maxCoeff();
        const BondSpectrum s = bond_network_spectrum(c.p, c.b);
        EXPECT_TRUE(s.converged);
        EXPECT_LE(s.ritz_value, lambda * (1 + 1e-12));
        EXPECT_GE(s.omega_max_squared, lambda * (1 - 1e-12));
        EXPECT_NEAR(s.omega_max_squared, lambda, 2e-6 * lambda) << "seed " << seed;
        // The row-sum bound is a bound, and a loose one here.
        EXPECT_GE(s.row_bound, lambda * (1 - 1e-12));
        EXPECT_GT(s.row_bound, 1.2 * lambda);
        // The dynamic matrix is symmetric: K is, and the scaling is by the same M^-1/2 on both sides.
        const Eigen::MatrixXd a = dense_dynamic_matrix(c.p, c.b);
        EXPECT_LT((a - a.transpose()).cwiseAbs().maxCoeff(), 1e-12 * a.cwiseAbs().maxCoeff());
    }
}

// Breaking bonds never raises omega_max (Weyl's inequality: a bond's block is positive semi-definite), the
// property that lets the set-up value bound a run. Bonds broken one at a time in a random order; tolerance
// the Lanczos tolerance.
TEST(BondSpectrum, BreakingBondsNeverRaisesTheHighestFrequency) {
    Cluster c = random_cluster(4);
    std::vector<std::size_t> order(c.b.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::shuffle(order.begin(), order.end(), std::mt19937_64(11));
    double previous = bond_network_spectrum(c.p, c.b).omega_max_squared;
    for (std::size_t k = 0; k + 1 < order.size(); k += 7) {
        c.b.intact[order[k]] = 0;
        const double now = bond_network_spectrum(c.p, c.b).omega_max_squared;
        EXPECT_LE(now, previous * (1 + 4e-6));
        previous = now;
    }
    for (std::size_t k = 0; k < order.size(); ++k) c.b.intact[k] = 0;
    const BondSpectrum none = bond_network_spectrum(c.p, c.b);
    EXPECT_EQ(none.omega_max_squared, 0.0);
    EXPECT_TRUE(std::isinf(none.critical_step()));
}

// A bond between coincident spheres has no direction: the stiffness is not finite, and the estimate stops
// with a NumericalError instead of returning a NaN step that would read as "no bonds".
TEST(BondSpectrum, ANonFiniteStiffnessIsANumericalError) {
    ParticleStore p;
    p.add({.position = Vec3(0, 0, 0), .radius = 1e-3, .density = RHO});
    p.add({.position = Vec3(0, 0, 0), .radius = 1e-3, .density = RHO});
    BondStore b;
    b.add(0, 1, bond(0.5e-3, 2e13, 8e12));
    EXPECT_THROW(bond_network_spectrum(p, b), NumericalError);
}

/// The largest total energy over `steps` steps of the cluster at `dt` relative to the start, or infinity
/// once the run blows up (a non-finite energy, or the engine stopping it).
double energy_growth(const Cluster& c, double dt, int steps) {
    ParticleStore p = c.p;
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (std::size_t i = 0; i < p.size(); ++i) {
        p.velocity[i] = 1e-3 * Vec3(u(rng), u(rng), u(rng));
        p.angular_velocity[i] = 1.0 * Vec3(u(rng), u(rng), u(rng));
    }
    Material ore{.name = "ore",
                 .density = RHO,
                 .youngs_modulus = 5e10,
                 .poisson_ratio = 0.25,
                 .restitution = 0.5,
                 .friction = 0.5};
    SimulationSettings s;
    s.dt = dt;
    s.threads = 1;
    s.domain_lo = Vec3(-1, -1, -1);
    s.domain_hi = Vec3(1, 1, 1);
    Simulation sim(std::move(p), MaterialTable({ore}, {}, NormalDamping::no_tension), s);
    sim.set_bonds(c.b);
    sim.refresh_forces();
    auto total = [&] {
        const EnergyLedger e = sim.energy();
        return e.kinetic_translational + e.kinetic_rotational + e.bond_elastic;
    };
    const double e0 = total();
    double most = 1.0;
    try {
        for (int k = 0; k < steps; ++k) {
            sim.step();
            const double e = total();
            if (!std::isfinite(e)) return std::numeric_limits<double>::infinity();
            most = std::max(most, e / e0);
            if (most > 1e12) return most;
        }
    } catch (const std::exception&) {
        return std::numeric_limits<double>::infinity();
    }
    return most;
}

// What the criterion is for: the engine's velocity Verlet step on a bonded cluster (no contacts, no
// damping) keeps the energy bounded at 0.98 of 2 / omega_max for 20,000 steps, and blows up at 1.02 of it
// within 5,000: the threshold is the criterion (measured on this cluster: growth 1.01 at 0.99, 1e12 at
// 1.01). Bounds: below, the true energy of a mode at omega dt near 2 swings far above its shadow energy,
// but the random start puts little energy in the top mode, so 1.5; above, growth past 1e6. Gershgorin's
// step, shorter here, is stable too.
TEST(BondSpectrum, VelocityVerletIsStableBelowTheCriticalStepAndBlowsUpAbove) {
    const Cluster c = random_cluster(6);
    const double critical = bond_network_spectrum(c.p, c.b).critical_step();
    EXPECT_LT(energy_growth(c, 0.98 * critical, 20000), 1.5);
    EXPECT_GT(energy_growth(c, 1.02 * critical, 5000), 1e6);
    const BondStepLimits g = bond_time_step_limits(c.p, c.b);
    EXPECT_LT(energy_growth(c, std::min(g.translational, g.rotational), 5000), 1.5);
}

// The report: time.bond_step = "spectral" gives one criterion, bond_spectral = 2 / omega_max, and carries
// omega_max^2. Tolerance: round-off. Damped bonds shorten it (f(zeta) < 1), and the damped step it reports
// is stable on the engine's explicit damped update.
TEST(BondSpectrum, TheSpectralCriterionReplacesGershgorinsInTheReport) {
    Cluster c = random_cluster(8);
    const BondSpectrum s = bond_network_spectrum(c.p, c.b);
    TimeStepReport r;
    r.safety_factor = 0.8;
    add_bond_criteria(r, c.p, c.b, BondStepMethod::spectral);
    ASSERT_EQ(r.criteria.size(), 1u);
    EXPECT_EQ(r.criteria[0].name, "bond_spectral");
    EXPECT_NEAR(r.criteria[0].value, s.critical_step(), 1e-12 * s.critical_step());
    EXPECT_NEAR(r.stable, 0.8 * s.critical_step(), 1e-12 * s.critical_step());
    EXPECT_NEAR(r.bond_omega_squared, s.omega_max_squared, 1e-12 * s.omega_max_squared);

    TimeStepReport gershgorin;
    add_bond_criteria(gershgorin, c.p, c.b);
    EXPECT_EQ(gershgorin.bond_omega_squared, 0.0);
    EXPECT_EQ(gershgorin.criteria.size(), 2u);

    for (std::size_t k = 0; k < c.b.size(); ++k) c.b.params[k].damping_ratio = 0.5;
    TimeStepReport damped;
    add_bond_criteria(damped, c.p, c.b, BondStepMethod::spectral);
    const double step = damped.criteria[0].value;
    EXPECT_LT(step, 0.9 * s.critical_step());
    EXPECT_NEAR(damped.bond_omega_squared, 4.0 / (step * step), 1e-12 * damped.bond_omega_squared);
    EXPECT_LT(energy_growth(c, 0.98 * step, 20000), 1.5);
}

}  // namespace
