#pragma once
// Calibration files: TOML -> CalibrationSpec (docs/calibration.md). The base case and the measured PSD are
// loaded and checked here too, so every mistake (an unknown key, an energy the case or the measured table
// lacks, a parameter key the case does not know) is an InputError naming the calibration file, line and key
// before anything runs.
#include "analysis/score.hpp"
#include "calibration/calibration_spec.hpp"
#include "scenario/case_spec.hpp"

#include <string>

namespace ob {

struct CalibrationInput {
    CalibrationSpec spec;
    CaseSpec base;  ///< the base case with the file's fixed overrides
    PsdTable measured;
};

CalibrationInput load_calibration(const std::string& file);

/// The unit of a rock target's `measured` value, in SI per unit: 1e9 (GPa) for Young's modulus, 1e6 (MPa)
/// for UCS and BTS, 1 for Poisson's ratio (the quantity's name in the file carries it).
double rock_quantity_unit(RockQuantity q);

}  // namespace ob
