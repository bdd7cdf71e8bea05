#pragma once
// Four one-contact inputs of a contact law packed into one four-lane input (F64x4), and the bit-for-bit
// check of one lane's result against the same law evaluated on that contact alone: the lane tests of the
// laws written once over a lane type (Hertz-Mindlin, the linear spring).
#include "core/lanes.hpp"
#include "physics/contact/hertz_mindlin.hpp"

#include <gtest/gtest.h>

#include <cstring>

namespace ob::test {

template <class Get>
F64x4 pack_lanes(Get get) {
    return F64x4{get(0), get(1), get(2), get(3)};
}

template <class Get>
V3<F64x4> pack_lanes3(Get get) {
    return V3<F64x4>{pack_lanes([&](int l) { return get(l).x; }), pack_lanes([&](int l) { return get(l).y; }),
                     pack_lanes([&](int l) { return get(l).z; })};
}

inline HertzMotion<F64x4> pack_motion(const HertzMotion<double> (&m)[4]) {
    return {pack_lanes([&](int l) { return m[l].overlap; }),
            pack_lanes3([&](int l) { return m[l].normal; }),
            pack_lanes3([&](int l) { return m[l].relative_velocity; }),
            pack_lanes3([&](int l) { return m[l].damping_velocity; }),
            pack_lanes3([&](int l) { return m[l].lever_i; }),
            pack_lanes3([&](int l) { return m[l].lever_j; }),
            pack_lanes([&](int l) { return m[l].effective_radius; }),
            pack_lanes([&](int l) { return m[l].effective_mass; })};
}

inline HertzCoefficients<F64x4> pack_coefficients(const HertzCoefficients<double> (&c)[4]) {
    return {pack_lanes([&](int l) { return c[l].effective_youngs; }),
            pack_lanes([&](int l) { return c[l].effective_shear; }),
            pack_lanes([&](int l) { return c[l].damping_ratio; }),
            pack_lanes([&](int l) { return c[l].friction; }),
            pack_lanes([&](int l) { return c[l].yield_pressure; })};
}

inline V3<F64x4> pack_history(const V3<double> (&h)[4]) {
    return pack_lanes3([&](int l) { return h[l]; });
}

/// Every output of lane `lane` of `r4` and of the lanes' updated history `h4` has the bits of the
/// one-contact result `r` and history `h`; `trial` names the sample in a failure.
inline void expect_lane_bits(const HertzResult<double>& r, const V3<double>& h, const HertzResult<F64x4>& r4,
                             const V3<F64x4>& h4, int lane, int trial) {
    auto same = [&](double a, double b, const char* what) {
        EXPECT_EQ(std::memcmp(&a, &b, sizeof a), 0)
            << what << " lane " << lane << " trial " << trial << ": " << a << " vs " << b;
    };
    auto same3 = [&](const V3<double>& a, const V3<F64x4>& b, const char* what) {
        same(a.x, b.x[lane], what);
        same(a.y, b.y[lane], what);
        same(a.z, b.z[lane], what);
    };
    same3(r.force, r4.force, "force");
    same3(r.torque_i, r4.torque_i, "torque_i");
    same3(r.torque_j, r4.torque_j, "torque_j");
    same3(h, h4, "history");
    same(r.normal_force, r4.normal_force[lane], "normal force");
    same(r.elastic_energy, r4.elastic_energy[lane], "elastic energy");
    same(r.dissipation_power, r4.dissipation_power[lane], "dissipation");
    same(r.elastic_normal_force, r4.elastic_normal_force[lane], "elastic normal force");
    same(r.normal_stiffness, r4.normal_stiffness[lane], "normal stiffness");
}

}  // namespace ob::test
