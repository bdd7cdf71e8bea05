// The elastic-perfectly plastic normal force (physics/contact/plastic_normal.hpp, Thornton 1997): its
// curves against the closed forms, F = dU/dd along the unloading curve, the energy balance of a load and
// unload cycle, Hertz's bits where p_y = 0, and the same bits one lane at a time or four at once.
#include "physics/contact/hertz_mindlin.hpp"
#include "physics/contact/plastic_normal.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace ob;

namespace {

constexpr double r_star = 0.75e-3;  // m, a 1.5 mm sphere on a wall
constexpr double e_star = 1.07e10;  // Pa, the ore of the paper example on itself
constexpr double p_y = 2.0e9;       // Pa

double yield_overlap() { return r_star * std::pow(pi * p_y / (2.0 * e_star), 2); }

// Integrates the work F dd along a path of overlaps by the trapezoidal rule, following the history.
struct Path {
    double max_overlap = 0.0;
    double work = 0.0;
    double last_d = 0.0;
    double last_f = 0.0;
    PlasticNormal<double> go(double d) {
        const PlasticNormal<double> pn = plastic_normal(d, max_overlap, r_star, e_star, p_y);
        work += 0.5 * (pn.elastic_force + last_f) * (d - last_d);
        last_d = d;
        last_f = pn.elastic_force;
        max_overlap = pn.max_overlap;
        return pn;
    }
};

}  // namespace

// Below the yield overlap the force is Hertz's; above it the loading line F_y + pi p_y R* (d - d_y), which
// starts at Hertz's force and with the slope pi p_y R* (Thornton 1997, eq. 7). Rounding only: 1e-12.
TEST(PlasticNormal, LoadingCurveIsHertzThenThorntonsLine) {
    const double d_y = yield_overlap();
    const double f_y = 4.0 / 3.0 * e_star * std::sqrt(r_star) * std::pow(d_y, 1.5);
    for (double s : {0.2, 0.7, 0.999}) {
        const double d = s * d_y;
        const PlasticNormal<double> pn = plastic_normal(d, 0.0, r_star, e_star, p_y);
        EXPECT_NEAR(pn.elastic_force, 4.0 / 3.0 * e_star * std::sqrt(r_star) * std::pow(d, 1.5), 1e-12 * f_y);
        EXPECT_EQ(pn.plastic_work, 0.0);
    }
    for (double s : {1.001, 2.0, 10.0, 40.0}) {
        const double d = s * d_y;
        const PlasticNormal<double> pn = plastic_normal(d, 0.0, r_star, e_star, p_y);
        const double line = f_y + pi * p_y * r_star * (d - d_y);
        EXPECT_NEAR(pn.elastic_force, line, 1e-12 * line);
        EXPECT_NEAR(pn.stiffness, pi * p_y * r_star, 1e-12 * pi * p_y * r_star);
        EXPECT_NEAR(pn.contact_radius, std::sqrt(r_star * d), 1e-12 * std::sqrt(r_star * d));
        EXPECT_GT(pn.plastic_work, 0.0);
    }
}

// Unloading from d_max: the force leaves the loading line continuously, falls to zero at the permanent
// overlap d_p and is -dU/dd of the stored energy (central difference, relative 1e-6 from the step size).
TEST(PlasticNormal, UnloadingCurveIsContinuousAndConservative) {
    const double d_y = yield_overlap();
    const double d_max = 12.0 * d_y;
    const PlasticNormal<double> top = plastic_normal(d_max, 0.0, r_star, e_star, p_y);
    const PlasticNormal<double> just_below =
        plastic_normal(d_max * (1.0 - 1e-12), d_max, r_star, e_star, p_y);
    EXPECT_NEAR(just_below.elastic_force, top.elastic_force, 1e-9 * top.elastic_force);
    EXPECT_NEAR(just_below.energy, top.energy, 1e-9 * top.energy);
    // The unloading curve: Hertz's with radius R_p through (d_max, F_max), zero at d_p = d_max (1 - R*/R_p).
    const double r_p = 4.0 * e_star * std::pow(r_star * d_max, 1.5) / (3.0 * top.elastic_force);
    const double d_p = d_max * (1.0 - r_star / r_p);
    EXPECT_GT(d_p, 0.0);
    for (double s : {0.3, 0.6, 0.9}) {
        const double d = d_p + s * (d_max - d_p);
        const PlasticNormal<double> pn = plastic_normal(d, d_max, r_star, e_star, p_y);
        EXPECT_NEAR(pn.elastic_force, 4.0 / 3.0 * e_star * std::sqrt(r_p) * std::pow(d - d_p, 1.5),
                    1e-9 * top.elastic_force);
        const double h = 1e-6 * (d_max - d_p);
        const double du = (plastic_normal(d + h, d_max, r_star, e_star, p_y).energy -
                           plastic_normal(d - h, d_max, r_star, e_star, p_y).energy) /
                          (2.0 * h);
        EXPECT_NEAR(du, pn.elastic_force, 1e-6 * top.elastic_force);
        EXPECT_EQ(pn.plastic_work, top.plastic_work);  // no plastic work off the loading line
        EXPECT_EQ(pn.max_overlap, d_max);
    }
    const PlasticNormal<double> below = plastic_normal(0.9 * d_p, d_max, r_star, e_star, p_y);
    EXPECT_EQ(below.elastic_force, 0.0);
    EXPECT_EQ(below.energy, 0.0);
}

// A load to d_max and an unload to d_p: the work done on the contact (integrated along the path) equals the
// plastic work the law reports; a reload to d_max stores it back without more dissipation. Gate 1e-5 of the
// work: the trapezoidal rule's error at 20,000 steps.
TEST(PlasticNormal, CycleWorkIsThePlasticWork) {
    const double d_y = yield_overlap();
    const double d_max = 25.0 * d_y;
    Path path;
    const int n = 20000;
    for (int k = 1; k <= n; ++k) path.go(d_max * k / n);
    const double loading_work = path.work;
    const PlasticNormal<double> top = plastic_normal(d_max, 0.0, r_star, e_star, p_y);
    EXPECT_NEAR(loading_work, top.plastic_work + top.energy, 1e-5 * loading_work);
    const double r_p = 4.0 * e_star * std::pow(r_star * d_max, 1.5) / (3.0 * top.elastic_force);
    const double d_p = d_max * (1.0 - r_star / r_p);
    for (int k = n - 1; k >= 0; --k) path.go(d_p + (d_max - d_p) * k / n);
    EXPECT_NEAR(path.work, top.plastic_work, 1e-5 * loading_work);
    for (int k = 1; k <= n; ++k) path.go(d_p + (d_max - d_p) * k / n);
    EXPECT_NEAR(path.work, top.plastic_work + top.energy, 1e-5 * loading_work);
    EXPECT_EQ(path.max_overlap, d_max);
}

// p_y = 0 is Hertz's law bit for bit, in the full contact law too; and four contacts at a time (F64x4,
// mixed elastic, loading, unloading and separated lanes) give each lane the bits of the one-at-a-time law.
TEST(PlasticNormal, HertzBitsWithoutYieldAndLanesMatchScalar) {
    HertzMotion<double> m{};
    m.normal = {0.0, 0.0, 1.0};
    m.relative_velocity = {0.3, -0.1, -0.8};
    m.damping_velocity = {0.31, -0.09, -0.79};
    m.lever_i = {0.0, 0.0, -0.7e-3};
    m.lever_j = {0.0, 0.0, 0.0};
    m.effective_radius = r_star;
    m.effective_mass = 1.3e-5;
    const HertzCoefficients<double> elastic{e_star, 4.3e9, 0.2, 0.5, 0.0};
    for (double d : {1e-6, 3e-5, 2e-4}) {
        m.overlap = d;
        V3<double> t1{1e-7, 2e-7, 0.0}, t2 = t1;
        double dmax = 0.0;
        const HertzResult<double> a = hertz_mindlin_sliding(m, elastic, t1, 1e-7, true);
        const HertzResult<double> b = hertz_mindlin_sliding_plastic(m, elastic, t2, dmax, 1e-7, true);
        EXPECT_EQ(a.force.x, b.force.x);
        EXPECT_EQ(a.force.z, b.force.z);
        EXPECT_EQ(a.elastic_energy, b.elastic_energy);
        EXPECT_EQ(a.dissipation_power, b.dissipation_power);
        EXPECT_EQ(t1.x, t2.x);
    }

    const double d_y = yield_overlap();
    const double overlaps[4] = {0.5 * d_y, 8.0 * d_y, 6.0 * d_y, 1.2 * d_y};
    const double before[4] = {0.0, 5.0 * d_y, 8.0 * d_y,
                              9.0 * d_y};  // elastic, loading, unloading, separated
    const double pressures[4] = {p_y, p_y, p_y, 0.5 * p_y};
    HertzMotion<F64x4> m4{};
    HertzCoefficients<F64x4> c4{};
    V3<F64x4> t4{};
    F64x4 dmax4{};
    for (int l = 0; l < 4; ++l) {
        m4.overlap[l] = overlaps[l];
        m4.normal.x[l] = 0.0, m4.normal.y[l] = 0.0, m4.normal.z[l] = 1.0;
        m4.relative_velocity.x[l] = 0.3, m4.relative_velocity.y[l] = -0.1, m4.relative_velocity.z[l] = -0.8;
        m4.damping_velocity.x[l] = 0.31, m4.damping_velocity.y[l] = -0.09, m4.damping_velocity.z[l] = -0.79;
        m4.lever_i.z[l] = -0.7e-3;
        m4.effective_radius[l] = r_star;
        m4.effective_mass[l] = 1.3e-5;
        c4.effective_youngs[l] = e_star, c4.effective_shear[l] = 4.3e9, c4.damping_ratio[l] = 0.2;
        c4.friction[l] = 0.5, c4.yield_pressure[l] = pressures[l];
        t4.x[l] = 1e-7 * (l + 1);
        dmax4[l] = before[l];
    }
    const HertzResult<F64x4> r4 = hertz_mindlin_sliding_plastic(m4, c4, t4, dmax4, 1e-7, true);
    for (int l = 0; l < 4; ++l) {
        m.overlap = overlaps[l];
        const HertzCoefficients<double> c{e_star, 4.3e9, 0.2, 0.5, pressures[l]};
        V3<double> t{1e-7 * (l + 1), 0.0, 0.0};
        double dmax = before[l];
        const HertzResult<double> r = hertz_mindlin_sliding_plastic(m, c, t, dmax, 1e-7, true);
        EXPECT_EQ(r.force.x, r4.force.x[l]) << "lane " << l;
        EXPECT_EQ(r.force.z, r4.force.z[l]) << "lane " << l;
        EXPECT_EQ(r.elastic_energy, r4.elastic_energy[l]) << "lane " << l;
        EXPECT_EQ(r.dissipation_power, r4.dissipation_power[l]) << "lane " << l;
        EXPECT_EQ(dmax, dmax4[l]) << "lane " << l;
        EXPECT_EQ(t.x, t4.x[l]) << "lane " << l;
    }
}
