#include "runner/platen_test_run.hpp"

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/case_config.hpp"
#include "io/config_names.hpp"
#include "io/platen_test_output.hpp"
#include "io/psd_plot.hpp"
#include "io/vtk.hpp"
#include "runner/run_case.hpp"
#include "scenario/specimen_build.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <ostream>
#include <sstream>

namespace ob {

namespace {

struct Prepared {
    MaterialTable materials;
    CheckedSpecimen built;
    BuiltSpecimen specimen;
    TimeStepReport report;
    double dt = 0.0;
};

Prepared prepare(const CaseSpec& spec, int threads) {
    const PlatenCase& pc = std::get<PlatenCase>(spec.scenario);
    Prepared p;
    p.materials = MaterialTable(spec.materials, spec.material_pairs, spec.normal_damping);
    p.built = build_checked_specimen(spec.file, pc.recipe.specimen, pc.recipe.types, p.materials,
                                     pc.recipe.bond_rules, threads);
    p.specimen.particles = p.built.specimen.particles;
    p.specimen.bonds = p.built.specimen.bonds;
    p.report = platen_test_time_step(p.specimen, p.materials, pc.platen_test, p.built.specimen.envelope,
                                     spec.time.criteria, spec.contact);
    p.dt = case_time_step(spec, p.report);
    return p;
}

}  // namespace

int check_platen_test_case(const CaseSpec& spec, const std::string& case_file, std::ostream& out) {
    const Prepared p = prepare(spec, 1);
    out << "# " << case_file << ": valid (" << scenario_name(scenario_of(spec)) << ": "
        << p.specimen.particles.size() << " particles, " << p.specimen.bonds.size() << " bonds)\n";
    out << resolved_case_table(spec, p.report, p.dt) << "\n\n";
    write_time_step_criteria(out, p.report, p.dt);
    return 0;
}

namespace {

/// Writes frames/f_NNNNN.vtu with each particle's broken bonds (the failure pattern's map) and lists the
/// frames in `frames` (time, name).
PlatenFrameWriter vtu_frame_writer(const std::filesystem::path& dir,
                                   std::vector<std::pair<double, std::string>>& frames) {
    return [&dir, &frames](int index, const Simulation& sim) {
        const std::string name = fmt::format("frames/f_{:05d}.vtu", index);
        const ParticleStore& pp = sim.particles();
        const BondStore& b = sim.bonds();
        VtkPointArray broken{"bonds_broken", std::vector<double>(pp.size(), 0.0)};
        for (std::size_t k = 0; k < b.size(); ++k)
            if (!b.intact[k]) {
                broken.values[pp.index_of(b.id_a[k])] += 1.0;
                broken.values[pp.index_of(b.id_b[k])] += 1.0;
            }
        write_file_atomic(dir / name, particles_vtu(pp, &b, {broken}, &sim.bond_tensile_stress(),
                                                    &sim.bond_shear_stress()));
        frames.emplace_back(sim.time(), name);
    };
}

/// curve.csv, curve_plot.gp and (with gnuplot) curve_plot.png.
void write_curve(const std::filesystem::path& dir, const PlatenTestResult& r, PlatenTest test,
                 const std::string& title, std::ostream& err) {
    write_file_atomic(dir / "curve.csv", platen_curve_csv(r));
    write_file_atomic(dir / "curve_plot.gp", platen_curve_plot_script(r, test, title, "curve_plot.png"));
    if (const std::string why = run_gnuplot((dir / "curve_plot.gp").string(), "curve_plot.png"); !why.empty())
        err << "note: no curve_plot.png: " << why << "\n";
}

/// The console lines after the run's first: the strength and moduli, the broken bonds, the speed and
/// rate checks, the outputs.
void print_platen_result(std::ostream& out, const PlatenTestResult& r,
                         const std::optional<PlatenTestResult>& half, bool ucs,
                         const std::filesystem::path& dir, bool has_frames) {
    if (!r.reached_stop)
        out << fmt::format(
            "  no {}: the specimen had not failed at the end ({}); the largest stress, {:.4g} MPa at strain "
            "{:.4g}, is a lower bound, not a strength: raise {}.{}\n",
            ucs ? "UCS, E or nu" : "BTS", r.end_reason, r.peak_stress * 1e-6, r.strain_at_peak,
            ucs ? "uniaxial_compression" : "brazilian",
            r.end_reason == "max_time" ? "max_time_s" : "max_strain");
    else if (ucs)
        out << fmt::format(
            "  UCS {:.4g} MPa at strain {:.4g}; E {:.4g} GPa (secant at 50 %, platens), {:.4g} GPa "
            "(middle third); nu {:.3f}\n",
            r.peak_stress * 1e-6, r.strain_at_peak, r.youngs_modulus * 1e-9, r.youngs_modulus_mid * 1e-9,
            r.poisson_ratio);
    else
        out << fmt::format("  BTS {:.4g} MPa (peak load {:.4g} kN at {:.4g} mm travel)\n",
                           r.peak_stress * 1e-6, r.peak_force * 1e-3,
                           r.strain_at_peak * r.geometry.gap * 1e3);
    out << fmt::format("  bonds broken: {} tension, {} shear of {}; end: {}\n", r.broken_tension,
                       r.broken_shear, r.bonds, r.end_reason);
    if (ucs && r.wave_speed > 0.0)
        out << fmt::format("  platen speed {:.4g} m/s = {:.3g} x the wave speed sqrt(E / rho) = {:.4g} m/s\n",
                           r.platen_speed, r.speed_ratio, r.wave_speed);
    if (half)
        out << fmt::format("  rate check: at half the strain rate the peak is {:.4g} MPa ({:+.2f} %)\n",
                           half->peak_stress * 1e-6,
                           100.0 * (half->peak_stress - r.peak_stress) / r.peak_stress);
    out << "  outputs: " << dir.string() << "/{summary.json,curve.csv,curve_plot.gp,config.resolved.toml"
        << (has_frames ? ",frames.pvd" : "") << "}\n";
}

}  // namespace

int run_platen_test_case(const CaseSpec& spec, const std::string& case_file, const std::string& out_dir,
                         int threads, std::ostream& out, std::ostream& err) {
    const PlatenCase& pc = std::get<PlatenCase>(spec.scenario);
    const auto t0 = std::chrono::steady_clock::now();
    Prepared p = prepare(spec, threads);
    const std::filesystem::path dir(out_dir);
    ensure_directory(dir);
    std::ostringstream resolved;
    resolved << resolved_case_table(spec, p.report, p.dt) << "\n";
    write_file_atomic(dir / "config.resolved.toml", resolved.str());

    const PlatenTestSetup setup = platen_test_setup(spec, p.dt, threads);
    const Envelope envelope = p.built.specimen.envelope;
    std::vector<std::pair<double, std::string>> frames;
    if (pc.platen_test.frame_interval_strain > 0.0) ensure_directory(dir / "frames");
    const PlatenFrameWriter frame = vtu_frame_writer(dir, frames);
    std::optional<BuiltSpecimen> copy;
    if (pc.platen_test.rate_check) copy = p.specimen;
    const PlatenTestResult r = run_platen_test(std::move(p.specimen), p.materials, envelope, setup, frame);
    if (!frames.empty()) write_file_atomic(dir / "frames.pvd", pvd_collection(frames));
    std::optional<PlatenTestResult> half;
    if (copy) {
        PlatenTestSetup slow = setup;
        slow.test.strain_rate *= 0.5;
        half = run_platen_test(std::move(*copy), p.materials, envelope, slow);
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    const std::string scenario(scenario_name(scenario_of(spec)));
    write_curve(dir, r, pc.platen_test.test,
                fmt::format("{}: {}", scenario, std::filesystem::path(case_file).filename().string()), err);

    // summary.json last: it is the run's result, written only once everything else is.
    nlohmann::json j = platen_test_json(r, pc.platen_test.test, half);
    j["case_file"] = case_file;
    j["scenario"] = scenario;
    j["threads"] = threads;
    j["particles"] = p.built.specimen.particles.size();
    j["specimen_seed"] = pc.recipe.specimen.seed;
    j["wall_time_s"] = wall;
    write_file_atomic(dir / "summary.json", j.dump(2) + "\n");

    out << fmt::format("{} {}: {} particles, {} bonds, dt = {:.4g} s ({}), {} steps, {:.1f} s wall\n",
                       scenario, case_file, j["particles"].get<std::size_t>(), r.bonds, p.dt,
                       p.report.governing, r.steps, wall);
    print_platen_result(out, r, half, pc.platen_test.test == PlatenTest::uniaxial_compression, dir,
                        !frames.empty());
    return 0;
}

}  // namespace ob
