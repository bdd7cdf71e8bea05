#pragma once
// Outputs of scenarios uniaxial_compression and brazilian: the curve as CSV, a gnuplot script of it (data
// inline, like psd_plot.gp) and the summary's keys (docs/case_file.md, "uniaxial_compression and brazilian").
#include "scenario/platen_test.hpp"

#include <nlohmann/json.hpp>

#include <optional>
#include <string>

namespace ob {

/// One row per curve point: time, platen travel and strain, the platens' forces, the stress, the specimen
/// strains and the broken bonds by mode (units in the header).
std::string platen_curve_csv(const PlatenTestResult& r);

/// The gnuplot script drawing the curve to `png_name`: stress against platen strain (uniaxial: with the
/// specimen's axial, lateral and volumetric strains), or force against platen travel (brazilian).
std::string platen_curve_plot_script(const PlatenTestResult& r, PlatenTest test, const std::string& title,
                                     const std::string& png_name);

/// The result's summary keys; `half_rate`: the rate check's run at half the strain rate.
nlohmann::json platen_test_json(const PlatenTestResult& r, PlatenTest test,
                                const std::optional<PlatenTestResult>& half_rate);

}  // namespace ob
