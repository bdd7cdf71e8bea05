#include "runner/wall_press_run.hpp"

#include "runner/run_case.hpp"
#include "runner/timing_report.hpp"
#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/case_config.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <ostream>
#include <sstream>

namespace ob {

namespace {

struct Prepared {
    BuiltSpecimen specimen;
    MaterialTable materials;
    TimeStepReport report;
    double dt = 0.0;
};

Prepared prepare(const CaseSpec& spec) {
    const WallPressCase& wp = std::get<WallPressCase>(spec.scenario);
    Prepared p;
    p.materials = MaterialTable(spec.materials, spec.material_pairs, spec.normal_damping);
    try {
        p.specimen = build_imported_specimen(wp.import.specimen, spec.materials);
    } catch (const MissingBondRule& e) {
        throw InputError(spec.file, 0, "bonds", e.what());
    }
    p.report = wall_press_time_step(p.specimen, p.materials, wp.wall_press.wall_material,
                                    wp.wall_press.top_speed, spec.time.criteria, spec.contact);
    p.dt = case_time_step(spec, p.report);
    return p;
}

}  // namespace

int check_wall_press_case(const CaseSpec& spec, const std::string& case_file, std::ostream& out) {
    const Prepared p = prepare(spec);
    out << "# " << case_file << ": valid (wall_press: " << p.specimen.particles.size() << " spheres, "
        << p.specimen.bonds.size() << " bonds)\n";
    out << resolved_case_table(spec, p.report, p.dt) << "\n\n";
    write_time_step_criteria(out, p.report, p.dt);
    return 0;
}

int run_wall_press_case(const CaseSpec& spec, const std::string& case_file, const std::string& out_dir,
                        int threads, std::ostream& out) {
    const WallPressCase& wp = std::get<WallPressCase>(spec.scenario);
    Prepared p = prepare(spec);
    const std::filesystem::path dir =
        out_dir.empty() ? std::filesystem::path("out") / std::filesystem::path(case_file).stem()
                        : std::filesystem::path(out_dir);
    ensure_directory(dir);
    std::ostringstream resolved;
    resolved << resolved_case_table(spec, p.report, p.dt) << "\n";
    write_file_atomic(dir / "config.resolved.toml", resolved.str());

    const WallPressSetup setup = wall_press_setup(spec, p.dt, threads);
    const double top_start = wall_press_top(wp.wall_press, p.specimen.particles);
    const std::size_t bonds = p.specimen.bonds.size();
    std::unique_ptr<Simulation> sim = make_wall_press(std::move(p.specimen), std::move(p.materials), setup);

    // As the peers time it: set-up and a first step untimed, then the step loop alone.
    sim->step();
    sim->reset_timing();
    const auto t0 = std::chrono::steady_clock::now();
    sim->run_steps(wp.wall_press.steps);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    const WallPressSummary s = summarise_wall_press(*sim, top_start);
    const double rate = static_cast<double>(s.particles) * static_cast<double>(wp.wall_press.steps) / seconds;
    const std::string physics = bonds > 0 ? "parallel-bond+hertz-mindlin" : "hertz-mindlin";

    nlohmann::json j;
    j["case_file"] = case_file;
    j["scenario"] = "wall_press";
    j["physics"] = physics;
    j["threads"] = threads;
    j["particles"] = s.particles;
    j["timed_steps"] = wp.wall_press.steps;
    j["steps_total"] = sim->step_count();
    j["dt_s"] = p.dt;
    j["loop_seconds"] = seconds;
    j["particle_steps_per_s"] = rate;
    j["bonds_initial"] = s.bonds;
    j["bonds_intact_end"] = s.bonds_intact;
    j["bonds_broken_tension"] = s.bonds_broken_tension;
    j["bonds_broken_shear"] = s.bonds_broken_shear;
    j["contacts_end"] = s.contacts;
    j["state_hash"] = fmt::format("{:016x}", s.state_hash);
    j["neighbor_list_builds"] = sim->neighbors().builds();
    j["top_travel_m"] = s.top_travel;
    j["top_wall_force_n"] = s.top_force;
    j["bottom_wall_force_n"] = s.bottom_force;
    const EnergyLedger& e = s.energy;
    j["energy_j"] = {{"kinetic_translational", e.kinetic_translational},
                     {"kinetic_rotational", e.kinetic_rotational},
                     {"gravitational", e.gravitational},
                     {"contact_elastic", e.contact_elastic},
                     {"bond_elastic", e.bond_elastic},
                     {"dissipated_contact", e.dissipated_contact},
                     {"dissipated_bond", e.dissipated_bond},
                     {"bond_energy_released", e.bond_energy_released},
                     {"boundary_work", e.boundary_work},
                     {"balance", e.balance()}};
    j["timing"] = timing_json(sim->timing());
    write_file_atomic(dir / "summary.json", j.dump(2) + "\n");

    out << fmt::format("RESULT orebreak {} {} {} {} {:.3f} {:.4g}\n", physics, threads, s.particles,
                       wp.wall_press.steps, seconds, rate);
    out << timing_table(sim->timing());
    return 0;
}

}  // namespace ob
