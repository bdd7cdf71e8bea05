#pragma once
// Lane types for writing a law's arithmetic once and running it on one item (double) or on four items at
// a time (F64x4, GCC/Clang vector extension: AVX when the build enables it, else pairs of SSE2 operations).
//
// Every operation is the same IEEE operation in every lane (no reassociation, no contraction: the build
// uses -ffp-contract=off), so a lane of F64x4 gives exactly the bits the double version gives for the same
// inputs. Branches become selects: both sides are computed and sel(mask, a, b) keeps one per lane, so code
// written with sel() must not depend on a discarded side being finite.
#include "core/trig.hpp"
#include "core/types.hpp"

#include <cmath>
#include <cstdint>

#if defined(__AVX__)
#include <immintrin.h>
#endif

namespace ob {

using F64x4 = double __attribute__((vector_size(32)));
using F64x2 = double __attribute__((vector_size(16)));
using Mask4 = std::int64_t __attribute__((vector_size(32)));

inline constexpr int lane_count = 4;

// --- one item -------------------------------------------------------------------------------------------
inline double lane_sqrt(double x) { return std::sqrt(x); }
inline double lane_abs(double x) { return std::abs(x); }
inline double sel(bool m, double a, double b) { return m ? a : b; }

// --- four items -----------------------------------------------------------------------------------------
inline F64x4 lane_sqrt(F64x4 x) {
#if defined(__AVX__)
    return _mm256_sqrt_pd(x);
#else
    return F64x4{std::sqrt(x[0]), std::sqrt(x[1]), std::sqrt(x[2]), std::sqrt(x[3])};
#endif
}
inline F64x4 lane_abs(F64x4 x) {
    return F64x4{std::abs(x[0]), std::abs(x[1]), std::abs(x[2]), std::abs(x[3])};
}
inline F64x4 sel(Mask4 m, F64x4 a, F64x4 b) { return m ? a : b; }

/// s = sin(phi), c = cos(phi) per lane, exactly as sin_cos(double) does it for each lane.
inline void sin_cos(F64x4 phi, F64x4& s, F64x4& c) {
    const F64x4 p2 = phi * phi;
    s = phi * (1.0 - p2 * (1.0 / 6.0) * (1.0 - p2 * (1.0 / 20.0) * (1.0 - p2 * (1.0 / 42.0))));
    c = 1.0 - p2 * 0.5 * (1.0 - p2 * (1.0 / 12.0) * (1.0 - p2 * (1.0 / 30.0) * (1.0 - p2 * (1.0 / 56.0))));
    for (int l = 0; l < lane_count; ++l)
        if (!(std::abs(phi[l]) <= small_angle_limit)) {
            s[l] = std::sin(phi[l]);
            c[l] = std::cos(phi[l]);
        }
}

/// A 3-vector of lanes: the arithmetic the laws need, in the order Eigen evaluates it for Vector3d.
template <class T>
struct V3 {
    T x, y, z;
};
template <class T>
inline V3<T> operator+(const V3<T>& a, const V3<T>& b) {
    return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <class T>
inline V3<T> operator-(const V3<T>& a, const V3<T>& b) {
    return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <class T>
inline V3<T> operator-(const V3<T>& a) {
    return {-a.x, -a.y, -a.z};
}
template <class T>
inline V3<T> operator*(const V3<T>& a, T s) {
    return {a.x * s, a.y * s, a.z * s};
}
template <class T>
inline V3<T> operator*(T s, const V3<T>& a) {
    return {s * a.x, s * a.y, s * a.z};
}
inline V3<F64x4> operator*(const V3<F64x4>& a, double s) { return {a.x * s, a.y * s, a.z * s}; }
inline V3<F64x4> operator*(double s, const V3<F64x4>& a) { return {s * a.x, s * a.y, s * a.z}; }
template <class T>
inline V3<T> operator/(const V3<T>& a, T s) {
    return {a.x / s, a.y / s, a.z / s};
}
template <class T>
inline T dot(const V3<T>& a, const V3<T>& b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <class T>
inline V3<T> cross(const V3<T>& a, const V3<T>& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <class T, class M>
inline V3<T> sel(M m, const V3<T>& a, const V3<T>& b) {
    return {sel(m, a.x, b.x), sel(m, a.y, b.y), sel(m, a.z, b.z)};
}

// --- to and from Eigen ----------------------------------------------------------------------------------
template <class T>
inline V3<T> lanes_of(const Vec3& v) {
    return {v.x(), v.y(), v.z()};
}
inline Vec3 vec3_of(const V3<double>& v) { return {v.x, v.y, v.z}; }
/// Lane l of a 3-vector of four lanes.
inline Vec3 vec3_of(const V3<F64x4>& v, int l) { return {v.x[l], v.y[l], v.z[l]}; }

}  // namespace ob
