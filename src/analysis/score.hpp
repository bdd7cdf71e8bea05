#pragma once
// Scoring a simulated fragment size distribution against a measured one, as the seed paper does
// (shared/data/README.md, "How the paper scores a simulated PSD"; docs/models/fragments_and_sieving.md).
//
// Paper score (per specific energy): the 8 classes "retained on" 37.5, 26.5, 19.0, 13.2, 9.5, 6.7 and
// 4.75 mm plus one class "< 4.75 mm" (all finer classes and the pan lumped); score = mean over the 8
// classes of |simulated % - measured %| (percentage points). With the paper's Table 6 against its Table 2
// this is 1.96, 3.31 and 1.66 at 0.10, 0.25 and 1.00 kWh/t.
// All-classes score: the same mean over every class of the measured table (its sieves and its pan),
// available only when the simulated table has every measured sieve.
// Passing score: the mean over the measured table's sieves D_m of |simulated P(D_m) - measured P(D_m)|,
// P(D_m) the cumulative % passing D_m = the sum of the retained % of every finer class and the pan
// (percentage points; also only with every measured sieve). It is the L1 distance of the two cumulative
// curves on the sieve series (a discrete Wasserstein distance in sieve steps): mass moved between two
// adjacent classes counts once, not twice, and a fine sieve sums the many small fragments, so for a
// chaotic breakage it varies more smoothly with the parameters than the class differences
// (docs/calibration.md, "Noise"). Not the paper's measure: an option of `orebreak calibrate`.
//
// Lumping a table onto a coarser series S_0 > ... > S_{K-1} (each S_k one of the table's sieves): class k
// holds the table's classes with aperture a, S_k <= a < S_{k-1} (k = 0: a >= S_0), the last class holds
// those with a < S_{K-1} and the pan. Percentages are used as published (not renormalised).
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace ob {

/// 1 kWh/t in J/kg (3.6e6 J per 1000 kg).
inline constexpr double joule_per_kg_per_kwh_per_t = 3600.0;

/// One specific energy's distribution in a table.
struct PsdSeries {
    double energy = 0.0;                ///< J/kg, specific impact energy Ecs
    std::string label;                  ///< the energy as written in the file (kWh/t), e.g. "0.10"
    std::string column;                 ///< name of the percentage column, for messages
    std::vector<double> retained_pct;   ///< % per class: the sieves, then the pan
    std::vector<double> retained_mass;  ///< kg per class; empty when the table gives no masses
};

/// A size-distribution table (measured or simulated), with where it came from for messages.
struct PsdTable {
    std::string source;  ///< file name
    int header_line = 0;
    std::vector<double> aperture;  ///< m, strictly descending, > 0; one more class follows: the pan
    std::vector<int> class_line;   ///< source line of each class (aperture.size() + 1 entries)
    std::vector<PsdSeries> series;
};

/// The paper's seven scoring sieves, 37.5 .. 4.75 mm, in m.
std::vector<double> paper_score_sieves();

/// Whether two apertures (m) are the same sieve (relative 1e-9: "19.00" and "19" mm match).
bool same_sieve(double a, double b);

/// The sieves of `sieves` that `table` lacks.
std::vector<double> missing_sieves(const PsdTable& table, std::span<const double> sieves);

/// Series `s` of `table` lumped onto `sieves` (see the header comment): sieves.size() + 1 percentages.
/// Throws std::invalid_argument if a sieve is not one of the table's.
std::vector<double> lump_classes(const PsdTable& table, std::size_t s, std::span<const double> sieves);

struct ClassComparison {
    double aperture = 0.0;   ///< m; 0 for the finer-than-the-last-sieve class
    double measured = 0.0;   ///< %
    double simulated = 0.0;  ///< %
    double abs_diff = 0.0;   ///< percentage points
};

struct EnergyScore {
    double energy = 0.0;                         ///< J/kg
    std::string label;                           ///< as in the measured file
    std::vector<ClassComparison> paper_classes;  ///< the 8 classes, coarse to fine
    double paper_score = 0.0;                    ///< percentage points
    std::optional<double> all_classes_score;     ///< percentage points; nullopt when not available
    std::optional<double> passing_score;         ///< percentage points; nullopt when not available
    std::size_t measured_classes = 0;            ///< classes of the measured table (sieves + pan)
    std::vector<double> simulated_lacks;         ///< measured sieves (m) the simulated table lacks
};

/// Scores every series of `simulated` against the measured series of the same energy. Throws InputError
/// (file, line, column) when a simulated energy has no measured series or a table lacks a paper sieve.
std::vector<EnergyScore> score_psd(const PsdTable& measured, const PsdTable& simulated);

}  // namespace ob
