#pragma once
// A gnuplot script that plots simulated against measured size distributions (cumulative % passing
// against sieve size, log axis), with the data inline so that the script is self-contained and can be
// rerun or edited by hand: `gnuplot psd_plot.gp` writes psd_plot.png beside it.
#include "analysis/breakage_fit.hpp"
#include "analysis/psd.hpp"
#include "analysis/score.hpp"

#include <optional>
#include <string>
#include <vector>

namespace ob {

struct PlotSeries {
    std::string label;                ///< legend entry, e.g. "simulated 0.10 kWh/t"
    std::vector<double> size_mm;      ///< sieve sizes (mm), descending
    std::vector<double> passing_pct;  ///< cumulative % passing each sieve
    bool measured = false;            ///< drawn as points (measured) or lines (simulated)
    int colour = 0;                   ///< series of one energy share a colour index
    /// A simulated series' 90 % band of resampled tests (% passing per sieve; empty: none), drawn shaded
    std::vector<double> band_low_pct, band_high_pct;
};

/// Cumulative passing of every series of a table (sieves only; the pan has no size).
std::vector<PlotSeries> plot_series(const PsdTable& table, bool measured, const std::string& prefix);

/// The gnuplot script writing `png_name` (relative to the script's directory).
std::string psd_plot_script(const std::vector<PlotSeries>& series, const std::string& title,
                            const std::string& png_name);

}  // namespace ob

namespace ob {

/// Runs `gnuplot` on the script, writing `png_name` there (in the script's directory). Returns an empty
/// string on success, else why not (gnuplot missing from PATH, or its exit status); the caller decides
/// whether that matters.
std::string run_gnuplot(const std::string& script_path, const std::string& png_name);

/// The gnuplot script of t10 against Ecs writing `png_name`: the simulated and the measured points, each
/// with its fitted curve t10 = A (1 - exp(-b Ecs)) and A·b in the legend where it has a fit.
std::string t10_plot_script(const BreakageComparison& c, const std::string& title,
                            const std::string& png_name);

}  // namespace ob
