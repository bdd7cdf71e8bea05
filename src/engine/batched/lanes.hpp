#pragma once
// The batched backend's lane moves (engine-internal): a batch's particle fields gathered into lanes, and a
// batch's forces and torques transposed into whole records. Values are only moved, never computed.
#include "core/types.hpp"
#include "engine/force_blocks.hpp"

#include <cstdint>
#include <vector>

#if defined(__AVX2__)
#include <immintrin.h>
#endif

namespace ob::batched {

using engine_blocks::batch_lanes;
using engine_blocks::Lanes;

/// Lane l of the result is get(l): a field of the batch's items, gathered lane by lane.
template <class Get>
Lanes lanes_from(Get get) {
    Lanes r;
    for (int l = 0; l < batch_lanes; ++l) r[l] = get(l);
    return r;
}
template <class Get>
V3<Lanes> lanes3_from(Get get) {
    V3<Lanes> r;
    for (int l = 0; l < batch_lanes; ++l) {
        const Vec3& v = get(l);
        r.x[l] = v.x();
        r.y[l] = v.y();
        r.z[l] = v.z();
    }
    return r;
}
/// Lane l of the result is a[at[l]] (a particle field gathered through the batch's indices; AVX2 gathers
/// where the build has them, 4 loads per field instead of 4 loads and 3 lane inserts; their indices are
/// signed 32-bit, 3 x the particle index for a Vec3 field: fine below 715 million particles).
#if defined(__AVX2__)
// The masked form with every lane on: GCC 12's plain _mm256_i32gather_pd warns of its own undefined source.
inline Lanes gather4(const double* base, __m128i index) {
    const __m256d all = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
    return _mm256_mask_i32gather_pd(_mm256_setzero_pd(), base, index, all, 8);
}
#endif
inline V3<Lanes> gather_lanes(const std::vector<Vec3>& a, const std::uint32_t* at) {
#if defined(__AVX2__)
    static_assert(sizeof(Vec3) == 3 * sizeof(double) && batch_lanes == 4);
    const __m128i i = _mm_loadu_si128(reinterpret_cast<const __m128i*>(at));
    const __m128i i3 = _mm_add_epi32(_mm_add_epi32(i, i), i);  // index of x in the doubles
    const double* x = a.data()->data();
    return {gather4(x, i3), gather4(x + 1, i3), gather4(x + 2, i3)};
#else
    return lanes3_from([&](int l) -> const Vec3& { return a[at[l]]; });
#endif
}
inline Lanes gather_lanes(const std::vector<double>& a, const std::uint32_t* at) {
#if defined(__AVX2__)
    return gather4(a.data(), _mm_loadu_si128(reinterpret_cast<const __m128i*>(at)));
#else
    return lanes_from([&](int l) { return a[at[l]]; });
#endif
}

// Lane l's force and torque as one Contribution: a 4 x 4 transpose of (f_x, f_y, f_z, t_x) to head[l] and
// a 2 x 4 one of (t_y, t_z) to tail[l] (the values are only moved).
struct RecordLanes {
    Lanes head[batch_lanes];
    F64x2 tail[batch_lanes];
};
inline RecordLanes record_lanes(const V3<Lanes>& f, const V3<Lanes>& t) {
    const Lanes a0 = __builtin_shufflevector(f.x, f.y, 0, 4, 2, 6);  // fx0 fy0 fx2 fy2
    const Lanes a1 = __builtin_shufflevector(f.x, f.y, 1, 5, 3, 7);
    const Lanes a2 = __builtin_shufflevector(f.z, t.x, 0, 4, 2, 6);  // fz0 tx0 fz2 tx2
    const Lanes a3 = __builtin_shufflevector(f.z, t.x, 1, 5, 3, 7);
    const Lanes b0 = __builtin_shufflevector(t.y, t.z, 0, 4, 2, 6);  // ty0 tz0 ty2 tz2
    const Lanes b1 = __builtin_shufflevector(t.y, t.z, 1, 5, 3, 7);
    return {{__builtin_shufflevector(a0, a2, 0, 1, 4, 5), __builtin_shufflevector(a1, a3, 0, 1, 4, 5),
             __builtin_shufflevector(a0, a2, 2, 3, 6, 7), __builtin_shufflevector(a1, a3, 2, 3, 6, 7)},
            {__builtin_shufflevector(b0, b0, 0, 1), __builtin_shufflevector(b1, b1, 0, 1),
             __builtin_shufflevector(b0, b0, 2, 3), __builtin_shufflevector(b1, b1, 2, 3)}};
}

}  // namespace ob::batched
