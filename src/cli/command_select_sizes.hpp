#pragma once
// `orebreak select-sizes`: basic-particle diameters whose integer combinations reproduce the sieve sizes
// within a tolerance (the seed paper's §4.1, Eqs. 5-8; analysis/size_selection.hpp, docs/size_selection.md).
#include <CLI/CLI.hpp>

#include <iosfwd>
#include <string>

namespace ob {

struct SelectSizesOptions {
    std::string sieves;     ///< "6.7,9.5,..." mm (or measured)
    std::string measured;   ///< PSD CSV (dwt_gold_ore_table2.csv layout); its sieves are used
    std::string diameters;  ///< "1,2,3" mm: evaluate this one set instead of searching the grid
    double cut_mm = 4.75;   ///< keep sieves > cut; basic diameters < cut
    double tolerance_mm = 1.0;
    std::string grid = "0.5:5:0.5";  ///< candidate diameters, FIRST:LAST:STEP mm
    std::size_t min_sizes = 1;
    std::size_t max_sizes = 4;
    bool allow_zero_k = false;  ///< allow k_mi = 0 (default: every size in every sieve, Eq. 8)
    std::string specimen_mm = "40,40,39";
    double fill_fraction = 0.574;
    std::size_t top = 10;
    std::string json;
};

CLI::App* add_select_sizes_command(CLI::App& app, SelectSizesOptions& options);

/// Prints the ranked sets (or why none exists) and writes --json. Returns 0 when a valid set exists, 2
/// when none does (the explanation is printed); throws InputError on bad input.
int run_select_sizes_command(const SelectSizesOptions& options, std::ostream& out, std::ostream& err);

}  // namespace ob
