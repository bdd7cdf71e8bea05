#pragma once
// The per-particle state checks of a step (engine-internal): the force pass flags each particle, and
// Simulation::check_state() turns the first flagged one into a NumericalError that says why and what to
// change.
#include "core/types.hpp"

#include <cstdint>

namespace ob {

/// What a particle's check found; a particle's flags are a CheckFlags bit set of these.
enum class ParticleCheck : std::uint8_t {
    non_finite = 1,      ///< a position, velocity or spin that is NaN or infinite
    outside_domain = 2,  ///< a position outside [domain_lo, domain_hi]
    inside_hammer = 8,   ///< a centre inside the hammer (flagged by the hammer contact)
};
using CheckFlags = std::uint8_t;

constexpr CheckFlags flag_of(ParticleCheck c) { return static_cast<CheckFlags>(c); }
constexpr bool has_flag(CheckFlags flags, ParticleCheck c) { return (flags & flag_of(c)) != 0; }

/// The check of one particle after its second half kick: `previous` keeps the hammer contact's flag of
/// this pass; then a non-finite state, or else a position outside the domain.
inline CheckFlags check_particle(CheckFlags previous, const Vec3& x, const Vec3& v, const Vec3& w,
                                 const Vec3& lo, const Vec3& hi) {
    CheckFlags f = previous & flag_of(ParticleCheck::inside_hammer);
    if (!x.allFinite() || !v.allFinite() || !w.allFinite())
        f |= flag_of(ParticleCheck::non_finite);
    else if ((x.array() < lo.array()).any() || (x.array() > hi.array()).any())
        f |= flag_of(ParticleCheck::outside_domain);
    return f;
}

}  // namespace ob
