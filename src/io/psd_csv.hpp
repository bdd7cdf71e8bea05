#pragma once
// Size-distribution tables as CSV, in the layout of shared/data/dwt_gold_ore_table2.csv (measured) and
// paper_simulated_psd_table6.csv (simulated):
//   sieve_mm, then per specific energy Ecs (kWh/t) a column pct_E<Ecs> (retained mass %) and optionally
//   mass_g_E<Ecs> (retained mass, g); one row per sieve, descending, and a last row with sieve_mm = 0
//   for the pan (everything finer than the last sieve).
// Checks (InputError naming file, line and column): unknown or duplicate columns, energies that are not
// positive numbers, a mass column without its percentage column, non-numbers, sieves not strictly
// descending or a pan row missing or not last, percentages outside [0, 100] or not summing to 100 ± 0.5,
// and percentages that disagree with the masses by more than 0.1 percentage points.
#include "analysis/psd.hpp"
#include "analysis/score.hpp"
#include "io/csv.hpp"

#include <span>
#include <string>

namespace ob {

PsdTable read_psd_csv(const std::string& file);
PsdTable parse_psd_csv(const CsvTable& table);

/// One simulated distribution to write: its specific energy (J/kg) and its PSD.
struct PsdAtEnergy {
    double energy = 0.0;  ///< J/kg
    Psd psd;
};

/// The CSV text (measured-table layout, with masses) of PSDs that share one sieve series; `comment` lines
/// are written first, each prefixed with "# ". Throws std::invalid_argument if the series differ.
std::string psd_csv(std::span<const PsdAtEnergy> psds, const std::vector<std::string>& comment = {});

}  // namespace ob
