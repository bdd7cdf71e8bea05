// Unit tests of the linear spring-dashpot law, LinearSpring (physics/contact/linear_spring.hpp).
//
// Expected values are computed here from the formulas of the header (Cundall & Strack 1979; beta from e as
// -ln e / sqrt(pi^2 + ln^2 e)), never taken from the code's output. Inputs are of the size of a 10 mm glass
// sphere pair (m* = 5.86 g) with k_n = 1e7 N/m.
#include "physics/contact/linear_spring.hpp"
#include "support/contact_lanes.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace {

using ob::ContactHistory;
using ob::ContactKinematics;
using ob::ContactResponse;
using ob::LinearSpring;
using ob::PairCoefficients;
using ob::Vec3;

constexpr double k_n = 1.0e7;       // N/m
constexpr double ratio = 0.4;       // k_t / k_n
constexpr double r_star = 5e-3;     // m
constexpr double m_star = 5.86e-3;  // kg

static_assert(ob::LaneContactLaw<LinearSpring>, "the batched backend runs the law four contacts at a time");
static_assert(ob::ContactLawStiffness<LinearSpring>, "the step check sums the law's own stiffness");

LinearSpring law_of(double kn = k_n, double kt_ratio = ratio) {
    LinearSpring l;
    l.normal_stiffness = kn;
    l.tangential_stiffness_ratio = kt_ratio;
    return l;
}

double beta_of(double e) {
    const double l = std::log(e);
    return -l / std::sqrt(l * l + std::numbers::pi * std::numbers::pi);
}

/// The pair table's coefficients for restitution e and friction mu (the stiffness fields must not matter).
PairCoefficients coefficients(double e, double mu = 0.3) {
    PairCoefficients c;
    c.effective_youngs = 1e30;  // not read by the linear law
    c.effective_shear = 1e30;
    c.restitution = e;
    c.damping_ratio = 0.9;  // Hertz's mapping: not read by the linear law either
    c.linear_damping_ratio = e < 1.0 ? beta_of(e) : 0.0;
    c.friction = mu;
    return c;
}

ContactKinematics at_rest(double d, const Vec3& normal = Vec3::UnitZ()) {
    ContactKinematics k;
    k.overlap = d;
    k.normal = normal.normalized();
    const double r = 2.0 * r_star;
    k.lever_i = -(r - 0.5 * d) * k.normal;
    k.lever_j = (r - 0.5 * d) * k.normal;
    k.effective_radius = r_star;
    k.effective_mass = m_star;
    return k;
}

void set_motion(ContactKinematics& k, const Vec3& v) {
    k.relative_velocity = v;
    k.damping_velocity = v;
}

Vec3 random_unit(std::mt19937_64& rng) {
    std::normal_distribution<double> g(0.0, 1.0);
    return Vec3(g(rng), g(rng), g(rng)).normalized();
}

Vec3 tangent_of(const Vec3& n, const Vec3& hint) { return (hint - hint.dot(n) * n).normalized(); }

void expect_vec_near(const Vec3& actual, const Vec3& expected, double tol, const char* what) {
    EXPECT_LE((actual - expected).norm(), tol)
        << what << ": actual " << actual.transpose() << ", expected " << expected.transpose();
}

// The force for a given overlap and relative velocity below the Coulomb limit:
//   F_n = k_n d - 2 beta sqrt(m* k_n) v_n,  F_t = -k_t (delta_0 + v_t dt) - 2 beta sqrt(m* k_t) v_t,
// the energy k_n d^2/2 + k_t |delta|^2/2 and the dashpots' power c_n v_n^2 + c_t |v_t|^2. Reference: the
// header's equations. Tolerance 1e-13 relative: closed form, round-off only.
TEST(LinearSpring, ForceForOverlapAndVelocity) {
    const LinearSpring law = law_of();
    const double e = 0.6, d = 2e-5, dt = 1e-7;
    const Vec3 n = Vec3(0.2, -0.3, 1.0).normalized();
    const Vec3 t = tangent_of(n, Vec3::UnitX());
    ContactKinematics k = at_rest(d, n);
    const double v_n = -0.8;
    const Vec3 v_t = 0.05 * t;
    set_motion(k, v_n * n + v_t);
    ContactHistory h;
    h.tangential = 1e-7 * n.cross(t);
    const Vec3 delta0 = h.tangential;
    const ContactResponse r = law.respond(k, coefficients(e, 0.5), h, dt);

    const double beta = beta_of(e);
    const double k_t = ratio * k_n;
    const double c_n = 2.0 * beta * std::sqrt(m_star * k_n);
    const double c_t = 2.0 * beta * std::sqrt(m_star * k_t);
    const double f_n = k_n * d - c_n * v_n;
    const Vec3 delta = delta0 + v_t * dt;
    const Vec3 f_t = -k_t * delta - c_t * v_t;
    ASSERT_LT(f_t.norm(), 0.5 * f_n);  // below the limit
    EXPECT_NEAR(r.normal_force, f_n, 1e-13 * f_n);
    expect_vec_near(r.force, f_n * n + f_t, 1e-13 * f_n, "force");
    expect_vec_near(h.tangential, delta, 1e-13 * delta.norm(), "history");
    expect_vec_near(r.torque_i, k.lever_i.cross(f_t), 1e-13 * k.lever_i.norm() * f_t.norm(), "torque_i");
    expect_vec_near(r.torque_j, k.lever_j.cross(-f_t), 1e-13 * k.lever_j.norm() * f_t.norm(), "torque_j");
    const double u = 0.5 * k_n * d * d + 0.5 * k_t * delta.squaredNorm();
    EXPECT_NEAR(r.elastic_energy, u, 1e-13 * u);
    const double p = c_n * v_n * v_n + c_t * v_t.squaredNorm();
    EXPECT_NEAR(r.dissipation_power, p, 1e-13 * p);
}

// F = -dU/dd for the normal spring and dU/d(delta_t) = -F_t for the tangential one: central differences of
// the reported energy (e = 1, at rest, dt = 0). Reference: U = k_n d^2/2 + k_t |delta_t|^2/2. Tolerance
// 1e-7 relative: U is quadratic (no truncation error), round-off of U over 2h is ~1e-10.
TEST(LinearSpring, ForceIsMinusEnergyGradient) {
    const LinearSpring law = law_of();
    const PairCoefficients c = coefficients(1.0);
    for (double d : {1e-7, 1e-5, 3e-4}) {
        const double step = 1e-4 * d;
        ContactHistory h0, hp, hm;
        const ContactResponse r = law.respond(at_rest(d), c, h0, 0.0);
        const double up = law.respond(at_rest(d + step), c, hp, 0.0).elastic_energy;
        const double um = law.respond(at_rest(d - step), c, hm, 0.0).elastic_energy;
        EXPECT_NEAR(r.normal_force, (up - um) / (2.0 * step), 1e-7 * r.normal_force) << "d = " << d;
        EXPECT_NEAR(r.normal_force, k_n * d, 1e-14 * k_n * d);
    }
    const double d = 1e-5;
    const Vec3 n = Vec3(0.3, 0.4, -1.0).normalized();
    const ContactKinematics k = at_rest(d, n);
    const Vec3 t1 = tangent_of(n, Vec3::UnitX());
    const Vec3 t2 = n.cross(t1);
    const Vec3 delta0 = 1.5e-7 * t1 - 0.8e-7 * t2;
    ContactHistory h0;
    h0.tangential = delta0;
    const ContactResponse r0 = law.respond(k, c, h0, 0.0);
    const Vec3 f_t = r0.force - r0.force.dot(n) * n;
    const double step = 1e-3 * delta0.norm();
    for (const Vec3& t : {t1, t2}) {
        ContactHistory hp, hm;
        hp.tangential = delta0 + step * t;
        hm.tangential = delta0 - step * t;
        const double du =
            (law.respond(k, c, hp, 0.0).elastic_energy - law.respond(k, c, hm, 0.0).elastic_energy) /
            (2.0 * step);
        EXPECT_NEAR(du, -f_t.dot(t), 1e-7 * f_t.norm());
    }
}

// Coulomb limit: a large history gives |F_t| = mu F_n along the trial force, the history re-set to
// -F_t / k_t, and the dissipation is the slip's (>= 0 without tangential damping, e = 1). An attractive total
// normal force (the dashpot pulling at separation) carries no friction. Reference: the header. Tolerance
// 1e-13 relative: closed form.
TEST(LinearSpring, CoulombLimitAndAttractiveTail) {
    const LinearSpring law = law_of();
    const double d = 1e-5, mu = 0.35, dt = 1e-7;
    const double k_t = ratio * k_n;
    ContactKinematics k = at_rest(d);
    set_motion(k, Vec3(0.4, 0.0, 0.0));
    ContactHistory h;
    h.tangential = Vec3(1e-4, 0.0, 0.0);
    const ContactResponse r = law.respond(k, coefficients(1.0, mu), h, dt);
    const double f_n = k_n * d;
    const Vec3 f_t = r.force - r.force.dot(k.normal) * k.normal;
    EXPECT_NEAR(f_t.norm(), mu * f_n, 1e-13 * mu * f_n);
    EXPECT_LT(f_t.x(), 0.0);
    expect_vec_near(h.tangential, -f_t / k_t, 1e-13 * f_t.norm() / k_t, "re-set history");
    EXPECT_GT(r.dissipation_power, 0.0);

    // Separating fast with heavy damping: F_n = k_n d - c_n v_n < 0, and no tangential force.
    ContactKinematics s = at_rest(1e-7);
    set_motion(s, Vec3(0.1, 0.0, 2.0));
    ContactHistory hs;
    const ContactResponse rs = law.respond(s, coefficients(0.1, mu), hs, dt);
    const double c_n = 2.0 * beta_of(0.1) * std::sqrt(m_star * k_n);
    const double expected = k_n * 1e-7 - c_n * 2.0;
    ASSERT_LT(expected, 0.0);
    EXPECT_NEAR(rs.normal_force, expected, 1e-13 * std::abs(expected));
    EXPECT_EQ(rs.force.x(), 0.0);
    EXPECT_EQ(rs.force.y(), 0.0);
}

// Swap symmetry i <-> j: the force is opposite, the torques swap, scalars and the (negated) history agree.
// Reference: Newton's third law and the sign conventions. Tolerance 1e-13 relative: negation is exact,
// only operation order may differ.
TEST(LinearSpring, SwapSymmetry) {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    int slipped = 0;
    for (int trial = 0; trial < 400; ++trial) {
        const LinearSpring law = law_of(k_n * (0.1 + u(rng)), 0.1 + u(rng));
        const double d = r_star * std::pow(10.0, -5.0 + 3.0 * u(rng));
        ContactKinematics a = at_rest(d, random_unit(rng));
        set_motion(a, (3.0 * u(rng)) * random_unit(rng));
        a.damping_velocity += (0.3 * u(rng)) * random_unit(rng);
        const Vec3& n = a.normal;
        ContactHistory ha;
        ha.tangential = (d * std::pow(10.0, -3.0 + 3.0 * u(rng))) * tangent_of(n, random_unit(rng));
        const PairCoefficients c = coefficients(0.05 + 0.95 * u(rng), 0.6 * u(rng));
        const double dt = 1e-7 * (0.1 + u(rng));
        ContactKinematics b = a;
        b.normal = -a.normal;
        b.relative_velocity = -a.relative_velocity;
        b.damping_velocity = -a.damping_velocity;
        b.lever_i = a.lever_j;
        b.lever_j = a.lever_i;
        ContactHistory hb;
        hb.tangential = -ha.tangential;
        const ContactResponse ra = law.respond(a, c, ha, dt);
        const ContactResponse rb = law.respond(b, c, hb, dt);
        const double fs = 1e-13 * ra.force.norm();
        const double ts = 1e-13 * std::max(ra.torque_i.norm(), ra.torque_j.norm()) + 1e-300;
        expect_vec_near(rb.force, -ra.force, fs, "force");
        expect_vec_near(rb.torque_i, ra.torque_j, ts, "torque_i");
        expect_vec_near(rb.torque_j, ra.torque_i, ts, "torque_j");
        EXPECT_NEAR(rb.normal_force, ra.normal_force, 1e-13 * std::abs(ra.normal_force));
        EXPECT_NEAR(rb.elastic_energy, ra.elastic_energy, 1e-13 * ra.elastic_energy);
        EXPECT_NEAR(rb.dissipation_power, ra.dissipation_power,
                    1e-13 * std::abs(ra.dissipation_power) + 1e-300);
        expect_vec_near(hb.tangential, -ha.tangential, 1e-13 * ha.tangential.norm(), "history");
        const Vec3 f_t = ra.force - ra.force.dot(n) * n;
        if (std::abs(f_t.norm() - c.friction * std::max(ra.normal_force, 0.0)) < 1e-9 * ra.force.norm())
            ++slipped;
        if (testing::Test::HasFailure()) FAIL() << "trial " << trial;
    }
    EXPECT_GT(slipped, 20);  // both branches are visited
}

// The law is written once over a lane type; the engine runs it on four contacts at a time (F64x4).
// Reference: the same function on one contact (double). Tolerance: none, every bit of every output and of
// the history must agree, in every branch (stick, slip, an attractive tail, a zero history, no motion).
TEST(LinearSpring, FourContactLanesAreBitIdenticalToOne) {
    using ob::F64x4;
    using ob::HertzCoefficients;
    using ob::HertzMotion;
    using ob::HertzResult;
    using ob::V3;
    const LinearSpring law = law_of();
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-1, 1);
    auto rv = [&](double s) { return V3<double>{s * u(rng), s * u(rng), s * u(rng)}; };
    for (int trial = 0; trial < 400; ++trial) {
        HertzMotion<double> m[4];
        HertzCoefficients<double> c[4];
        V3<double> h[4];
        for (int l = 0; l < 4; ++l) {
            const int kind = (trial + l) % 6;
            V3<double> n = rv(1.0);
            n = n * (1.0 / std::sqrt(ob::dot(n, n)));
            m[l].overlap = 1e-6 * (1.0 + std::abs(u(rng)));
            m[l].normal = n;
            m[l].lever_i = -(2 * r_star) * n;
            m[l].lever_j = (2 * r_star) * n;
            m[l].relative_velocity = kind == 4 ? V3<double>{0, 0, 0} : rv(kind < 2 ? 0.01 : 2.0);
            m[l].damping_velocity = kind == 4 ? V3<double>{0, 0, 0} : rv(kind == 3 ? 20.0 : 1.0);
            m[l].effective_radius = r_star;
            m[l].effective_mass = m_star;
            c[l] =
                LinearSpring::lane_coefficients(coefficients(kind == 5 ? 1.0 : 0.4, kind == 1 ? 0.0 : 0.5));
            h[l] = kind == 2 || kind == 4 ? V3<double>{0, 0, 0} : rv(kind == 3 ? 1e-5 : 1e-8);
        }
        const HertzMotion<F64x4> m4 = ob::test::pack_motion(m);
        const HertzCoefficients<F64x4> c4 = ob::test::pack_coefficients(c);
        V3<F64x4> h4 = ob::test::pack_history(h);
        F64x4 unused4{};
        const HertzResult<F64x4> r4 = law.evaluate(m4, c4, h4, unused4, 1e-7, false);
        for (int l = 0; l < 4; ++l) {
            double unused = 0.0;
            const HertzResult<double> r = law.evaluate(m[l], c[l], h[l], unused, 1e-7, false);
            ob::test::expect_lane_bits(r, h[l], r4, h4, l, trial);
        }
    }
}

// The step check's stiffness and the set-up contact duration are the law's own: k_n and k_t at any overlap
// and pi sqrt(m*/k_n). Reference: the header. Exact.
TEST(LinearSpring, StiffnessAndDuration) {
    const LinearSpring law = law_of(3e6, 0.5);
    const ob::ContactStiffness s = law.tangent_stiffness(coefficients(0.5), r_star, 1e-5);
    EXPECT_EQ(s.normal, 3e6);
    EXPECT_EQ(s.shear, 1.5e6);
    EXPECT_EQ(law.tangent_stiffness(coefficients(0.5), r_star, 1e-3).normal, 3e6);
    EXPECT_DOUBLE_EQ(law.contact_duration(m_star), std::numbers::pi * std::sqrt(m_star / 3e6));
}

}  // namespace
