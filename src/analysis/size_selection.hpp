#pragma once
// Basic-particle diameters from the sieve series, the seed paper's §4.1 (Eqs. 5-8); docs/size_selection.md.
//
// A set of basic diameters d_1 < ... < d_n is valid for the sieves D_1 .. D_M and a tolerance τ when
// every sieve can be written as an integer combination of the diameters (Eq. 5/6, "≈" of Eq. 7):
//     |Σ_i k_mi · d_i − D_m| < τ   for every m,   k_mi ∈ {0, 1, 2, ...}   (or k_mi >= 1, see below).
// The paper (τ = 1 mm, sieves 6.7 .. 37.5 mm, diameters below the 4.75 mm cut) takes d = (1, 2, 3) mm
// with the Eq. 8 matrix, whose every entry is >= 1 ("each classification size should be composed of
// several basic particle sizes"); `every_size_in_every_sieve` asks for that (k_mi >= 1), off allows 0.
//
// The k row of one sieve: among the combinations within τ, the one with the smallest |error|, then the
// fewest particles Σ_i k_mi, then the smaller sum (an error of ±e ties otherwise); among equal counts the
// dynamic programme's choice is deterministic (it prefers adding the larger diameters). It is found
// exactly by an unbounded min-count knapsack over the reachable sums: sizes are resolved to 1 µm
// (integers), and sums are enumerated in steps of g = gcd of the diameters, up to D_m + τ (when
// k_mi >= 1 is required, the row's mandatory Σ_i d_i is taken first).
//
// Ranking of the valid sets (best first):
//   1. fewest sizes n;
//   2. fewest basic particles to fill a specimen of volume V at fill fraction φ with equal volume shares:
//        N = Σ_i (φ V / n) / (π d_i³ / 6).
//      N is proportional to (1/n) Σ_i d_i⁻³, so V and φ only scale the printed number, not the order;
//   3. smallest largest |error| over the sieves; 4. smallest mean |error|; 5. smallest Σ k; 6. the
//   diameters in lexicographic order.
// Pure functions: sizes in m, no I/O; bad arguments throw std::invalid_argument.
#include <cstddef>
#include <optional>
#include <span>
#include <vector>

namespace ob {

/// Candidate diameters on a grid: first, first + step, ... up to last (inclusive, within step·1e-9),
/// keeping those strictly below `below` (m). Throws on step <= 0, first <= 0 or last < first.
std::vector<double> diameter_grid(double first, double last, double step, double below);

/// The sieves (m) strictly above `cut` (m), largest first; the pan (0) and the cut sieve itself drop out.
std::vector<double> sieves_above(std::span<const double> sieves, double cut);

/// One sieve written as a combination of the basic diameters.
struct SieveCombination {
    double sieve = 0.0;  ///< m, D_m
    std::vector<int> k;  ///< k_mi per diameter (same order as the set's diameters)
    double sum = 0.0;    ///< m, Σ_i k_mi d_i
    double error = 0.0;  ///< m, signed: sum − D_m
    int particles = 0;   ///< Σ_i k_mi
};

/// The best combination of `diameters` (m, > 0) for `sieve` within `tolerance` (m), per the header's
/// order; nullopt when no combination is within the tolerance.
std::optional<SieveCombination> best_combination(std::span<const double> diameters, double sieve,
                                                 double tolerance, bool every_size_in_every_sieve);

/// The closest any combination of `diameters` gets to `sieve` (|error|, m), ignoring the tolerance;
/// used to explain why a sieve cannot be met. Searches sums up to 2·sieve.
double closest_approach(std::span<const double> diameters, double sieve, bool every_size_in_every_sieve);

/// Checks a given k matrix (rows = sieves, columns = diameters) against the tolerance: per sieve the
/// combination it gives, and whether all are within the tolerance (and k >= 0, or >= 1 if required).
struct KMatrixCheck {
    std::vector<SieveCombination> rows;
    bool valid = false;
};
KMatrixCheck check_k_matrix(std::span<const double> diameters, std::span<const double> sieves,
                            const std::vector<std::vector<int>>& k, double tolerance,
                            bool every_size_in_every_sieve);

struct SizeSelectionSpec {
    std::vector<double> sieves;                      ///< m, the sieves D_m to represent (> 0, distinct)
    std::vector<double> candidates;                  ///< m, the candidate basic diameters (> 0, distinct)
    double tolerance = 1e-3;                         ///< m, τ
    std::size_t min_sizes = 1;                       ///< fewest diameters in a set
    std::size_t max_sizes = 4;                       ///< most diameters in a set
    bool every_size_in_every_sieve = true;           ///< require k_mi >= 1 (the paper's Eq. 8)
    double specimen_volume = 40e-3 * 40e-3 * 39e-3;  ///< m³, V for the particle count (paper: 40x40x39 mm)
    double fill_fraction = 0.574;                    ///< φ for the particle count (paper, Table 5 mix)
};

struct SizeSet {
    std::vector<double> diameters;        ///< m, ascending
    std::vector<SieveCombination> rows;   ///< one per sieve, in the spec's sieve order
    double particles_for_specimen = 0.0;  ///< N of the header's ranking (equal volume shares)
    double max_abs_error = 0.0;           ///< m
    double mean_abs_error = 0.0;          ///< m
    int total_k = 0;                      ///< Σ_m Σ_i k_mi
};

/// Why a sieve blocks: how many of the tried sets fail it, and the closest any tried set gets.
struct SieveBlock {
    double sieve = 0.0;  ///< m
    std::size_t sets_failing = 0;
    double closest_abs_error = 0.0;   ///< m, over all tried sets
    std::vector<double> closest_set;  ///< m, a set achieving it
};

struct SizeSelection {
    std::vector<SizeSet> valid;  ///< ranked best first
    std::size_t sets_tried = 0;
    std::vector<SieveBlock> sieves;  ///< per sieve (spec order): failures over the tried sets
};

/// N of the ranking for `diameters` (m): basic particles filling volume·fill with equal volume shares.
double specimen_particle_count(std::span<const double> diameters, double volume, double fill_fraction);

/// Tries every subset of the candidates with min_sizes .. max_sizes members and ranks the valid ones.
/// Throws std::invalid_argument on an empty or non-positive sieve list, no candidates, a candidate not
/// below the smallest sieve, tolerance <= 0, or min_sizes > max_sizes / min_sizes = 0.
SizeSelection select_sizes(const SizeSelectionSpec& spec);

}  // namespace ob
