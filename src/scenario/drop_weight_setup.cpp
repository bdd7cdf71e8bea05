#include "scenario/drop_weight_setup.hpp"

#include "core/error.hpp"
#include "scenario/heterogeneity.hpp"
#include "scenario/lump_draws.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace ob {

/// Moves the specimen so it rests on the anvil (lowest surface at z = 0), centred on the z axis.
void place_on_anvil(ParticleStore& p) {
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
    Vec3 hi = -lo;
    for (std::size_t k = 0; k < p.size(); ++k) {
        lo = lo.cwiseMin(p.position[k] - Vec3::Constant(p.radius[k]));
        hi = hi.cwiseMax(p.position[k] + Vec3::Constant(p.radius[k]));
    }
    const Vec3 shift(-0.5 * (lo.x() + hi.x()), -0.5 * (lo.y() + hi.y()), -lo.z());
    for (auto& x : p.position) x += shift;
}

double top_of(const ParticleStore& p) {
    double top = -std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < p.size(); ++k) top = std::max(top, p.position[k].z() + p.radius[k]);
    return top;
}

namespace {

/// Turns the lump by its pose (drawn from its seed) and records the pose in `run`.
void pose_lump(Specimen& sp, DropWeightRun& run, LumpPose pose, std::uint64_t seed) {
    if (pose == LumpPose::as_built) return;
    const LumpPoseDraw d = draw_lump_pose(pose, seed, sp.envelope, sp.rotation);
    run.pose_face = d.face;
    run.pose_turn = d.turn;
    sp.rotation = d.rotation * sp.rotation;
    for (auto& x : sp.particles.position) x = d.rotation * x;
}

/// Lump `rep` on the anvil: built (or the prebuilt one), posed and placed; its pose, mass and size go to
/// `run`.
Specimen lay_lump(const DropWeightSetup& setup, const DropWeightSpec& spec, int rep, const MaterialTable& mt,
                  DropWeightRun& run) {
    Specimen sp;
    const std::uint64_t seed = setup.specimen.seed + static_cast<std::uint64_t>(rep);
    if (setup.prebuilt) {
        sp = *setup.prebuilt;
        run.prebuilt = true;
    } else {
        SpecimenSpec ss = setup.specimen;
        ss.seed = seed;
        sp = build_specimen(ss, setup.types, mt, setup.bond_rules, setup.threads, setup.packings.get());
        if (!sp.packing.converged)
            throw NumericalError("the specimen packing did not relax within specimen.packing.max_sweeps (" +
                                 std::to_string(sp.packing.sweeps) +
                                 " sweeps); lower the fill fraction or raise the limit");
    }
    if (spec.lump_strength_cov > 0.0) {
        // Lump-to-lump scatter: one factor on every bond of this lump, from the seed's own stream.
        run.strength_factor = draw_lump_strength_factor(spec.lump_strength_cov, seed);
        for (BondParameters& b : sp.bonds.params) {
            b.tensile_strength *= run.strength_factor;
            b.shear_strength *= run.strength_factor;
        }
    }
    if (sp.envelope.shape == Envelope::Shape::polyhedron && sp.envelope.polyhedron) {
        const RockPolyhedron& rock = *sp.envelope.polyhedron;
        LumpShape& s = run.shape;
        s.polyhedron = true;
        s.faces = rock.faces;
        s.stable_facets = static_cast<int>(rock.shape.stable_facets().size());
        s.elongation = rock.elongation;
        s.flatness = rock.flatness;
        s.semi_axis_a = rock.semi_axes.x();
        s.semi_axis_b = rock.semi_axes.y();
        s.semi_axis_c = rock.semi_axes.z();
        s.sieve_size = rock.sieve_size;
        s.volume = rock.shape.volume();
    }
    pose_lump(sp, run, spec.pose, seed);
    place_on_anvil(sp.particles);
    if (run.shape.polyhedron) {
        // A drawn lump may be longer than the nominal size the case was checked with.
        double reach = 0.0;
        for (std::size_t k = 0; k < sp.particles.size(); ++k)
            reach = std::max(reach, std::hypot(sp.particles.position[k].x(), sp.particles.position[k].y()) +
                                        sp.particles.radius[k]);
        if (reach > 0.5 * spec.hammer_diameter)
            throw InputError("", 0, "drop_weight.hammer_diameter_mm",
                             "lump " + std::to_string(rep) + " (a drawn polyhedron) reaches " +
                                 std::to_string(reach * 1e3) + " mm from the hammer's axis, beyond its face");
    }
    for (double m : sp.particles.mass) run.specimen_mass += m;
    std::vector<Vec3> centres(sp.particles.position.begin(), sp.particles.position.end());
    run.lump_size = fragment_size(spec.size_measure, centres, sp.particles.radius);
    run.bonds_formed = sp.bonds.size();
    run.flaw_planes = sp.flaw_planes;
    run.flaw_bonds = sp.flaw_bonds;
    return sp;
}

/// The hammer of `test` over the lump, its drop height, speed and energy (to `run`), and the step.
GuidedCylinder aim_hammer(const DropWeightSetup& setup, const DropWeightSpec& spec,
                          const DropWeightTest& test, const Specimen& sp, const MaterialTable& mt,
                          DropWeightRun& run, TimeStepReport& report) {
    run.drop_height = test.specific_energy
                          ? *test.specific_energy * run.specimen_mass / (test.hammer_mass * g_earth)
                          : *test.drop_height;
    run.impact_speed = std::sqrt(2.0 * g_earth * run.drop_height);
    run.energy.input = test.hammer_mass * g_earth * run.drop_height;
    run.specific_energy = run.energy.input / run.specimen_mass;

    const Material& lead = mt.material(spec.hammer_material);
    GuidedCylinder hammer;
    hammer.radius = 0.5 * spec.hammer_diameter;
    hammer.mass = test.hammer_mass;
    hammer.height = lead.density > 0.0
                        ? test.hammer_mass / (lead.density * pi * hammer.radius * hammer.radius)
                        : spec.hammer_diameter;
    hammer.axis = Vec3::UnitZ();
    hammer.base_centre = Vec3(0.0, 0.0, top_of(sp.particles) + spec.start_gap);
    hammer.velocity = -run.impact_speed;
    hammer.material = spec.hammer_material;
    run.hammer_start_height = hammer.base_centre.z();

    report = drop_weight_time_step(setup, sp, mt, hammer, run.impact_speed);
    return hammer;
}

}  // namespace

ImpactSetup set_up_impact(const DropWeightSetup& setup, const DropWeightSpec& spec,
                          const DropWeightTest& test, int rep, const MaterialTable& mt) {
    ImpactSetup out;
    out.specimen = lay_lump(setup, spec, rep, mt, out.run);
    TimeStepReport report;
    out.hammer = aim_hammer(setup, spec, test, out.specimen, mt, out.run, report);
    out.run.dt = choose_time_step(setup.requested_dt, setup.force_dt, report);
    out.run.min_dt = out.run.dt;
    out.run.bond_omega_squared = report.bond_omega_squared;
    out.run.neighbor_skin = setup.neighbor_skin;
    if (!(out.run.neighbor_skin > 0.0) && !out.specimen.particles.empty()) {
        // The engine's own choice, 0.4 of the smallest radius, fixed at the lump's: crushed grains' remnants
        // would shrink it at each build (the results do not depend on the skin, only how often the list
        // is rebuilt).
        const std::vector<double>& r = out.specimen.particles.radius;
        out.run.neighbor_skin = 0.4 * *std::min_element(r.begin(), r.end());
    }
    out.crushing =
        draw_crushing(out.specimen.particles, mt, setup.specimen.seed + static_cast<std::uint64_t>(rep));
    return out;
}

Simulation make_impact_simulation(const DropWeightSetup& setup, const DropWeightSpec& spec,
                                  const MaterialTable& mt, double dt, double skin,
                                  const GuidedCylinder& hammer, ParticleStore particles, BondStore bonds,
                                  int threads) {
    SimulationSettings s;
    s.dt = dt;
    s.gravity = Vec3(0.0, 0.0, -g_earth);
    s.contact = setup.contact;
    s.bond = setup.bond_law;
    s.threads = threads;
    s.bonded_contact = setup.bonded_contact;
    s.max_overlap_ratio = setup.max_overlap_ratio;
    s.neighbor.skin = skin;
    // The domain is a blow-up guard, not the test's shroud: a sphere squeezed out of the pinched bed can
    // leave at a few hundred m/s (docs/models/drop_weight.md, "Overlaps and ejected particles") and is
    // still a fragment, so the box holds 300 m/s over the safety limit max_time (at least 1 m). A far-flung
    // sphere costs nothing: the neighbour grid keeps only the occupied cells.
    const double reach = std::max(1.0, 300.0 * spec.max_time);
    s.domain_lo = Vec3(-reach, -reach, -0.01);
    s.domain_hi = Vec3(reach, reach, hammer.base_centre.z() + hammer.height + reach);
    Simulation sim(std::move(particles), mt, s);
    sim.set_bonds(std::move(bonds));
    sim.add_wall(PlaneWall{.name = "anvil", .normal = Vec3::UnitZ(), .material = spec.anvil_material});
    sim.set_hammer(hammer);
    return sim;
}

std::vector<TimeStepReport> drop_weight_step_reports(const DropWeightSetup& setup, const DropWeightSpec& spec,
                                                     const MaterialTable& mt) {
    DropWeightRun lump;
    const Specimen sp = lay_lump(setup, spec, 0, mt, lump);
    std::vector<TimeStepReport> out;
    for (const DropWeightTest& test : spec.tests) {
        DropWeightRun run = lump;
        out.emplace_back();
        aim_hammer(setup, spec, test, sp, mt, run, out.back());
    }
    return out;
}

}  // namespace ob
