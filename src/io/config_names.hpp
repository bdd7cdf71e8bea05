#pragma once
// The config names of the enums that case and calibration files choose: one name-value table per enum
// (io/name_table.hpp). The reader parses a choice with it (ConfigReader::choice) and the writers of
// config.resolved.toml and calibration.json name a value with it (name_of), so what is read and what is
// written back cannot drift apart. A table's order is the order messages list the names in; each key's
// default is given where the key is read.
#include "analysis/fragment_size.hpp"
#include "calibration/calibration_spec.hpp"
#include "engine/simulation.hpp"
#include "physics/contact/hertz_mindlin.hpp"
#include "physics/contact/normal_damping.hpp"
#include "scenario/bonding.hpp"
#include "scenario/case_spec.hpp"
#include "scenario/drop_weight.hpp"
#include "scenario/envelope.hpp"
#include "io/name_table.hpp"

#include <string_view>

namespace ob {

inline constexpr NameTable<Scenario, 5> scenario_names{
    {{"impact", Scenario::impact},
     {"drop_weight", Scenario::drop_weight},
     {"wall_press", Scenario::wall_press},
     {"uniaxial_compression", Scenario::uniaxial_compression},
     {"brazilian", Scenario::brazilian}}};

/// The scenario's name: the `scenario` key's value, the name of its table and of summary.json's field.
constexpr std::string_view scenario_name(Scenario s) { return name_of(scenario_names, s); }

inline constexpr NameTable<ContactLawKind, 2> contact_law_names{
    {{"hertz_mindlin", ContactLawKind::hertz_mindlin}, {"linear_spring", ContactLawKind::linear_spring}}};

inline constexpr NameTable<BondStepMethod, 2> bond_step_names{
    {{"gershgorin", BondStepMethod::gershgorin}, {"spectral", BondStepMethod::spectral}}};

inline constexpr NameTable<BondLawKind, 1> bond_law_names{{{"parallel_bond", BondLawKind::parallel_bond}}};

inline constexpr NameTable<NormalDamping, 3> normal_damping_names{
    {{"no_tension", NormalDamping::no_tension},
     {"edem", NormalDamping::edem},
     {"edem_clipped", NormalDamping::edem_clipped}}};

inline constexpr NameTable<RollingModel, 3> rolling_model_names{
    {{"none", RollingModel::none},
     {"constant_torque", RollingModel::constant_torque},
     {"epsd", RollingModel::epsd}}};

inline constexpr NameTable<BondedContact, 2> bonded_contact_names{
    {{"additive", BondedContact::additive}, {"bond_only", BondedContact::bond_only}}};

inline constexpr NameTable<StrengthScatter::Distribution, 3> strength_distribution_names{
    {{"none", StrengthScatter::Distribution::none},
     {"weibull", StrengthScatter::Distribution::weibull},
     {"lognormal", StrengthScatter::Distribution::lognormal}}};

inline constexpr NameTable<Envelope::Shape, 4> envelope_shape_names{
    {{"prism", Envelope::Shape::prism},
     {"sphere", Envelope::Shape::sphere},
     {"cylinder", Envelope::Shape::cylinder},
     {"polyhedron", Envelope::Shape::polyhedron}}};

inline constexpr NameTable<LumpPose, 3> lump_pose_names{{{"random_face", LumpPose::random_face},
                                                         {"random_3d", LumpPose::random_3d},
                                                         {"as_built", LumpPose::as_built}}};

inline constexpr NameTable<SizeMeasure, 4> size_measure_names{
    {{"sieve", SizeMeasure::sieve},
     {"obb_intermediate", SizeMeasure::obb_intermediate},
     {"equivalent_volume", SizeMeasure::equivalent_volume},
     {"feret_max", SizeMeasure::feret_max}}};

inline constexpr NameTable<CalibrationMode, 2> calibration_mode_names{
    {{"optimise", CalibrationMode::optimise}, {"sweep", CalibrationMode::sweep}}};

inline constexpr NameTable<ObjectiveScore, 2> objective_score_names{
    {{"paper_score", ObjectiveScore::paper_score}, {"passing_score", ObjectiveScore::passing_score}}};

/// A rock target's quantity, named with the unit of its `measured` value (Young's modulus in GPa, the
/// strengths in MPa, Poisson's ratio unitless).
inline constexpr NameTable<RockQuantity, 5> rock_quantity_names{
    {{"youngs_modulus_gpa", RockQuantity::youngs_modulus},
     {"youngs_modulus_mid_gpa", RockQuantity::youngs_modulus_mid},
     {"poisson_ratio", RockQuantity::poisson_ratio},
     {"ucs_mpa", RockQuantity::ucs},
     {"bts_mpa", RockQuantity::bts}}};

}  // namespace ob
