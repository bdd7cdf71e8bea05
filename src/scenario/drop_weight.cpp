#include "scenario/drop_weight.hpp"

#include "analysis/bond_statistics.hpp"
#include "core/error.hpp"
#include "core/rng.hpp"

#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace ob {

namespace {

constexpr double g_earth = 9.81;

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

}  // namespace

TimeStepReport drop_weight_time_step(const DropWeightSetup& setup, const Specimen& sp, const MaterialTable& mt,
                                     const GuidedCylinder& hammer, double speed) {
    TimeStepReport r;
    r.safety_factor = setup.time.safety_factor;
    const ParticleStore& p = sp.particles;
    // The smallest particle of each material governs the Rayleigh and Hertz criteria.
    double t_r = std::numeric_limits<double>::infinity();
    double t_c = std::numeric_limits<double>::infinity();
    const double v = setup.time.max_impact_speed > 0.0 ? setup.time.max_impact_speed : speed;
    for (std::size_t k = 0; k < p.size(); ++k) {
        const Material& m = mt.material(p.material[k]);
        const double rho = p.mass[k] / (4.0 / 3.0 * pi * std::pow(p.radius[k], 3));
        t_r = std::min(t_r, rayleigh_time_step(p.radius[k], rho, m.shear_modulus(), m.poisson_ratio));
        const PairCoefficients& ch = mt.pair(p.material[k], hammer.material);
        const double m_star = p.mass[k] * hammer.mass / (p.mass[k] + hammer.mass);
        t_c = std::min(t_c, hertz_contact_duration(m_star, p.radius[k], ch.effective_youngs, v));
        const PairCoefficients& cp = mt.pair(p.material[k], p.material[k]);
        t_c = std::min(t_c, hertz_contact_duration(0.5 * p.mass[k], 0.5 * p.radius[k], cp.effective_youngs, v));
    }
    char d[160];
    std::snprintf(d, sizeof d, "%.3g x T_R, T_R = %.4g s (smallest particle)", setup.time.rayleigh_fraction, t_r);
    r.criteria.push_back({"rayleigh", setup.time.rayleigh_fraction * t_r, d});
    std::snprintf(d, sizeof d, "t_c / %.3g, t_c = %.4g s at %.4g m/s", setup.time.steps_per_contact, t_c, v);
    r.criteria.push_back({"hertz_contact", t_c / setup.time.steps_per_contact, d});
    add_bond_criteria(r, p, sp.bonds);
    finalise(r);
    return r;
}

namespace {

/// One replicate set up: its specimen on the anvil, the hammer at t = 0 and the run's set-up values.
struct ImpactSetup {
    Specimen specimen;
    GuidedCylinder hammer;
    DropWeightRun run;
};

ImpactSetup set_up_impact(const DropWeightSetup& setup, const DropWeightSpec& spec, const DropWeightTest& test,
                          int rep, const MaterialTable& mt) {
    ImpactSetup out;
    Specimen& sp = out.specimen;
    if (setup.prebuilt) {
        sp = *setup.prebuilt;
        if (rep > 0) {
            Rng rng(static_cast<std::uint64_t>(rep) ^ 0x5DEECE66Dull);
            // One draw per statement: the order of arguments' evaluation differs between compilers.
            const double qz = rng.normal(), qy = rng.normal(), qx = rng.normal(), qw = rng.normal();
            Quat q(qw, qx, qy, qz);
            q.normalize();
            sp.rotation = q;
            for (auto& x : sp.particles.position) x = q * x;
        }
    } else {
        SpecimenSpec ss = setup.specimen;
        ss.seed = setup.specimen.seed + static_cast<std::uint64_t>(rep);
        sp = build_specimen(ss, setup.types, mt, setup.bond_rules, setup.threads);
        if (!sp.packing.converged)
            throw NumericalError("the specimen packing did not relax within specimen.packing.max_sweeps (" +
                                 std::to_string(sp.packing.sweeps) +
                                 " sweeps); lower the fill fraction or raise the limit");
    }
    place_on_anvil(sp.particles);

    DropWeightRun& run = out.run;
    for (double m : sp.particles.mass) run.specimen_mass += m;
    run.drop_height = test.specific_energy ? *test.specific_energy * run.specimen_mass / (test.hammer_mass * g_earth)
                                           : *test.drop_height;
    run.impact_speed = std::sqrt(2.0 * g_earth * run.drop_height);
    run.energy.input = test.hammer_mass * g_earth * run.drop_height;
    run.specific_energy = run.energy.input / run.specimen_mass;

    const Material& lead = mt.material(spec.hammer_material);
    GuidedCylinder& hammer = out.hammer;
    hammer.radius = 0.5 * spec.hammer_diameter;
    hammer.mass = test.hammer_mass;
    hammer.height = lead.density > 0.0 ? test.hammer_mass / (lead.density * pi * hammer.radius * hammer.radius)
                                       : spec.hammer_diameter;
    hammer.axis = Vec3::UnitZ();
    hammer.base_centre = Vec3(0.0, 0.0, top_of(sp.particles) + spec.start_gap);
    hammer.velocity = -run.impact_speed;
    hammer.material = spec.hammer_material;

    const TimeStepReport report = drop_weight_time_step(setup, sp, mt, hammer, run.impact_speed);
    run.dt = choose_time_step(setup.requested_dt, setup.force_dt, report);
    run.bonds_formed = sp.bonds.size();
    return out;
}

/// The impact's Simulation: the specimen's particles and bonds, the anvil and the hammer at t = 0.
Simulation make_impact_simulation(const DropWeightSetup& setup, const DropWeightSpec& spec, const MaterialTable& mt,
                                  double dt, const GuidedCylinder& hammer, ParticleStore particles, BondStore bonds) {
    SimulationSettings s;
    s.dt = dt;
    s.gravity = Vec3(0.0, 0.0, -g_earth);
    s.contact = setup.contact;
    s.threads = setup.threads;
    s.bonded_contact = setup.bonded_contact;
    s.max_overlap_ratio = setup.max_overlap_ratio;
    s.neighbor.skin = setup.neighbor_skin;
    s.domain_lo = Vec3(-1.0, -1.0, -0.01);
    s.domain_hi = Vec3(1.0, 1.0, hammer.base_centre.z() + hammer.height + 1.0);
    Simulation sim(std::move(particles), mt, s);
    sim.set_bonds(std::move(bonds));
    sim.add_wall(PlaneWall{.name = "anvil", .normal = Vec3::UnitZ(), .material = spec.anvil_material});
    sim.set_hammer(hammer);
    return sim;
}

}  // namespace

void analyse_drop_weight_run(DropWeightRun& run, const DropWeightSpec& spec) {
    const BreakCounts bc = count_breaks(run.bonds, run.particles);
    run.bonds_broken = bc.total;
    run.broken_tension = bc.tension;
    run.broken_shear = bc.shear;
    run.broken_by_pair = bc.by_pair;
    run.fragments = find_fragments(run.particles, run.bonds);
    run.fragment_sizes = fragment_sizes(run.particles, run.fragments, spec.size_measure);
}

DropWeightResult run_drop_weight(const DropWeightSetup& setup, const DropWeightSpec& spec, std::size_t ti,
                                 const MaterialTable& mt, const FrameWriter& frame, const Progress& progress,
                                 const StepHook& hook, DropWeightResume resume) {
    DropWeightResult result;
    result.test = spec.tests.at(ti);
    const DropWeightTest& test = result.test;
    if (resume.finished.size() > static_cast<std::size_t>(spec.replicates))
        throw std::invalid_argument("run_drop_weight: more finished replicates than the test has");
    result.runs = std::move(resume.finished);
    for (int rep = static_cast<int>(result.runs.size()); rep < spec.replicates; ++rep) {
        const auto t0 = std::chrono::steady_clock::now();
        DropWeightPoint point;
        point.test = ti;
        point.replicate = rep;
        point.finished = &result.runs;

        DropWeightRun run;
        GuidedCylinder hammer_start;
        DropWeightLoopState loop;
        std::optional<Simulation> sim_storage;
        if (resume.current && rep == static_cast<int>(result.runs.size())) {
            DropWeightImpactState& cur = *resume.current;
            run = std::move(cur.run);
            hammer_start = cur.hammer_start;
            loop = cur.loop;
            sim_storage.emplace(make_impact_simulation(setup, spec, mt, run.dt, hammer_start, ParticleStore{}, BondStore{}));
            sim_storage->import_state(std::move(cur.simulation));
            resume.current.reset();
        } else {
            if (hook) hook(point);  // before the (possibly long) specimen build: a stop between replicates
            ImpactSetup is = set_up_impact(setup, spec, test, rep, mt);
            run = std::move(is.run);
            hammer_start = is.hammer;
            sim_storage.emplace(make_impact_simulation(setup, spec, mt, run.dt, hammer_start,
                                                       std::move(is.specimen.particles), std::move(is.specimen.bonds)));
            sim_storage->refresh_forces();
            loop.e0 = sim_storage->energy();
            const GuidedCylinder& h = hammer_start;
            loop.hammer_e0 = 0.5 * h.mass * h.velocity * h.velocity + h.mass * g_earth * h.base_centre.z();
            if (spec.frame_interval > 0.0) {
                if (frame) run.frames.emplace_back(sim_storage->time(), frame(ti, rep, sim_storage->time(), *sim_storage));
                loop.next_frame = spec.frame_interval;
            }
            run.end_reason = "max_time";
        }
        Simulation& sim = *sim_storage;
        const double wall_before = run.wall_seconds;
        auto write_frame = [&] {
            if (frame) run.frames.emplace_back(sim.time(), frame(ti, rep, sim.time(), sim));
        };
        point.simulation = &sim;
        point.run = &run;
        point.hammer_start = &hammer_start;
        point.loop = &loop;
        while (sim.time() < spec.max_time) {
            sim.step();
            if (sim.bonds().breaks.size() != loop.breaks) {
                loop.breaks = sim.bonds().breaks.size();
                loop.last_break = sim.time();
            }
            if (sim.hammer_axial_force() > 0.0) loop.touched = true;
            if (spec.frame_interval > 0.0 && sim.time() >= loop.next_frame) {
                write_frame();
                loop.next_frame += spec.frame_interval;
            }
            if (progress && sim.step_count() % 2000 == 0) progress(sim.time(), sim.step_count(), loop.breaks);
            const double vh = sim.hammer()->velocity;
            if (loop.touched && vh >= -0.01 * run.impact_speed && sim.time() - loop.last_break >= spec.quiet_time) {
                run.end_reason = vh > 0.01 * run.impact_speed ? "hammer rebounding, breakage stopped"
                                                              : "hammer at rest, breakage stopped";
                break;
            }
            if (hook) {
                point.wall_seconds =
                    wall_before + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
                hook(point);
            }
        }
        if (spec.frame_interval > 0.0 && (run.frames.empty() || run.frames.back().first < sim.time())) write_frame();
        run.steps = sim.step_count();
        run.simulated_time = sim.time();

        const EnergyLedger e1 = sim.energy();
        const GuidedCylinder& h1 = *sim.hammer();
        const double hammer_e1 = 0.5 * h1.mass * h1.velocity * h1.velocity + h1.mass * g_earth * h1.base_centre.z();
        run.energy.delivered = loop.hammer_e0 - hammer_e1;
        run.energy.bond_released = e1.bond_energy_released;
        run.energy.contact_dissipated = e1.dissipated_contact;
        run.energy.bond_dissipated = e1.dissipated_bond;
        run.energy.kinetic_left = e1.kinetic_translational + e1.kinetic_rotational;
        run.energy.elastic_left = e1.contact_elastic + e1.bond_elastic;
        run.energy.closure = (e1.balance() - loop.e0.balance()) / run.energy.input;

        run.particles = sim.particles();
        run.bonds = sim.bonds();
        analyse_drop_weight_run(run, spec);
        run.wall_seconds = wall_before + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        result.runs.push_back(std::move(run));
    }
    std::vector<SizedMass> pooled;
    for (const DropWeightRun& run : result.runs) {
        std::vector<SizedMass> mine;
        for (std::size_t f = 0; f < run.fragments.fragments.size(); ++f)
            mine.push_back({run.fragment_sizes[f], run.fragments.fragments[f].mass});
        result.per_replicate.push_back(sieve_fragments(mine, spec.sieves));
        pooled.insert(pooled.end(), mine.begin(), mine.end());
    }
    result.pooled = sieve_fragments(pooled, spec.sieves);
    result.t = t_family(result.pooled, spec.original_size);
    return result;
}

}  // namespace ob
