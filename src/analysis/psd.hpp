#pragma once
// Particle (fragment) size distribution by sieving, and the JKTech t-family read from it.
// docs/models/fragments_and_sieving.md; reference/models.md §3 (t10, t_n, the original size).
//
// Classes: sieves D_0 > D_1 > ... > D_{M-1} > 0 and the pan. A fragment of size s is retained on
//   D_0      if s >= D_0 (the top sieve also holds any oversize),
//   D_m      if D_m <= s < D_{m-1},
//   the pan  if s < D_{M-1}.
// Cumulative passing P(D_m) = 100 · (mass of fragments with s < D_m) / total mass.
// t_n = P(D_orig / n), read from the sieve curve by interpolation linear in ln(size) between adjacent
// sieves (semi-log, as the curves are plotted); above the top sieve the curve runs to 100 % at the largest
// fragment size; below the finest sieve it is not defined (the pan is not sized).
#include "physics/particle_crushing.hpp"

#include <optional>
#include <span>
#include <vector>

namespace ob {

struct SizedMass {
    double size = 0.0;  ///< m, the fragment's size measure (fragment_size.hpp)
    double mass = 0.0;  ///< kg
};

/// The sieve series of the seed paper's Table 2 (shared/data/dwt_gold_ore_table2.csv), m, descending:
/// 37.5 26.5 19 13.2 9.5 6.7 4.75 3.35 2.36 1.7 1.18 0.85 0.6 0.43 0.3 mm (the pan is implicit).
std::vector<double> dwt_sieve_series();

/// The original size of a DWT fraction: the geometric mean of its bounding sieves, √(upper·lower) (m);
/// √(45 · 37.5) mm = 41.08 mm for the seed paper's fraction.
double fraction_original_size(double upper, double lower);

struct Psd {
    std::vector<double> aperture;       ///< m, descending, the sieves D_0 .. D_{M-1}
    std::vector<double> retained_mass;  ///< kg per class: the M sieves, then the pan (M + 1 entries)
    std::vector<double> retained_pct;   ///< % of total_mass per class, same layout
    std::vector<double> passing_pct;    ///< % passing each sieve (M entries)
    double total_mass = 0.0;            ///< kg, the sum of retained_mass (in class order)
    double largest_size = 0.0;          ///< m, largest fragment size
    std::size_t fragment_count = 0;
};

/// Sieves `fragments` on `apertures` (m, strictly descending, positive). Every fragment lands in exactly
/// one class, so no mass is lost or counted twice. Throws std::invalid_argument on a bad series, a
/// negative or non-finite size or mass, or zero total mass.
Psd sieve_fragments(std::span<const SizedMass> fragments, std::span<const double> apertures);

/// Appends the sieve items of one crushed grain of diameter `diameter` (m) and mass `mass` (kg): in each
/// class below the grain's diameter, an item at the class's lower aperture (at half the finest aperture
/// for the pan) carrying the mass fraction passing(upper) - passing(lower) of the crushed grain's product
/// (physics/particle_crushing.hpp; the top class has no upper aperture: passing 1). The items add up to
/// `mass`; sieve_fragments counts each as a fragment.
void add_crushed_fines(std::vector<SizedMass>& items, double diameter, double mass,
                       const ParticleCrushing& crushing, std::span<const double> apertures);
/// Mean and sample standard deviation (n - 1; 0 for one value) per class of equal-length rows, e.g. the
/// retained % of each replicate. Throws std::invalid_argument on no rows or rows of unequal length.
struct ClassSpread {
    std::vector<double> mean;
    std::vector<double> sd;
};
ClassSpread class_spread(std::span<const std::vector<double>> rows);

/// % passing `size` (m) on the sieve curve of `psd` (see the header comment); nullopt below the finest
/// sieve.
std::optional<double> percent_passing(const Psd& psd, double size);

/// t_n = % passing original_size / n (m).
std::optional<double> t_n(const Psd& psd, double original_size, double n);

struct TFamily {
    std::optional<double> t2, t4, t10, t25, t50, t75;  ///< %
};
TFamily t_family(const Psd& psd, double original_size);

}  // namespace ob
