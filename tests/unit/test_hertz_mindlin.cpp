// Unit tests of the Hertz-Mindlin (no slip) law, HertzMindlin::respond (physics/contact/hertz_mindlin.hpp).
//
// Expected values are derived here from the formulas of models.md §2 (EDEM / MUSEN form), never taken
// from the code's output. Inputs are of the size of Chung & Ooi Test 1 (glass, R* = 5 mm, E* = 25 GPa).
#include "physics/contact/hertz_mindlin.hpp"
#include "support/contact_lanes.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace {

using ob::ContactHistory;
using ob::ContactKinematics;
using ob::ContactResponse;
using ob::HertzMindlin;
using ob::PairCoefficients;
using ob::RollingModel;
using ob::Vec3;

constexpr double e_star = 2.5e10;                            // Pa
constexpr double g_star = 1.0e10;                            // Pa
constexpr double r_star = 5e-3;                              // m
constexpr double m_star = 5.86e-3;                           // kg
constexpr double damping_factor = 2.0 * 0.9128709291752769;  // 2 sqrt(5/6), sqrt(5/6) = 0.91287...

/// beta = ln e / sqrt(ln^2 e + pi^2) (<= 0), EDEM's mapping from restitution (models.md §2).
double beta_of(double e) {
    const double l = std::log(e);
    return l / std::sqrt(l * l + std::numbers::pi * std::numbers::pi);
}

PairCoefficients coefficients(double restitution, double friction = 0.3, double rolling_friction = 0.0) {
    PairCoefficients c;
    c.effective_youngs = e_star;
    c.effective_shear = g_star;
    c.restitution = restitution;
    c.damping_ratio = -beta_of(restitution);  // |beta|; e -> beta is the table's job
    c.friction = friction;
    c.rolling_friction = rolling_friction;
    return c;
}

double f_elastic(double d) { return 4.0 / 3.0 * e_star * std::sqrt(r_star) * std::pow(d, 1.5); }
double s_normal(double d) { return 2.0 * e_star * std::sqrt(r_star * d); }
double s_tangential(double d) { return 8.0 * g_star * std::sqrt(r_star * d); }

/// Two spheres of radii 2R*, touching along `normal` with overlap d; everything at rest.
ContactKinematics at_rest(double d, const Vec3& normal = Vec3::UnitZ()) {
    ContactKinematics k;
    k.overlap = d;
    k.normal = normal.normalized();
    const double r = 2.0 * r_star;
    k.lever_i = -(r - 0.5 * d) * k.normal;
    k.lever_j = (r - 0.5 * d) * k.normal;
    k.effective_radius = r_star;
    k.effective_mass = m_star;
    k.rolling_inertia = 1e-6;
    return k;
}

/// Sets the contact-point velocity and the spins; the end-of-step values used by the viscous terms are
/// set equal (a steady state), unless a test sets them apart on purpose.
void set_motion(ContactKinematics& k, const Vec3& v, const Vec3& w_i = Vec3::Zero(),
                const Vec3& w_j = Vec3::Zero()) {
    k.relative_velocity = v;
    k.damping_velocity = v;
    k.angular_velocity_i = w_i;
    k.damping_angular_velocity_i = w_i;
    k.angular_velocity_j = w_j;
    k.damping_angular_velocity_j = w_j;
}

Vec3 random_unit(std::mt19937_64& rng) {
    std::normal_distribution<double> g(0.0, 1.0);
    return Vec3(g(rng), g(rng), g(rng)).normalized();
}

/// Unit vector orthogonal to n.
Vec3 tangent_of(const Vec3& n, const Vec3& hint) { return (hint - hint.dot(n) * n).normalized(); }

void expect_vec_near(const Vec3& actual, const Vec3& expected, double tol, const char* what) {
    EXPECT_LE((actual - expected).norm(), tol)
        << what << ": actual " << actual.transpose() << ", expected " << expected.transpose();
}

/// A random contact state: overlap, normal, velocities, spins, levers, history (possibly beyond the
/// Coulomb and rolling limits, so that every branch is visited).
struct RandomCase {
    ContactKinematics kin;
    ContactHistory history;
    PairCoefficients coeff;
    double dt = 0.0;
};

RandomCase random_case(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    RandomCase c;
    const double d = r_star * std::pow(10.0, -5.0 + 3.0 * u(rng));  // 1e-5 .. 1e-2 R*
    const double ri = r_star * (1.2 + 2.0 * u(rng));
    const double rj = 1.0 / (1.0 / r_star - 1.0 / ri);
    c.kin.overlap = d;
    c.kin.normal = random_unit(rng);
    c.kin.lever_i = -(ri - 0.5 * d) * c.kin.normal;
    c.kin.lever_j = (rj - 0.5 * d) * c.kin.normal;
    set_motion(c.kin, (5.0 * u(rng)) * random_unit(rng), (100.0 * u(rng)) * random_unit(rng),
               (100.0 * u(rng)) * random_unit(rng));
    // End-of-step velocities differ from the mid-step ones by an acceleration over half a step.
    c.kin.damping_velocity += (0.5 * u(rng)) * random_unit(rng);
    c.kin.damping_angular_velocity_i += (10.0 * u(rng)) * random_unit(rng);
    c.kin.damping_angular_velocity_j += (10.0 * u(rng)) * random_unit(rng);
    c.kin.effective_radius = r_star;
    c.kin.effective_mass = m_star * (0.2 + u(rng));
    c.kin.rolling_inertia = 1e-7 * (0.5 + u(rng));
    const Vec3& n = c.kin.normal;
    c.history.tangential = (d * std::pow(10.0, -3.0 + 3.0 * u(rng))) * tangent_of(n, random_unit(rng));
    c.history.rolling = (0.05 * u(rng)) * tangent_of(n, random_unit(rng));
    c.coeff = coefficients(0.05 + 0.95 * u(rng), 0.6 * u(rng), 0.2 * u(rng));
    c.dt = 1e-7 * (0.1 + u(rng));
    return c;
}

// (a) F = -dU/dd for the normal spring: the elastic force equals the central difference of the energy.
// Reference: F_n = 4/3 E* sqrt(R*) d^{3/2}, U = 8/15 E* sqrt(R*) d^{5/2}. Tolerance 1e-7: the step h =
// 1e-4 d gives a truncation error of (h/d)^2/8 ~ 1e-9 and round-off ~1e-12.
TEST(HertzMindlin, NormalForceIsMinusEnergyGradient) {
    for (double d : {1e-8, 1e-6, 2.7e-5, 2.7e-4}) {
        const double h = 1e-4 * d;
        const double fd = (HertzMindlin::normal_elastic_energy(e_star, r_star, d + h) -
                           HertzMindlin::normal_elastic_energy(e_star, r_star, d - h)) /
                          (2.0 * h);
        const double f = HertzMindlin::normal_elastic_force(e_star, r_star, d);
        EXPECT_NEAR(f, fd, 1e-7 * f) << "d = " << d;
        EXPECT_NEAR(f, f_elastic(d), 1e-14 * f) << "d = " << d;
    }
}

// (a) With e = 1 and no motion respond() reports F_n = 4/3 E* sqrt(R*) d^{3/2} along n and stored
// energy 8/15 E* sqrt(R*) d^{5/2}. Reference: Hertz (models.md §2). Tolerance 1e-13: same formula,
// different operation order.
TEST(HertzMindlin, ElasticNormalResponse) {
    const HertzMindlin law;
    for (double d : {1e-7, 1e-5, 2.7e-4}) {
        ContactHistory h;
        const ContactKinematics k = at_rest(d, Vec3(1.0, -2.0, 0.5));
        const ContactResponse r = law.respond(k, coefficients(1.0), h, 1e-7);
        const double f = f_elastic(d);
        const double u = 8.0 / 15.0 * e_star * std::sqrt(r_star) * std::pow(d, 2.5);
        EXPECT_NEAR(r.normal_force, f, 1e-13 * f);
        expect_vec_near(r.force, f * k.normal, 1e-13 * f, "force");
        EXPECT_NEAR(r.elastic_energy, u, 1e-13 * u);
        EXPECT_EQ(r.dissipation_power, 0.0);
        EXPECT_EQ(r.torque_i, Vec3::Zero());
        EXPECT_EQ(r.torque_j, Vec3::Zero());
    }
}

// (b) Below the Coulomb limit with e = 1: F_t = -S_t delta_t with S_t = 8 G* sqrt(R* d); the history
// grows by v_t dt first; energy adds 1/2 S_t |delta_t|^2; torques are lever x F_t. Reference: Mindlin
// no-slip spring (models.md §2). Tolerance 1e-13 relative: closed form, round-off only.
TEST(HertzMindlin, TangentialSpringBelowCoulombLimit) {
    const HertzMindlin law;
    const double d = 1e-5;
    const ContactKinematics base = at_rest(d);
    const double s_t = s_tangential(d);
    const double dt = 1e-7;
    const Vec3 v_t(0.3, -0.1, 0.0);
    const Vec3 delta0(2e-7, 1e-7, 0.0);  // S_t |delta| ~ 4 N < mu F_n ~ 22 N

    ContactKinematics k = base;
    set_motion(k, v_t - 0.01 * k.normal);  // small normal part: no damping at e = 1 anyway
    ContactHistory h;
    h.tangential = delta0;
    const ContactResponse r = law.respond(k, coefficients(1.0), h, dt);
    const Vec3 delta = delta0 + v_t * dt;
    const Vec3 f_t = -s_t * delta;
    ASSERT_LT(f_t.norm(), 0.3 * f_elastic(d));
    expect_vec_near(h.tangential, delta, 1e-13 * delta.norm(), "history");
    expect_vec_near(r.force, f_elastic(d) * k.normal + f_t, 1e-13 * f_elastic(d), "force");
    expect_vec_near(r.torque_i, k.lever_i.cross(f_t), 1e-13 * k.lever_i.norm() * f_t.norm(), "torque_i");
    expect_vec_near(r.torque_j, k.lever_j.cross(-f_t), 1e-13 * k.lever_j.norm() * f_t.norm(), "torque_j");
    const double u =
        8.0 / 15.0 * e_star * std::sqrt(r_star) * std::pow(d, 2.5) + 0.5 * s_t * delta.squaredNorm();
    EXPECT_NEAR(r.elastic_energy, u, 1e-13 * u);
    // No damping (e = 1) and no slip: the dissipation is only the spring's energy gained as the approach
    // (v_n = -0.01 m/s) raises S_t from its value at d - 0.01 dt, at the history before the step.
    const double gained = 0.5 * (s_t - s_tangential(d - 0.01 * dt)) * delta0.squaredNorm();
    EXPECT_NEAR(r.dissipation_power, -gained / dt, 1e-9 * gained / dt);
}

// (b) dU/d(delta_t) = -F_t: central difference of the reported elastic energy over the history along
// both tangent directions. Reference: the spring energy 1/2 S_t |delta_t|^2. Tolerance 1e-7 relative:
// U is quadratic in delta_t (no truncation error); round-off of the total energy over 2h is ~1e-9.
TEST(HertzMindlin, TangentialForceIsMinusEnergyGradient) {
    const HertzMindlin law;
    const double d = 1e-5;
    const Vec3 n = Vec3(0.3, 0.4, -1.0).normalized();
    const ContactKinematics k = at_rest(d, n);
    const Vec3 t1 = tangent_of(n, Vec3::UnitX());
    const Vec3 t2 = n.cross(t1);
    const Vec3 delta0 = 1.5e-7 * t1 - 0.8e-7 * t2;
    const PairCoefficients c = coefficients(1.0);

    ContactHistory h0;
    h0.tangential = delta0;
    const ContactResponse r0 = law.respond(k, c, h0, 0.0);
    const Vec3 f_t = r0.force - r0.force.dot(n) * n;
    const double step = 1e-3 * delta0.norm();
    for (const Vec3& t : {t1, t2}) {
        ContactHistory hp;
        hp.tangential = delta0 + step * t;
        ContactHistory hm;
        hm.tangential = delta0 - step * t;
        const double up = law.respond(k, c, hp, 0.0).elastic_energy;
        const double um = law.respond(k, c, hm, 0.0).elastic_energy;
        const double du = (up - um) / (2.0 * step);
        EXPECT_NEAR(du, -f_t.dot(t), 1e-7 * f_t.norm());
    }
}

// (c) Coulomb limit: a large history gives |F_t| = mu |F_n| exactly, along -delta_t, and the history
// is re-set to -F_t / S_t; with damping the limit uses the total (damped) normal force (MUSEN).
// Reference: models.md §2. Tolerance 1e-13 relative: closed form, round-off only.
TEST(HertzMindlin, CoulombLimit) {
    const HertzMindlin law;
    const double d = 1e-5;
    const double mu = 0.35;
    const double s_t = s_tangential(d);
    for (double e : {1.0, 0.5}) {
        ContactKinematics k = at_rest(d, Vec3(-1.0, 0.2, 0.1));
        const double v_n = -0.5;  // approaching: damping adds to the repulsion
        set_motion(k, v_n * k.normal);
        const double f_n =
            f_elastic(d) - damping_factor * (-beta_of(e)) * std::sqrt(s_normal(d) * m_star) * v_n;
        ContactHistory h;
        const Vec3 dir = tangent_of(k.normal, Vec3(0.0, 1.0, 1.0));
        h.tangential = 1e-5 * dir;  // S_t |delta| ~ 180 N >> mu F_n
        const ContactResponse r = law.respond(k, coefficients(e, mu), h, 1e-7);
        EXPECT_NEAR(r.normal_force, f_n, 1e-13 * f_n) << "e = " << e;
        const Vec3 f_t = r.force - r.normal_force * k.normal;
        EXPECT_NEAR(f_t.norm(), mu * f_n, 1e-13 * mu * f_n) << "e = " << e;
        expect_vec_near(f_t, -mu * f_n * dir, 1e-13 * mu * f_n, "slip force direction");
        expect_vec_near(h.tangential, -f_t / s_t, 1e-13 * h.tangential.norm(), "history after slip");
        const double u_t = 0.5 * s_t * h.tangential.squaredNorm();
        const double u = 8.0 / 15.0 * e_star * std::sqrt(r_star) * std::pow(d, 2.5) + u_t;
        EXPECT_NEAR(r.elastic_energy, u, 1e-13 * u);
    }
}

// (c) Dissipation while slipping = work done on the contact minus the change of spring energy: mu F_n
// |v_t| in steady sliding; when the limit has dropped to a third and the motion reverses, the spring's
// release minus the work friction does on the bodies, mu F_n (4 L - u dt)/dt with L = mu F_n / S_t,
// where -F_t . v_t would be negative. Reference: energy balance of the slip step, derived here; e = 1 so
// no damping enters. Tolerance 1e-9 relative: differences of spring lengths ~1e3 times the slip.
TEST(HertzMindlin, SlipDissipation) {
    const HertzMindlin law;
    const double d = 1e-5;
    const double mu = 0.3;
    const double dt = 1e-7;
    const double u = 0.8;
    const double f_limit = mu * f_elastic(d);
    const double s_t = s_tangential(d);
    const ContactKinematics base = at_rest(d);
    const Vec3 x = Vec3::UnitX();

    ContactKinematics k = base;
    set_motion(k, u * x);
    ContactHistory h;
    h.tangential = (f_limit / s_t) * x;  // at the limit, loaded along the motion
    const ContactResponse steady = law.respond(k, coefficients(1.0, mu), h, dt);
    EXPECT_NEAR(steady.dissipation_power, f_limit * u, 1e-9 * f_limit * u);
    expect_vec_near(h.tangential, (f_limit / s_t) * x, 1e-12 * f_limit / s_t, "steady sliding spring");

    set_motion(k, -u * x);
    h.tangential = (3.0 * f_limit / s_t) * x;  // the limit dropped to a third since the spring was set
    const ContactResponse reverse = law.respond(k, coefficients(1.0, mu), h, dt);
    const double l = f_limit / s_t;
    const double released = 0.5 * s_t * (9.0 * l * l - l * l);  // spring energy given up in the step
    const double work_on_bodies = f_limit * u * dt;             // friction pushes along the motion
    const double expected = (released - work_on_bodies) / dt;
    EXPECT_NEAR(expected, f_limit * (4.0 * l - u * dt) / dt, 1e-12 * expected);
    EXPECT_NEAR(reverse.dissipation_power, expected, 1e-9 * expected);
    EXPECT_GT(reverse.force.dot(k.relative_velocity), 0.0) << "friction pushes along the motion here";
}

// (d) Damping: F_n^d = -2 sqrt(5/6) beta sqrt(S_n m*) v_n opposes v_n, and the tangential analogue
// with S_t; the dissipation is F_d . v_rel. Reference: EDEM Hertz-Mindlin (models.md §2), beta from e
// computed here. Tolerance 1e-12 relative: closed form, round-off only.
TEST(HertzMindlin, DampingForces) {
    const HertzMindlin law;
    const double d = 1e-5;
    const double dt = 1e-7;
    for (double e : {0.9, 0.5, 0.2}) {
        for (double v_n : {-1.3, 0.3}) {
            ContactKinematics k = at_rest(d, Vec3(0.2, 1.0, 0.3));
            const Vec3 t = tangent_of(k.normal, Vec3::UnitX());
            const double v_t = 0.005;  // small: stays below the Coulomb limit
            set_motion(k, v_n * k.normal + v_t * t);
            ContactHistory h;
            const ContactResponse r = law.respond(k, coefficients(e, 0.5), h, dt);
            const double c_n = damping_factor * std::abs(beta_of(e)) * std::sqrt(s_normal(d) * m_star);
            const double c_t = damping_factor * std::abs(beta_of(e)) * std::sqrt(s_tangential(d) * m_star);
            const double f_damp = r.normal_force - f_elastic(d);
            EXPECT_NEAR(std::abs(f_damp), c_n * std::abs(v_n), 1e-12 * c_n * std::abs(v_n));
            EXPECT_LT(f_damp * v_n, 0.0) << "normal damping must oppose v_n";
            const Vec3 f_t = r.force - r.normal_force * k.normal;
            const Vec3 f_t_expected = (-s_tangential(d) * v_t * dt - c_t * v_t) * t;
            ASSERT_LT(f_t_expected.norm(), 0.5 * std::abs(r.normal_force));
            expect_vec_near(f_t, f_t_expected, 1e-12 * f_t_expected.norm(), "tangential damping");
            const double p = c_n * v_n * v_n + c_t * v_t * v_t;
            EXPECT_NEAR(r.dissipation_power, p, 1e-12 * p);
        }
    }
}

// (d) The viscous terms act on the end-of-step velocity (damping_velocity) while the spring history
// advances with the mid-step relative_velocity (velocity Verlet, kinematics doc in the header).
// Reference: models.md §2 formulas with the two velocities. Tolerance 1e-12 relative: closed form.
TEST(HertzMindlin, ViscousTermsUseEndOfStepVelocity) {
    const HertzMindlin law;
    const double d = 1e-5;
    const double dt = 1e-7;
    const double e = 0.5;
    ContactKinematics k = at_rest(d, Vec3(0.3, -0.2, 1.0));
    const Vec3 t = tangent_of(k.normal, Vec3::UnitY());
    set_motion(k, -0.5 * k.normal + 0.01 * t);
    k.damping_velocity = -0.4 * k.normal + 0.004 * t;
    ContactHistory h;
    const ContactResponse r = law.respond(k, coefficients(e, 0.5), h, dt);
    const double c_n = damping_factor * std::abs(beta_of(e)) * std::sqrt(s_normal(d) * m_star);
    const double c_t = damping_factor * std::abs(beta_of(e)) * std::sqrt(s_tangential(d) * m_star);
    const double f_n = f_elastic(d) + c_n * 0.4;
    EXPECT_NEAR(r.normal_force, f_n, 1e-12 * f_n);
    expect_vec_near(h.tangential, 0.01 * dt * t, 1e-12 * 0.01 * dt, "history advances with v_mid");
    const Vec3 f_t = (-s_tangential(d) * 0.01 * dt - c_t * 0.004) * t;
    expect_vec_near(r.force - r.normal_force * k.normal, f_t, 1e-12 * f_t.norm(), "tangential force");
    const double p = c_n * 0.4 * 0.4 + c_t * 0.004 * 0.004;
    EXPECT_NEAR(r.dissipation_power, p, 1e-12 * p);
}

// (d) The dissipation power is never negative over random states that visit every branch (stick, slip,
// rolling limits, clipping), except in the damped-slip transient documented in respond(): there the
// re-set spring may be loaded by at most the stretch c_t |v_t| / S_t that the damping adds to the trial
// force, so P >= -|F_t| c_t |v_t,end| / (S_t dt), which is 0 for e = 1 (a third of the cases). Reference:
// the ContactResponse contract and the slip note in respond(). Tolerance: rounding of the difference of
// two spring lengths, 1e-12 |F_t| (|delta_t| + |v_t| dt) / dt, plus 1e-12 of the largest power term.
TEST(HertzMindlin, DissipationPowerSign) {
    std::mt19937_64 rng(20240611);
    int slipped_elastic = 0;
    int slipped_damped = 0;
    for (int trial = 0; trial < 30000; ++trial) {
        RandomCase c = random_case(rng);
        if (trial % 3 == 0) c.coeff = coefficients(1.0, c.coeff.friction, c.coeff.rolling_friction);
        HertzMindlin law;
        law.rolling = static_cast<RollingModel>(trial % 3 == 0 ? (trial / 3) % 3 : trial % 3);
        law.rolling_viscous_ratio = (trial / 9) % 2 == 0 ? 0.0 : 0.3;
        law.clip_attractive = (trial / 18) % 2 == 0;
        const ContactKinematics& k = c.kin;
        const Vec3 n = k.normal;
        const double history_in = c.history.tangential.norm();
        const ContactResponse r = law.respond(k, c.coeff, c.history, c.dt);
        ASSERT_TRUE(std::isfinite(r.dissipation_power));
        ASSERT_GE(r.elastic_energy, 0.0);

        const Vec3 f_t = r.force - r.normal_force * n;
        const Vec3 v_t = k.relative_velocity - k.relative_velocity.dot(n) * n;
        const Vec3 v_t_end = k.damping_velocity - k.damping_velocity.dot(n) * n;
        const double s_t = s_tangential(k.overlap);
        const double c_t = damping_factor * c.coeff.damping_ratio * std::sqrt(s_t * k.effective_mass);
        const double f_limit = c.coeff.friction * std::max(r.normal_force, 0.0);
        if (f_t.norm() >= f_limit * (1.0 - 1e-12) && f_limit > 0.0)
            ++(c.coeff.damping_ratio > 0.0 ? slipped_damped : slipped_elastic);
        const double bound = f_t.norm() * c_t * v_t_end.norm() / (s_t * c.dt);
        // The spring's energy gained from the stiffness change at a fixed history (booked as negative
        // dissipation): S_t,prev at d + v_n dt; the history is tangent already, so its rotation keeps it.
        const double d_prev = std::max(k.overlap + k.relative_velocity.dot(n) * c.dt, 0.0);
        const double stiffening = 0.5 * (s_t - s_tangential(d_prev)) * history_in * history_in / c.dt;
        const double scale = std::max({std::abs(r.normal_force) * k.damping_velocity.norm(),
                                       r.torque_i.norm() * k.angular_velocity_i.norm(),
                                       r.torque_j.norm() * k.angular_velocity_j.norm(),
                                       r.torque_i.norm() * k.damping_angular_velocity_i.norm(),
                                       r.torque_j.norm() * k.damping_angular_velocity_j.norm()});
        const double slack = 1e-12 * f_t.norm() * (history_in + v_t.norm() * c.dt) / c.dt + 1e-12 * scale;
        ASSERT_GE(r.dissipation_power, -bound - std::max(stiffening, 0.0) - slack)
            << "trial " << trial << ", e = " << c.coeff.restitution << ", rolling "
            << static_cast<int>(law.rolling);
    }
    EXPECT_GT(slipped_elastic, 1000) << "the random cases should visit the undamped slip branch often";
    EXPECT_GT(slipped_damped, 1000) << "the random cases should visit the damped slip branch often";
}

// The Mindlin spring's energy S_t/2 |delta_t|^2 changes with the overlap at a fixed delta_t without any
// work (S_t = 8 G* sqrt(R* d)); the dissipation books that change, so that the dissipation is the work done
// on the contact minus the change of its stored energy. A contact sheared at d1 (below the Coulomb limit)
// is pressed to d2 = 1.5 d1 in one step with no tangential motion and no damping: the tangential force
// grows by sqrt(1.5) without work, and the booked dissipation is -(S_t(d2) - S_t(d1))/2 |delta_t|^2; then
// pulled back to d1, +the same. Reference: the formulas; tolerance 1e-9 relative (round-off).
TEST(HertzMindlin, StiffnessChangeOfTheTangentialSpringIsBooked) {
    const HertzMindlin law;
    const double d1 = 1e-5, d2 = 1.5e-5, dt = 1e-7;
    const Vec3 x = Vec3::UnitX();
    const PairCoefficients c = coefficients(1.0, 0.5);
    ContactHistory h;
    h.tangential = 0.1 * f_elastic(d1) / s_tangential(d1) * x;  // a fifth of the Coulomb limit
    const double delta2 = h.tangential.squaredNorm();
    const double gained = 0.5 * (s_tangential(d2) - s_tangential(d1)) * delta2;
    ContactKinematics k = at_rest(d2);
    set_motion(k, Vec3(0, 0, -(d2 - d1) / dt));  // approaching along n = +z (i minus j)
    const ContactResponse pressed = law.respond(k, c, h, dt);
    EXPECT_NEAR(pressed.dissipation_power * dt, -gained, 1e-9 * gained);
    expect_vec_near(pressed.force - pressed.normal_force * k.normal, -s_tangential(d2) * h.tangential,
                    1e-12 * s_tangential(d2) * h.tangential.norm(), "tangential force at d2");
    k = at_rest(d1);
    set_motion(k, Vec3(0, 0, (d2 - d1) / dt));
    const ContactResponse released = law.respond(k, c, h, dt);
    EXPECT_NEAR(released.dissipation_power * dt, gained, 1e-9 * gained);
}

// (e) clip_attractive: a fast separation with a small overlap makes the damped normal force negative;
// with the option it is clipped to 0 (no tension), without it the attraction is kept (EDEM).
// Reference: verification.md §1.2 (tail allowed vs clipped). Exact: the clip sets the value to 0.
TEST(HertzMindlin, ClipAttractive) {
    const double d = 1e-7;
    ContactKinematics k = at_rest(d, Vec3(0.0, 1.0, 0.0));
    const double v_n = 2.0;  // separating
    set_motion(k, v_n * k.normal);
    const PairCoefficients c = coefficients(0.3, 0.4);
    const double f_n =
        f_elastic(d) - damping_factor * std::abs(beta_of(0.3)) * std::sqrt(s_normal(d) * m_star) * v_n;
    ASSERT_LT(f_n, 0.0);

    HertzMindlin tail;
    tail.clip_attractive = false;
    ContactHistory h1;
    const ContactResponse r1 = tail.respond(k, c, h1, 1e-7);
    EXPECT_NEAR(r1.normal_force, f_n, 1e-12 * std::abs(f_n));
    EXPECT_LT(r1.force.dot(k.normal), 0.0);

    HertzMindlin clipped;
    clipped.clip_attractive = true;
    ContactHistory h2;
    const ContactResponse r2 = clipped.respond(k, c, h2, 1e-7);
    EXPECT_EQ(r2.normal_force, 0.0);
    EXPECT_EQ(r2.force, Vec3::Zero());
    // The damper then absorbs exactly the elastic force: dissipation F_el v_n.
    EXPECT_NEAR(r2.dissipation_power, f_elastic(d) * v_n, 1e-12 * f_elastic(d) * v_n);
}

/// The same contact seen from body j: normal, relative velocity and history negated, levers and spins
/// swapped.
RandomCase swapped(const RandomCase& c) {
    RandomCase s = c;
    s.kin.normal = -c.kin.normal;
    s.kin.relative_velocity = -c.kin.relative_velocity;
    s.kin.damping_velocity = -c.kin.damping_velocity;
    s.kin.damping_angular_velocity_i = c.kin.damping_angular_velocity_j;
    s.kin.damping_angular_velocity_j = c.kin.damping_angular_velocity_i;
    s.kin.lever_i = c.kin.lever_j;
    s.kin.lever_j = c.kin.lever_i;
    s.kin.angular_velocity_i = c.kin.angular_velocity_j;
    s.kin.angular_velocity_j = c.kin.angular_velocity_i;
    s.history.tangential = -c.history.tangential;
    s.history.rolling = -c.history.rolling;
    return s;
}

// (f) Swap symmetry: from j's point of view the force is opposite and the torques swap; scalars and
// the (negated) history agree. Reference: Newton's third law and the sign conventions of the header.
// Tolerance 1e-13 relative: negation is exact in IEEE arithmetic, only operation order may differ.
TEST(HertzMindlin, SwapSymmetry) {
    std::mt19937_64 rng(7);
    for (int trial = 0; trial < 600; ++trial) {
        const RandomCase a = random_case(rng);
        RandomCase b = swapped(a);
        RandomCase a2 = a;
        HertzMindlin law;
        law.rolling = static_cast<RollingModel>(trial % 3);
        law.rolling_viscous_ratio = 0.3;
        const ContactResponse ra = law.respond(a2.kin, a2.coeff, a2.history, a2.dt);
        const ContactResponse rb = law.respond(b.kin, b.coeff, b.history, b.dt);
        const double fs = 1e-13 * ra.force.norm();
        const double ts = 1e-13 * std::max(ra.torque_i.norm(), ra.torque_j.norm()) + 1e-300;
        expect_vec_near(rb.force, -ra.force, fs, "force");
        expect_vec_near(rb.torque_i, ra.torque_j, ts, "torque_i");
        expect_vec_near(rb.torque_j, ra.torque_i, ts, "torque_j");
        EXPECT_NEAR(rb.normal_force, ra.normal_force, 1e-13 * std::abs(ra.normal_force));
        EXPECT_NEAR(rb.elastic_energy, ra.elastic_energy, 1e-13 * ra.elastic_energy);
        EXPECT_NEAR(rb.dissipation_power, ra.dissipation_power,
                    1e-13 * std::abs(ra.dissipation_power) + 1e-300);
        expect_vec_near(b.history.tangential, -a2.history.tangential, 1e-13 * a2.history.tangential.norm(),
                        "tangential history");
        expect_vec_near(b.history.rolling, -a2.history.rolling, 1e-13 * a2.history.rolling.norm(),
                        "rolling history");
        if (testing::Test::HasFailure()) FAIL() << "trial " << trial;
    }
}

/// Rotation from a random unit quaternion (uniform on SO(3)).
Eigen::Matrix3d random_rotation(std::mt19937_64& rng) {
    std::normal_distribution<double> g(0.0, 1.0);
    ob::Quat q(g(rng), g(rng), g(rng), g(rng));
    q.normalize();
    return q.toRotationMatrix();
}

// (g) Rotation invariance: rotating every input vector (normal, velocities, spins, levers, history)
// rotates every output vector and leaves the scalars unchanged. Reference: frame indifference of the
// law. Tolerance 1e-12 relative: a rotation perturbs each input by a few ulp.
TEST(HertzMindlin, RotationCovariance) {
    std::mt19937_64 rng(11);
    for (int trial = 0; trial < 600; ++trial) {
        RandomCase a = random_case(rng);
        const Eigen::Matrix3d q = random_rotation(rng);
        RandomCase b = a;
        b.kin.normal = q * a.kin.normal;
        b.kin.relative_velocity = q * a.kin.relative_velocity;
        b.kin.damping_velocity = q * a.kin.damping_velocity;
        b.kin.damping_angular_velocity_i = q * a.kin.damping_angular_velocity_i;
        b.kin.damping_angular_velocity_j = q * a.kin.damping_angular_velocity_j;
        b.kin.lever_i = q * a.kin.lever_i;
        b.kin.lever_j = q * a.kin.lever_j;
        b.kin.angular_velocity_i = q * a.kin.angular_velocity_i;
        b.kin.angular_velocity_j = q * a.kin.angular_velocity_j;
        b.history.tangential = q * a.history.tangential;
        b.history.rolling = q * a.history.rolling;
        HertzMindlin law;
        law.rolling = static_cast<RollingModel>(trial % 3);
        law.rolling_viscous_ratio = 0.3;
        // The dissipation holds the change of the spring's energy with its stiffness, a difference of two
        // energies: its round-off is relative to the spring's energy per step.
        const double spring = 0.5 * s_tangential(a.kin.overlap) * a.history.tangential.squaredNorm() / a.dt;
        const ContactResponse ra = law.respond(a.kin, a.coeff, a.history, a.dt);
        const ContactResponse rb = law.respond(b.kin, b.coeff, b.history, b.dt);
        const double ts = 1e-12 * std::max(ra.torque_i.norm(), ra.torque_j.norm()) + 1e-300;
        expect_vec_near(rb.force, q * ra.force, 1e-12 * ra.force.norm(), "force");
        expect_vec_near(rb.torque_i, q * ra.torque_i, ts, "torque_i");
        expect_vec_near(rb.torque_j, q * ra.torque_j, ts, "torque_j");
        EXPECT_NEAR(rb.normal_force, ra.normal_force, 1e-12 * std::abs(ra.normal_force));
        EXPECT_NEAR(rb.elastic_energy, ra.elastic_energy, 1e-12 * ra.elastic_energy);
        EXPECT_NEAR(rb.dissipation_power, ra.dissipation_power,
                    1e-12 * (std::abs(ra.dissipation_power) + spring) + 1e-300);
        expect_vec_near(b.history.tangential, q * a.history.tangential, 1e-12 * a.history.tangential.norm(),
                        "tangential history");
        expect_vec_near(b.history.rolling, q * a.history.rolling, 1e-12 * a.history.rolling.norm() + 1e-300,
                        "rolling history");
        if (testing::Test::HasFailure()) FAIL() << "trial " << trial;
    }
}

// (h) When the normal turns, the tangential history is projected onto the new tangent plane and
// rescaled to its old length (MUSEN), then acts as F_t = -S_t delta_t. Reference: models.md §2.
// Tolerance 1e-14 relative: one projection and one rescale.
TEST(HertzMindlin, HistoryRotatedIntoTangentPlane) {
    const HertzMindlin law;
    const double d = 1e-5;
    const Vec3 n0 = Vec3::UnitZ();
    const Vec3 delta0(2e-7, -1e-7, 0.0);
    for (double angle_deg : {0.5, 10.0, 60.0}) {
        const double a = angle_deg * std::numbers::pi / 180.0;
        const Vec3 n1 = Eigen::AngleAxisd(a, Vec3(1.0, 1.0, 0.0).normalized()) * n0;
        ContactHistory h;
        h.tangential = delta0;
        const ContactResponse r = law.respond(at_rest(d, n1), coefficients(1.0), h, 1e-7);
        EXPECT_NEAR(h.tangential.dot(n1), 0.0, 1e-14 * delta0.norm()) << angle_deg;
        EXPECT_NEAR(h.tangential.norm(), delta0.norm(), 1e-14 * delta0.norm()) << angle_deg;
        const Vec3 dir = (delta0 - delta0.dot(n1) * n1).normalized();
        expect_vec_near(h.tangential, delta0.norm() * dir, 1e-14 * delta0.norm(), "rotated history");
        const Vec3 f_t = r.force - r.normal_force * n1;
        expect_vec_near(f_t, -s_tangential(d) * delta0.norm() * dir, 1e-13 * s_tangential(d) * delta0.norm(),
                        "tangential force");
    }
}

// (i) Constant-torque rolling resistance (EDEM type A): each body gets mu_r F_el |lever| against its
// own spin, with the elastic normal force even when damping acts. Reference: models.md §2 (EDEM
// "Standard", MUSEN uses F_el). Tolerance 1e-13 relative: closed form.
TEST(HertzMindlin, ConstantTorqueRolling) {
    HertzMindlin law;
    law.rolling = RollingModel::constant_torque;
    const double d = 1e-5;
    const double mu_r = 0.08;
    ContactKinematics k = at_rest(d, Vec3(0.0, 0.6, 0.8));
    k.lever_i *= 0.7;  // unequal levers: each body uses its own
    // Normal motion only (no tangential force or torque) and spins.
    set_motion(k, -0.2 * k.normal, Vec3(3.0, -1.0, 2.0), Vec3(-0.5, 4.0, 1.0));
    ContactHistory h;
    const ContactResponse r = law.respond(k, coefficients(0.5, 0.3, mu_r), h, 1e-7);
    const double m = mu_r * f_elastic(d);
    const Vec3 ti = -m * k.lever_i.norm() * k.angular_velocity_i.normalized();
    const Vec3 tj = -m * k.lever_j.norm() * k.angular_velocity_j.normalized();
    expect_vec_near(r.torque_i, ti, 1e-13 * ti.norm(), "torque_i");
    expect_vec_near(r.torque_j, tj, 1e-13 * tj.norm(), "torque_j");
    EXPECT_LT(r.torque_i.dot(k.angular_velocity_i), 0.0);
    EXPECT_LT(r.torque_j.dot(k.angular_velocity_j), 0.0);
    // Dissipation: normal damping plus the rolling torques' power.
    const double c_n = damping_factor * std::abs(beta_of(0.5)) * std::sqrt(s_normal(d) * m_star);
    const double p = c_n * 0.04 + m * (k.lever_i.norm() * k.angular_velocity_i.norm() +
                                       k.lever_j.norm() * k.angular_velocity_j.norm());
    EXPECT_NEAR(r.dissipation_power, p, 1e-13 * p);

    // No spin, no rolling torque.
    set_motion(k, -0.2 * k.normal);
    const ContactResponse r0 = law.respond(k, coefficients(0.5, 0.3, mu_r), h, 1e-7);
    EXPECT_EQ(r0.torque_i, Vec3::Zero());
    EXPECT_EQ(r0.torque_j, Vec3::Zero());
}

// (i) EPSD rolling (EDEM type C, Ai et al. 2011): the spring torque accumulates -k_r w_r dt with
// k_r = 2.25 S_n mu_r^2 R*^2 (twist about n not resisted) and saturates at mu_r R* F_el; the viscous
// part -eta_r 2 sqrt(I_r k_r) w_r acts only below the limit; at the limit the dissipation is
// M_max |w_r|. Reference: models.md §2. Tolerance 1e-12 relative: a sum of up to 16 equal increments.
TEST(HertzMindlin, EpsdRollingSpringAndLimit) {
    const double d = 1e-5;
    const double mu_r = 0.05;
    const Vec3 n = Vec3(1.0, 0.0, 1.0).normalized();
    const double k_r = 2.25 * s_normal(d) * mu_r * mu_r * r_star * r_star;
    const double m_max = mu_r * r_star * f_elastic(d);
    const Vec3 w_i(2.0, 5.0, -1.0);
    const Vec3 w_j(-3.0, 1.0, 4.0);
    Vec3 w_r = w_i - w_j;
    w_r -= w_r.dot(n) * n;
    const double dt = m_max / (10.5 * k_r * w_r.norm());  // the limit is reached on the 11th step

    for (double eta : {0.0, 0.4}) {
        HertzMindlin law;
        law.rolling = RollingModel::epsd;
        law.rolling_viscous_ratio = eta;
        ContactKinematics k = at_rest(d, n);
        set_motion(k, Vec3::Zero(), w_i, w_j);
        const Vec3 m_d = -eta * 2.0 * std::sqrt(k.rolling_inertia * k_r) * w_r;
        ContactHistory h;
        for (int step = 1; step <= 16; ++step) {
            const ContactResponse r = law.respond(k, coefficients(1.0, 0.3, mu_r), h, dt);
            const bool at_limit = step >= 11;
            const Vec3 spring = at_limit ? Vec3(-m_max * w_r.normalized()) : Vec3(-step * k_r * dt * w_r);
            const Vec3 total = at_limit ? spring : Vec3(spring + m_d);
            expect_vec_near(h.rolling, spring, 1e-12 * spring.norm(), "rolling spring");
            expect_vec_near(r.torque_i, total, 1e-12 * total.norm(), "torque_i");
            expect_vec_near(r.torque_j, -total, 1e-12 * total.norm(), "torque_j");
            const double u =
                8.0 / 15.0 * e_star * std::sqrt(r_star) * std::pow(d, 2.5) + 0.5 * spring.squaredNorm() / k_r;
            EXPECT_NEAR(r.elastic_energy, u, 1e-12 * u);
            // Below the limit only the viscous part dissipates; in sustained rolling at the limit the
            // dissipation is M_max |w_r| (step 11 also releases the overshoot of the trial spring).
            if (!at_limit) {
                const double p = m_d.squaredNorm() > 0.0 ? -m_d.dot(w_r) : 0.0;
                EXPECT_NEAR(r.dissipation_power, p, 1e-12 * p + 1e-300);
            } else if (step > 11) {
                EXPECT_NEAR(r.dissipation_power, m_max * w_r.norm(), 1e-12 * m_max * w_r.norm());
            }
            if (testing::Test::HasFailure()) FAIL() << "eta " << eta << ", step " << step;
        }
        EXPECT_NEAR(h.rolling.norm(), m_max, 1e-12 * m_max);
    }
}

}  // namespace

namespace {

// The normal and sliding parts are written once over a lane type; the engine runs them on four contacts
// at a time (F64x4). Reference: the same function on one contact (double). Tolerance: none, every bit of
// every output and of the updated history must agree, in all branches (stick, gross slip, tension clipped
// and not, a zero history, a zero tangential force, no motion at all).
TEST(HertzMindlin, FourContactLanesAreBitIdenticalToOne) {
    using ob::F64x4;
    using ob::HertzCoefficients;
    using ob::HertzMotion;
    using ob::HertzResult;
    using ob::V3;
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-1, 1);
    auto rv = [&](double s) { return V3<double>{s * u(rng), s * u(rng), s * u(rng)}; };
    int slipped = 0, stuck = 0, clipped = 0;
    for (bool clip : {true, false}) {
        for (int trial = 0; trial < 400; ++trial) {
            HertzMotion<double> m[4];
            HertzCoefficients<double> c[4];
            V3<double> h[4];
            for (int l = 0; l < 4; ++l) {
                const int kind = (trial + l) % 8;
                V3<double> n = rv(1.0);
                const double len = std::sqrt(ob::dot(n, n));
                n = n * (1.0 / len);
                m[l].overlap = 1e-6 * (1.0 + std::abs(u(rng)));
                m[l].normal = n;
                m[l].lever_i = -(2 * r_star) * n;
                m[l].lever_j = (2 * r_star) * n;
                m[l].relative_velocity = kind == 6 ? V3<double>{0, 0, 0} : rv(kind < 3 ? 0.01 : 2.0);
                m[l].damping_velocity = kind == 6 ? V3<double>{0, 0, 0} : rv(kind == 5 ? 20.0 : 1.0);
                m[l].effective_radius = r_star;
                m[l].effective_mass = m_star;
                c[l] = {e_star, g_star, kind == 4 ? 0.0 : 0.3, kind == 7 ? 0.0 : 0.5};
                h[l] = kind == 2 || kind == 6 ? V3<double>{0, 0, 0} : rv(kind == 3 ? 1e-5 : 1e-8);
            }
            const HertzMotion<F64x4> m4 = ob::test::pack_motion(m);
            const HertzCoefficients<F64x4> c4 = ob::test::pack_coefficients(c);
            V3<F64x4> h4 = ob::test::pack_history(h);
            const HertzResult<F64x4> r4 = ob::hertz_mindlin_sliding(m4, c4, h4, 1e-7, clip);
            for (int l = 0; l < 4; ++l) {
                const V3<double> before = h[l];
                const HertzResult<double> r = ob::hertz_mindlin_sliding(m[l], c[l], h[l], 1e-7, clip);
                ob::test::expect_lane_bits(r, h[l], r4, h4, l, trial);
                const V3<double> moved = h[l] - before;
                const double f_t2 = ob::dot(r.force, r.force) - r.normal_force * r.normal_force;
                if (r.normal_force <= 0.0) {
                    clipped += clip ? 1 : 0;
                } else if (c[l].friction > 0.0 && std::abs(std::sqrt(std::max(f_t2, 0.0)) -
                                                           0.5 * r.normal_force) < 1e-6 * r.normal_force) {
                    ++slipped;  // at the Coulomb limit
                } else if (ob::dot(moved, moved) > 0.0) {
                    ++stuck;
                }
            }
        }
    }
    // The branches are exercised.
    EXPECT_GT(slipped, 50);
    EXPECT_GT(stuck, 50);
    EXPECT_GT(clipped, 10);
}

}  // namespace
