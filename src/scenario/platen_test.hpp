#pragma once
// Scenarios `uniaxial_compression` and `brazilian`: a bonded specimen (scenario/specimen.hpp, the same
// builder and bond rules as the drop weight test) pressed between two rigid platens that close at a
// constant speed; every other surface is free (docs/models/rock_tests.md).
//
//   uniaxial_compression  a cylinder (or prism) loaded along its axis z. Axial stress
//                         sigma_a = F / A0 with F the mean of the two platens' forces and A0 the envelope's
//                         cross-section; platen strain eps_a = travel / H0 (H0 the platens' first gap).
//                         E = secant at half the peak (ISRM): E = 0.5 sigma_peak / eps_a(0.5 sigma_peak).
//                         Specimen strains (the "strain gauges"): least-squares fits of the displacements
//                         of the particles in the middle third of the height, u_c = eps_c (x_c - mean);
//                         Poisson's ratio nu = -eps_lateral / eps_axial of those fits at half the peak.
//   brazilian             a disc (cylinder, axis z) loaded across a diameter, along x, between flat
//                         platens: the indirect tensile stress sigma_t = 2 F / (pi D t) (ISRM 1978).
//
// The platens are the engine's PlaneWalls: the lower one fixed, the upper one moving at
// v = strain_rate x H0 toward it. No gravity. The run stops once the load has fallen below
// stop_load_fraction x its peak after the peak, at max_strain, or at max_time. Nothing here does I/O:
// the curve and the frames go to the caller (runner/platen_test_run).
#include "engine/simulation.hpp"
#include "integrate/time_step.hpp"
#include "physics/material.hpp"
#include "scenario/envelope.hpp"
#include "scenario/wall_press.hpp"

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace ob {

enum class PlatenTest { uniaxial_compression, brazilian };

struct PlatenTestSpec {
    PlatenTest test = PlatenTest::uniaxial_compression;
    MaterialIndex platen_material = 0;
    double strain_rate = 1.0;             ///< 1/s: platen closing speed / H0
    double stop_load_fraction = 0.7;      ///< stop after the peak once the load is below this x the peak
    double max_strain = 0.05;             ///< stop at this platen strain (travel / H0)
    double max_time = 1.0;                ///< s
    double curve_interval_strain = 1e-5;  ///< a curve row every this much platen strain
    bool rate_check = true;               ///< run again at half the strain rate and report the peak's change
    double frame_interval_strain = 5e-4;  ///< a ParaView frame every this much platen strain (0: none)
};

struct PlatenTestSetup {
    PlatenTestSpec test;
    ContactLaw contact = HertzMindlin{};
    BondLaw bond_law = ParallelBond{};
    BondedContact bonded_contact = BondedContact::additive;
    double dt = 0.0;
    double max_overlap_ratio = 0.25;
    double neighbor_skin = 0.0;  ///< m; 0 = the engine's choice
    int threads = 1;
};

/// The specimen's geometry as the formulas use it (m, m^2).
struct PlatenGeometry {
    Vec3 axis = Vec3::UnitZ();  ///< loading direction
    double gap = 0.0;           ///< H0: the platens' first distance (the specimen's extent along the axis)
    double area = 0.0;          ///< uniaxial: the envelope's cross-section A0
    double diameter = 0.0;      ///< brazilian: D
    double thickness = 0.0;     ///< brazilian: t
    double volume = 0.0;        ///< envelope volume (bulk density, wave speed)
};

struct PlatenCurvePoint {
    double time = 0.0;                ///< s
    double travel = 0.0;              ///< m the platens have closed
    double strain = 0.0;              ///< travel / H0
    double force_top = 0.0;           ///< N on the moving platen (> 0 compressing)
    double force_bottom = 0.0;        ///< N on the fixed platen
    double stress = 0.0;              ///< Pa: sigma_a (uniaxial) or sigma_t (brazilian), from the mean force
    double axial_strain_mid = 0.0;    ///< specimen fit, > 0 shortening
    double lateral_strain_mid = 0.0;  ///< specimen fit, mean of the two lateral directions, > 0 widening
    double volumetric_strain = 0.0;   ///< axial_mid - 2 lateral_mid, > 0 compacting
    std::size_t broken_tension = 0;   ///< bonds broken so far, by mode
    std::size_t broken_shear = 0;
};

struct PlatenTestResult {
    PlatenGeometry geometry;
    std::vector<PlatenCurvePoint> curve;
    double dt = 0.0;
    std::uint64_t steps = 0;
    double platen_speed = 0.0;  ///< m/s
    double peak_stress = 0.0;   ///< Pa: UCS or BTS
    double peak_force = 0.0;    ///< N (mean of the platens)
    double strain_at_peak = 0.0;
    double youngs_modulus = 0.0;      ///< Pa, secant at half the peak on the platen strain (uniaxial)
    double youngs_modulus_mid = 0.0;  ///< Pa, the same on the specimen's axial strain
    double poisson_ratio = 0.0;       ///< from the specimen strains at half the peak (uniaxial)
    double bulk_density = 0.0;        ///< kg/m^3: particle mass / envelope volume
    double wave_speed = 0.0;          ///< m/s: sqrt(E / bulk density) (uniaxial)
    double speed_ratio = 0.0;         ///< platen speed / wave speed
    std::size_t bonds = 0;
    std::size_t broken_tension = 0;
    std::size_t broken_shear = 0;
    bool reached_stop = false;     ///< the load fell below stop_load_fraction x the peak
    std::string end_reason;        ///< "post_peak", "max_strain" or "max_time"
    std::uint64_t state_hash = 0;  ///< FNV-1a of positions and velocities in id order (reproducibility)
};

/// Told of frame `index` (0, 1, ...; the last one at the end of the run) with the simulation then.
using PlatenFrameWriter = std::function<void(int index, const Simulation& sim)>;

/// The geometry of `specimen` for `test` (envelope: the specimen's, for the area, diameter and thickness).
PlatenGeometry platen_geometry(PlatenTest test, const Envelope& envelope, const ParticleStore& particles);

/// The step's criteria: the bonded specimen's (wall_press_time_step: Rayleigh, the contact law's duration at
/// the platen speed, bonds).
TimeStepReport platen_test_time_step(const BuiltSpecimen& specimen, const MaterialTable& materials,
                                     const PlatenTestSpec& spec, const Envelope& envelope,
                                     const TimeStepSettings& criteria,
                                     const ContactLaw& law = HertzMindlin{});

/// Runs the test on `specimen` and reduces its curve (E, nu, peak). `frame` may be empty.
PlatenTestResult run_platen_test(BuiltSpecimen specimen, MaterialTable materials, const Envelope& envelope,
                                 const PlatenTestSetup& setup, const PlatenFrameWriter& frame = {});

/// The curve's reductions, recomputed from the rows (peak, secant modulus and Poisson's ratio at half the
/// peak, by linear interpolation between the rows around it).
void reduce_platen_curve(PlatenTestResult& r, PlatenTest test);

}  // namespace ob
