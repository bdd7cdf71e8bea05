#include "cli/command_drop_weight.hpp"

#include "analysis/score.hpp"
#include "io/atomic_file.hpp"
#include "io/case_config.hpp"
#include "io/psd_csv.hpp"
#include "io/specimen_io.hpp"
#include "io/vtk.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <filesystem>
#include <sstream>
#include <ostream>

namespace ob {

namespace {

std::string fragments_csv(const DropWeightRun& run) {
    std::string out = "fragment,particles,mass_kg,size_m,sieve_size_m,equivalent_volume_diameter_m,feret_max_m,"
                      "centroid_x_m,centroid_y_m,centroid_z_m\n";
    const auto& frs = run.fragments.fragments;
    const std::vector<double> sieve = fragment_sizes(run.particles, run.fragments, SizeMeasure::sieve);
    const std::vector<double> eqv = fragment_sizes(run.particles, run.fragments, SizeMeasure::equivalent_volume);
    const std::vector<double> feret = fragment_sizes(run.particles, run.fragments, SizeMeasure::feret_max);
    for (std::size_t f = 0; f < frs.size(); ++f)
        out += fmt::format("{},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}\n", f, frs[f].particle_count,
                           frs[f].mass, run.fragment_sizes[f], sieve[f], eqv[f], feret[f], frs[f].centroid.x(),
                           frs[f].centroid.y(), frs[f].centroid.z());
    return out;
}

nlohmann::json psd_json(const Psd& p) {
    nlohmann::json j;
    std::vector<double> mm;
    for (double a : p.aperture) mm.push_back(a * 1e3);
    j["sieve_mm"] = mm;
    j["retained_pct"] = p.retained_pct;  // sieves, then the pan
    j["passing_pct"] = p.passing_pct;
    j["total_mass_kg"] = p.total_mass;
    j["largest_fragment_mm"] = p.largest_size * 1e3;
    j["fragments"] = p.fragment_count;
    return j;
}

nlohmann::json opt(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); }

}  // namespace

int run_drop_weight_case(const CaseSpec& spec, const std::string& case_file, const std::string& out_dir, int threads,
                         std::ostream& out, std::ostream& err) {
    const MaterialTable mt(spec.materials, spec.material_pairs, spec.normal_damping);
    DropWeightSetup setup = drop_weight_setup(spec, threads);
    if (!spec.specimen_dir.empty()) {
        LoadedSpecimen loaded = read_specimen(spec.specimen_dir, [&](const std::string& name) { return mt.find(name); });
        Specimen s;
        s.particles = std::move(loaded.particles);
        s.bonds = std::move(loaded.bonds);
        setup.prebuilt = std::move(s);
    }
    const std::filesystem::path dir =
        out_dir.empty() ? std::filesystem::path("out") / std::filesystem::path(case_file).stem() : std::filesystem::path(out_dir);
    ensure_directory(dir);
    const bool tty = ::isatty(STDERR_FILENO) != 0;
    {
        std::ostringstream resolved;
        resolved << resolved_case_table(spec, TimeStepReport{}, spec.time.dt.value_or(0.0)) << "\n";
        write_file_atomic(dir / "config.resolved.toml", resolved.str());
    }

    std::optional<PsdTable> measured;
    if (!spec.measured_psd_csv.empty()) measured = read_psd_csv(spec.measured_psd_csv);

    nlohmann::json summary;
    summary["scenario"] = "drop_weight";
    summary["case_file"] = case_file;
    summary["threads"] = threads;
    PsdTable simulated;
    simulated.source = (dir / "psd.csv").string();
    simulated.aperture = spec.drop_weight.sieves;
    std::vector<PsdAtEnergy> psds;
    std::vector<DropWeightResult> results;
    for (std::size_t ti = 0; ti < spec.drop_weight.tests.size(); ++ti) {
        const DropWeightTest& test = spec.drop_weight.tests[ti];
        const std::filesystem::path tdir = dir / ("E" + test.label);
        ensure_directory(tdir / "frames");
        int frame_counter = 0;
        FrameWriter frame = [&](std::size_t, int rep, double, const Simulation& sim) {
            const std::string name = fmt::format("frames/r{}_{:05d}.vtu", rep, frame_counter++);
            write_file_atomic(tdir / name,
                              particles_vtu(sim.particles(), &sim.bonds(), {}, &sim.bond_tensile_stress(), &sim.bond_shear_stress()));
            return name;
        };
        Progress progress = [&](double t, std::uint64_t steps, std::size_t broken) {
            if (tty) err << fmt::format("\r  E = {}: t = {:.3f} ms, {} steps, {} bonds broken   ", test.label, t * 1e3, steps, broken) << std::flush;
        };
        DropWeightResult res = run_drop_weight(setup, spec.drop_weight, ti, mt, frame, progress);
        if (tty) err << "\r" << std::string(70, ' ') << "\r";

        nlohmann::json tj;
        tj["label"] = test.label;
        tj["hammer_mass_kg"] = test.hammer_mass;
        tj["psd"] = psd_json(res.pooled);
        tj["t10"] = opt(res.t.t10);
        tj["t_family"] = {{"t2", opt(res.t.t2)}, {"t4", opt(res.t.t4)}, {"t10", opt(res.t.t10)},
                          {"t25", opt(res.t.t25)}, {"t50", opt(res.t.t50)}, {"t75", opt(res.t.t75)}};
        tj["original_size_mm"] = spec.drop_weight.original_size * 1e3;
        tj["largest_fragment_mm"] = res.pooled.largest_size * 1e3;
        nlohmann::json runs = nlohmann::json::array();
        std::vector<std::pair<double, std::string>> pvd;
        double mean_ecs = 0.0;
        for (std::size_t r = 0; r < res.runs.size(); ++r) {
            const DropWeightRun& run = res.runs[r];
            mean_ecs += run.specific_energy / static_cast<double>(res.runs.size());
            nlohmann::json bp = nlohmann::json::object();
            for (const auto& [k, c] : run.broken_by_pair)
                bp[spec.types[k.first].name + "-" + spec.types[k.second].name] = {{"tension", c.first}, {"shear", c.second}};
            runs.push_back({{"replicate", r},
                            {"specimen_mass_kg", run.specimen_mass},
                            {"drop_height_m", run.drop_height},
                            {"impact_speed_m_s", run.impact_speed},
                            {"input_energy_j", run.energy.input},
                            {"specific_energy_kwh_t", run.specific_energy / 3600.0},
                            {"delivered_energy_j", run.energy.delivered},
                            {"energy_ledger",
                             {{"bond_strain_energy_released_j", run.energy.bond_released},
                              {"contact_dissipation_j", run.energy.contact_dissipated},
                              {"bond_damping_j", run.energy.bond_dissipated},
                              {"kinetic_left_j", run.energy.kinetic_left},
                              {"elastic_left_j", run.energy.elastic_left},
                              {"closure_fraction_of_input", run.energy.closure}}},
                            {"bonds_formed", run.bonds_formed},
                            {"bonds_broken", {{"total", run.bonds_broken}, {"tension", run.broken_tension}, {"shear", run.broken_shear}, {"by_pair", bp}}},
                            {"fragments", run.fragments.fragments.size()},
                            {"largest_fragment_mm", res.per_replicate[r].largest_size * 1e3},
                            {"dt_s", run.dt},
                            {"steps", run.steps},
                            {"simulated_time_s", run.simulated_time},
                            {"end_reason", run.end_reason},
                            {"wall_time_s", run.wall_seconds}});
            write_file_atomic(tdir / fmt::format("fragments_r{}.csv", r), fragments_csv(run));
            for (const auto& f : run.frames) pvd.push_back(f);
        }
        tj["replicates"] = runs;
        if (!pvd.empty()) write_file_atomic(tdir / "drop_weight.pvd", pvd_collection(pvd));
        const double energy = test.specific_energy.value_or(mean_ecs);
        psds.push_back({energy, res.pooled});
        PsdSeries series;
        series.energy = energy;
        series.label = test.label;
        series.retained_pct = res.pooled.retained_pct;
        simulated.series.push_back(series);
        summary["tests"].push_back(tj);
        results.push_back(std::move(res));
    }
    write_file_atomic(dir / "psd.csv", psd_csv(psds, {"orebreak simulated PSD, pooled replicates; " + case_file}));

    // Scores against the measured test, and the Table 6 style table.
    out << fmt::format("drop weight test {}: {} test(s), {} replicate(s) each\n", case_file, results.size(),
                       spec.drop_weight.replicates);
    if (measured) {
        const std::vector<EnergyScore> scores = score_psd(*measured, simulated);
        out << fmt::format("  {:<10}", "sieve mm");
        for (const auto& s : scores) out << fmt::format(" {:>10} {:>10}", "meas E" + s.label, "sim");
        out << "\n";
        for (std::size_t c = 0; c < scores.front().paper_classes.size(); ++c) {
            const double a = scores.front().paper_classes[c].aperture;
            out << fmt::format("  {:<10}", a > 0 ? fmt::format("{:.2f}", a * 1e3) : std::string("< 4.75"));
            for (const auto& s : scores)
                out << fmt::format(" {:>10.2f} {:>10.2f}", s.paper_classes[c].measured, s.paper_classes[c].simulated);
            out << "\n";
        }
        const double paper[3] = {1.96, 3.31, 1.66};
        for (std::size_t k = 0; k < scores.size(); ++k) {
            out << fmt::format("  score E = {} kWh/t: {:.2f} percentage points (8 classes)", scores[k].label, scores[k].paper_score);
            if (scores[k].all_classes_score) out << fmt::format(", {:.2f} over all {} classes", *scores[k].all_classes_score, scores[k].measured_classes);
            if (k < 3 && results.size() == 3) out << fmt::format("   [paper: {:.2f}]", paper[k]);
            out << "\n";
            summary["tests"][k]["score_paper_classes"] = scores[k].paper_score;
            summary["tests"][k]["score_all_classes"] = opt(scores[k].all_classes_score);
        }
    }
    for (std::size_t k = 0; k < results.size(); ++k) {
        const DropWeightRun& r0 = results[k].runs.front();
        out << fmt::format("  E{}: h = {:.1f} cm, v = {:.2f} m/s, {} / {} bonds broken, {} fragments, largest {:.1f} mm, "
                           "t10 = {}, ledger closure {:+.2f}% of input, {} steps in {:.1f} s ({})\n",
                           results[k].test.label, r0.drop_height * 100, r0.impact_speed, r0.bonds_broken, r0.bonds_formed,
                           r0.fragments.fragments.size(), results[k].pooled.largest_size * 1e3,
                           results[k].t.t10 ? fmt::format("{:.1f}%", *results[k].t.t10) : std::string("n/a"),
                           100 * r0.energy.closure, r0.steps, r0.wall_seconds, r0.end_reason);
    }
    write_file_atomic(dir / "summary.json", summary.dump(2) + "\n");
    out << "  outputs: " << dir.string() << "/{summary.json,psd.csv,E*/fragments_r*.csv,E*/drop_weight.pvd}\n";
    return 0;
}

}  // namespace ob
