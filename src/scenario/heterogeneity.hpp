#pragma once
// Heterogeneity: random factors of unit mean, for per-bond strength scatter (and other scatter of a
// strength, e.g. lump to lump), and flaw planes that weaken the bonds crossing them.
//
// Weibull with shape (modulus) m and scale lambda = 1 / Gamma(1 + 1/m), by the inverse CDF:
//     F(f) = 1 - exp(-(f/lambda)^m),   f = lambda (-ln(1 - u))^(1/m),   u uniform on (0, 1),
//     E[f] = lambda Gamma(1 + 1/m) = 1,   CoV^2 = Gamma(1 + 2/m) / Gamma(1 + 1/m)^2 - 1.
// Lognormal with coefficient of variation c:
//     f = exp(mu + sigma z),  z standard normal,  sigma^2 = ln(1 + c^2),  mu = -sigma^2 / 2,
//     so E[f] = exp(mu + sigma^2/2) = 1 and Var[f] = (exp(sigma^2) - 1) E[f]^2 = c^2.
// Flaw planes: a Poisson number of planes per specimen, each through a particle centre drawn uniformly,
// with isotropic normals, weakening the bonds across them.
// References: Weibull (1951); Yade JCFpm's Weibull-distributed bond sections ("adding rock heterogeneity");
// ../shared/reference/dwt-validation.md, "Techniques with a record". Draws come from ob::Rng only (its
// stream is fixed by this code; std:: distributions differ between standard libraries).
#include "core/rng.hpp"
#include "scenario/bonding.hpp"
#include "state/bond_store.hpp"

#include <cstdint>
#include <vector>

namespace ob {

/// A Weibull factor of mean 1 with modulus m > 0 (one or, with probability 2^-53, two uniform draws:
/// u = 0 is drawn again so that f > 0).
double unit_mean_weibull(Rng& rng, double modulus);

/// A lognormal factor of mean 1 and coefficient of variation cov > 0 (one Rng::normal() draw).
double unit_mean_lognormal(Rng& rng, double cov);

/// One factor of the scatter's distribution (1 for none, with no draw).
double unit_mean_factor(Rng& rng, const StrengthScatter& scatter);

/// The scatter's own stream: Rng(seed ^ this), apart from the packing's Rng(seed) and the random
/// rotation's Rng(seed ^ 0x5DEECE66D).
inline constexpr std::uint64_t strength_scatter_stream = 0xA5C396E1B07D4F29ull;

/// Multiplies each bond's tensile and shear strength by one factor f, drawn in bond order from
/// Rng(seed ^ strength_scatter_stream). Distribution none leaves the store untouched (no draw).
void scatter_bond_strengths(BondStore& bonds, const StrengthScatter& scatter, std::uint64_t seed);

/// A Poisson count of mean `mean` >= 0 (Knuth's product of uniforms; `mean` up to a few hundred).
int poisson_count(Rng& rng, double mean);

/// A unit vector uniform on the sphere (Marsaglia 1972: (u, v) uniform in the unit disc).
Vec3 uniform_direction(Rng& rng);

/// One flaw plane: n . (x - point) = 0.
struct FlawPlane {
    Vec3 point = Vec3::Zero();
    Vec3 normal = Vec3::UnitZ();
};

/// The flaws' own streams: Rng(seed ^ flaw_count_stream) draws their count, Rng(seed ^ flaw_plane_stream)
/// the planes one after the other, so the first k planes are the same for any count >= k (a higher mean
/// adds planes to a lump and leaves those it had).
inline constexpr std::uint64_t flaw_count_stream = 0x6A09E667F3BCC909ull;
inline constexpr std::uint64_t flaw_plane_stream = 0xBB67AE8584CAA73Bull;

/// What weaken_flaw_planes did.
struct FlawDraw {
    std::vector<FlawPlane> planes;
    std::size_t bonds_weakened = 0;
};

/// Multiplies the tensile and shear strength of every bond that crosses one of `planes` by `factor`, in
/// (0, 1], once however many it crosses; returns how many. A bond crosses a plane when its two particle
/// centres lie on different sides: n . (x - point) > 0 on one, <= 0 on the other (a centre on the plane
/// counts as on its negative side).
std::size_t weaken_bonds_across(BondStore& bonds, const ParticleStore& particles,
                                const std::vector<FlawPlane>& planes, double factor);

/// Draws a specimen's flaw planes and weakens the bonds across them (weaken_bonds_across with
/// flaws.strength_factor): their count is poisson_count(flaws.mean_count) from Rng(seed ^
/// flaw_count_stream); plane k passes through the centre of a particle drawn uniformly over `particles`'
/// storage order, with a normal from uniform_direction, both from Rng(seed ^ flaw_plane_stream). A mean of
/// 0 draws nothing.
FlawDraw weaken_flaw_planes(BondStore& bonds, const ParticleStore& particles, const BondFlaws& flaws,
                            std::uint64_t seed);

}  // namespace ob
