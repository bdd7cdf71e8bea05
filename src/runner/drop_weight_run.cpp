#include "runner/drop_weight_run.hpp"

#include "analysis/fragments.hpp"
#include "analysis/replicate_stats.hpp"
#include "analysis/score.hpp"
#include "analysis/score_band.hpp"
#include "io/atomic_file.hpp"
#include "io/case_config.hpp"
#include "io/drop_weight_summary.hpp"
#include "io/psd_csv.hpp"
#include "io/psd_plot.hpp"
#include "io/specimen_io.hpp"
#include "io/vtk.hpp"
#include "runner/drop_weight_checkpoints.hpp"
#include "runner/drop_weight_report.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <ostream>
#include <sstream>

namespace ob {

namespace {

std::string fragments_csv(const DropWeightRun& run) {
    // A lump that can crush adds crushed_diameter_m: a one-particle fragment that is a crushed grain's
    // remnant or dust has its grain's diameter at its first crush there (the sieves take its mass as that
    // grain's fines), every other fragment 0.
    std::string out =
        "fragment,particles,mass_kg,size_m,sieve_size_m,equivalent_volume_diameter_m,feret_max_m,"
        "centroid_x_m,centroid_y_m,centroid_z_m";
    if (run.crushable) out += ",crushed_diameter_m";
    out += '\n';
    std::map<ParticleId, double> first_crush;
    for (const CrushEvent& c : run.crushes) first_crush.emplace(c.id, c.diameter);
    const auto& frs = run.fragments.fragments;
    const std::vector<double> sieve = fragment_sizes(run.particles, run.fragments, SizeMeasure::sieve);
    const std::vector<double> eqv =
        fragment_sizes(run.particles, run.fragments, SizeMeasure::equivalent_volume);
    const std::vector<double> feret = fragment_sizes(run.particles, run.fragments, SizeMeasure::feret_max);
    for (std::size_t f = 0; f < frs.size(); ++f) {
        out += fmt::format("{},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}", f,
                           frs[f].particle_count, frs[f].mass, run.fragment_sizes[f], sieve[f], eqv[f],
                           feret[f], frs[f].centroid.x(), frs[f].centroid.y(), frs[f].centroid.z());
        if (run.crushable) {
            const auto c =
                frs[f].particle_count == 1 ? first_crush.find(frs[f].particles.front()) : first_crush.end();
            out += fmt::format(",{:.9g}", c == first_crush.end() ? 0.0 : c->second);
        }
        out += '\n';
    }
    return out;
}

/// The hammer's time series of one lump.
std::string hammer_csv(const DropWeightRun& run) {
    std::string out = "time_s,face_height_mm,velocity_m_s,force_n,bonds_broken,dt_s\n";
    for (const HammerSample& h : run.series)
        out += fmt::format("{:.9g},{:.9g},{:.9g},{:.9g},{},{:.6g}\n", h.time, h.height * 1e3, h.velocity,
                           h.force, h.bonds_broken, h.dt);
    return out;
}

/// The ParaView file of the hammer beside a frame's particle file ("frames/r0_00003.vtu" ->
/// "frames/r0_00003_hammer.vtu").
std::string hammer_frame_name(const std::string& particles) {
    return particles.substr(0, particles.size() - 4) + "_hammer.vtu";
}

std::string read_text_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

/// Writes a frame of one lump: the particles with their fragment id (the fragment's smallest particle id)
/// and size as of the frame, their bonds and stresses, and the hammer beside them. Called from the lumps'
/// threads: everything it touches is the lump's own (its files, its state).
FrameWriter frame_writer(const std::filesystem::path& tdir) {
    return [tdir](std::size_t, int rep, std::size_t index, double, const Simulation& sim) {
        const std::string name = fmt::format("frames/r{}_{:05d}.vtu", rep, index);
        const ParticleStore& p = sim.particles();
        const FragmentSet fs = find_fragments(p, sim.bonds());
        VtkPointArray frag{"fragment", std::vector<double>(p.size())};
        VtkPointArray frag_size{"fragment_particles", std::vector<double>(p.size())};
        for (std::size_t k = 0; k < p.size(); ++k) {
            const Fragment& f = fs.fragments[fs.fragment_of[p.id[k]]];
            frag.values[k] = static_cast<double>(f.particles.front());
            frag_size.values[k] = static_cast<double>(f.particle_count);
        }
        write_file_atomic(tdir / name, particles_vtu(p, &sim.bonds(), {frag, frag_size},
                                                     &sim.bond_tensile_stress(), &sim.bond_shear_stress()));
        if (sim.hammer()) write_file_atomic(tdir / hammer_frame_name(name), cylinder_vtu(*sim.hammer()));
        return name;
    };
}

/// Progress of one test's lumps: passed on to the control's observer and, on a terminal, redrawn on one
/// line: lumps done of all, and each running lump's simulated time and the wall time it has left,
/// estimated from the simulated time the lumps this process finished took (max_time_s before the first).
class ProgressLine {
public:
    ProgressLine(const CaseSpec& spec, std::size_t test, std::size_t resumed,
                 const DropWeightRunControl& control, bool tty, std::ostream& err)
        : m_spec(std::get<DropWeightCase>(spec.scenario).drop_weight), m_test(test), m_resumed(resumed),
          m_done(resumed), m_control(control), m_tty(tty), m_err(err) {}

    void update(const LumpProgress& lp) {
        if (lp.finished) {
            m_running.erase(lp.replicate);
            ++m_done;
            m_finished_simulated += lp.time;
        } else {
            m_running[lp.replicate] = lp;
        }
        if (m_control.observer) m_control.observer(m_test, lp);
        if (m_tty) draw();
    }

    /// Blanks the line (the test is done).
    void clear() const {
        if (m_tty) m_err << "\r" << std::string(110, ' ') << "\r";
    }

private:
    void draw() const {
        const double typical = m_done > m_resumed
                                   ? m_finished_simulated / static_cast<double>(m_done - m_resumed)
                                   : m_spec.max_time;
        std::string line = fmt::format("\r  E = {}: {} / {} lumps done", m_spec.tests[m_test].label, m_done,
                                       static_cast<std::size_t>(m_spec.replicates));
        for (const auto& [rep, r] : m_running) {
            const double left =
                r.time > 0.0 ? r.wall_seconds * std::max(0.0, typical - r.time) / r.time : 0.0;
            line += fmt::format("; lump {} at {:.2f} ms, ~{:.0f} s left", rep, r.time * 1e3, left);
        }
        m_err << line << "   " << std::flush;
    }

    const DropWeightSpec& m_spec;
    std::size_t m_test;
    std::size_t m_resumed;  ///< lumps finished before this process (read back from a checkpoint)
    std::size_t m_done;
    double m_finished_simulated = 0.0;
    std::map<int, LumpProgress> m_running;
    const DropWeightRunControl& m_control;
    bool m_tty;
    std::ostream& m_err;
};

/// A test's record files: per lump its hammer series and fragments, and one ParaView collection per
/// lump (their clocks all start at 0; drop_weight.pvd is the first one).
void write_test_files(const std::filesystem::path& tdir, const DropWeightResult& res) {
    for (std::size_t r = 0; r < res.runs.size(); ++r) {
        write_file_atomic(tdir / fmt::format("hammer_r{}.csv", r), hammer_csv(res.runs[r]));
        write_file_atomic(tdir / fmt::format("fragments_r{}.csv", r), fragments_csv(res.runs[r]));
    }
    std::map<int, std::vector<PvdEntry>> pvd;  // per replicate
    for (std::size_t r = 0; r < res.runs.size(); ++r)
        for (const auto& [t, name] : res.runs[r].frames) {
            pvd[static_cast<int>(r)].push_back({t, 0, name});
            pvd[static_cast<int>(r)].push_back({t, 1, hammer_frame_name(name)});
        }
    for (const auto& [rep, entries] : pvd) {
        write_file_atomic(tdir / fmt::format("drop_weight_r{}.pvd", rep), pvd_collection(entries));
        if (rep == 0) write_file_atomic(tdir / "drop_weight.pvd", pvd_collection(entries));
    }
}

/// The test's specific energy (J/kg): as the case gives it, or the mean over its lumps when it gives a
/// drop height.
double test_energy(const DropWeightResult& res) {
    double mean = 0.0;
    for (const DropWeightRun& run : res.runs)
        mean += run.specific_energy / static_cast<double>(res.runs.size());
    return res.test.specific_energy.value_or(mean);
}

/// The pooled PSD of every test as a table (psd.csv's, for the plot and the scores).
PsdTable simulated_table(const std::filesystem::path& dir, const CaseSpec& spec,
                         const std::vector<DropWeightResult>& results) {
    PsdTable simulated;
    simulated.source = (dir / "psd.csv").string();
    simulated.aperture = std::get<DropWeightCase>(spec.scenario).drop_weight.sieves;
    for (const DropWeightResult& res : results) {
        PsdSeries series;
        series.energy = test_energy(res);
        series.label = res.test.label;
        series.retained_pct = res.pooled.retained_pct;
        simulated.series.push_back(series);
    }
    return simulated;
}

bool same_energy(double measured, double simulated) {
    return std::abs(measured - simulated) <= 1e-6 * measured;
}

/// `name`.gp (the gnuplot script `script`) and the picture it draws, `name`.png; a missing gnuplot is a
/// note on `err`, not an error.
void write_plot(const std::filesystem::path& dir, const std::string& name, const std::string& script,
                std::ostream& err) {
    write_file_atomic(dir / (name + ".gp"), script);
    if (const std::string why = run_gnuplot((dir / (name + ".gp")).string(), name + ".png"); !why.empty())
        err << "note: no " << name << ".png: " << why << "\n";
}

/// psd.csv and the plot: simulated (lines; with more than one lump and drop_weight.bootstrap_samples > 0,
/// the 90 % band of resampled tests of drop_weight.lumps_per_test lumps, seeded as the score's band)
/// against measured (points) at the simulated energies.
void write_psd_outputs(const std::filesystem::path& dir, const CaseSpec& spec, const std::string& case_file,
                       const std::vector<DropWeightResult>& results, const PsdTable& simulated,
                       const std::optional<PsdTable>& measured, std::ostream& err) {
    const DropWeightCase& dw = std::get<DropWeightCase>(spec.scenario);
    std::vector<PsdAtEnergy> psds;
    for (std::size_t k = 0; k < results.size(); ++k)
        psds.push_back({simulated.series[k].energy, results[k].pooled});
    write_file_atomic(dir / "psd.csv",
                      psd_csv(psds, {"orebreak simulated PSD, pooled replicates; " + case_file}));
    std::vector<PlotSeries> series = plot_series(simulated, false, "simulated");
    for (std::size_t k = 0; k < results.size() && k < series.size(); ++k) {
        if (results[k].per_replicate.size() < 2 || dw.drop_weight.bootstrap_samples <= 0) continue;
        const BootstrapSettings b{static_cast<std::size_t>(dw.drop_weight.bootstrap_samples),
                                  static_cast<std::size_t>(dw.drop_weight.lumps_per_test),
                                  dw.recipe.specimen.seed + k};
        const PassingBand band = passing_band(results[k].per_replicate, simulated.aperture.size(), b);
        series[k].band_low_pct = band.p05;
        series[k].band_high_pct = band.p95;
    }
    if (measured) {
        PsdTable m = *measured;
        std::vector<PsdSeries> keep;
        for (const PsdSeries& sm : m.series)
            for (const PsdSeries& ss : simulated.series)
                if (same_energy(sm.energy, ss.energy)) keep.push_back(sm);
        m.series = keep;
        std::vector<PlotSeries> ms = plot_series(m, true, "measured");
        for (auto& p : ms)
            for (std::size_t k = 0; k < simulated.series.size(); ++k)
                if (p.label == "measured " + simulated.series[k].label + " kWh/t")
                    p.colour = static_cast<int>(k);
        series.insert(series.end(), ms.begin(), ms.end());
    }
    write_plot(
        dir, "psd_plot",
        psd_plot_script(series, "drop weight test: " + std::filesystem::path(case_file).filename().string(),
                        "psd_plot.png"),
        err);
}

/// t10_plot.gp and its picture, when some test has a t10.
void write_t10_plot(const std::filesystem::path& dir, const std::string& case_file,
                    const BreakageComparison& breakage, std::ostream& err) {
    if (breakage.simulated.points.empty()) return;
    write_plot(
        dir, "t10_plot",
        t10_plot_script(breakage, "t10 against Ecs: " + std::filesystem::path(case_file).filename().string(),
                        "t10_plot.png"),
        err);
}

/// What summary.json records of each test before scoring: the results, state hashes and replicate spread.
DropWeightSummary unscored_summary(const CaseSpec& spec, const std::string& case_file, int threads,
                                   const std::vector<DropWeightResult>& results) {
    const DropWeightCase& dw = std::get<DropWeightCase>(spec.scenario);
    DropWeightSummary s;
    s.case_file = case_file;
    s.threads = threads;
    s.original_size = dw.drop_weight.original_size;
    for (const BasicType& t : dw.recipe.types) s.type_names.push_back(t.name);
    for (const DropWeightResult& res : results) {
        DropWeightTestSummary t;
        t.result = &res;
        for (const DropWeightRun& run : res.runs) t.final_state_hashes.push_back(state_hash(run.particles));
        t.spread = replicate_spread(res.per_replicate, dw.drop_weight.original_size);
        s.tests.push_back(std::move(t));
    }
    return s;
}

/// Scores the tests whose energy the measured table has (a note on `err` for each other one) into
/// `summary`; with more than one replicate also each replicate on its own and, unless
/// drop_weight.bootstrap_samples is 0, the band of resampled tests and its floor, drawn from the seed
/// specimen.seed + the test's index.
void score_tests(const CaseSpec& spec, DropWeightSummary& summary, const PsdTable& simulated,
                 const PsdTable& measured, std::ostream& err) {
    const DropWeightCase& dw = std::get<DropWeightCase>(spec.scenario);
    PsdTable scored = simulated;
    scored.series.clear();
    std::vector<std::size_t> idx;  // scored test -> test index
    for (std::size_t k = 0; k < simulated.series.size(); ++k) {
        bool found = false;
        for (const PsdSeries& m : measured.series)
            found = found || same_energy(m.energy, simulated.series[k].energy);
        if (found) {
            idx.push_back(k);
            scored.series.push_back(simulated.series[k]);
        } else {
            err << fmt::format("note: {} has no measured series at {} kWh/t; that test is not scored\n",
                               measured.source, simulated.series[k].label);
        }
    }
    if (idx.empty()) return;
    const std::vector<EnergyScore> scores = score_psd(measured, scored);
    for (std::size_t k = 0; k < idx.size(); ++k) {
        DropWeightTestSummary& t = summary.tests[idx[k]];
        t.score = scores[k];
        if (t.result->per_replicate.size() < 2) continue;
        t.score_spread = replicate_score_spread(measured, scored, k, t.result->per_replicate);
        if (dw.drop_weight.bootstrap_samples > 0) {
            const BootstrapSettings b{static_cast<std::size_t>(dw.drop_weight.bootstrap_samples),
                                      static_cast<std::size_t>(dw.drop_weight.lumps_per_test),
                                      dw.recipe.specimen.seed + idx[k]};
            t.score_band = score_band(measured, scored, k, t.result->per_replicate, b);
        }
    }
}

/// The reference PSD's scores against the measured one (none without drop_weight.paper_psd_csv).
std::vector<EnergyScore> paper_scores(const CaseSpec& spec, const std::optional<PsdTable>& measured) {
    const DropWeightCase& dw = std::get<DropWeightCase>(spec.scenario);
    if (dw.paper_psd_csv.empty() || !measured) return {};
    return score_psd(*measured, read_psd_csv(dw.paper_psd_csv));
}

}  // namespace

std::string state_hash(const ParticleStore& p) {
    std::string bits;
    bits.reserve(p.size() * 72);
    auto put = [&](const Vec3& v) {
        bits.append(reinterpret_cast<const char*>(v.data()), 3 * sizeof(double));
    };
    for (std::size_t id = 0; id < p.size(); ++id) {
        const std::size_t k = p.index_of(static_cast<ParticleId>(id));
        put(p.position[k]);
        put(p.velocity[k]);
        put(p.angular_velocity[k]);
    }
    return fmt::format("{:016x}", fnv1a64(bits));
}

std::string resolved_drop_weight_case(const CaseSpec& spec) {
    std::ostringstream resolved;
    resolved << resolved_case_table(spec, TimeStepReport{}, spec.time.dt.value_or(0.0)) << "\n";
    return resolved.str();
}

std::uint64_t case_fingerprint(const CaseSpec& spec, const std::string& resolved) {
    const DropWeightCase& dw = std::get<DropWeightCase>(spec.scenario);
    std::string all = resolved;
    auto add = [&](const std::string& path) {
        if (path.empty()) return;
        all += "\n--- " + std::filesystem::path(path).filename().string() + "\n" + read_text_file(path);
    };
    add(dw.measured_psd_csv);
    add(dw.paper_psd_csv);
    if (!dw.specimen_dir.empty()) {
        add((std::filesystem::path(dw.specimen_dir) / "particles.csv").string());
        add((std::filesystem::path(dw.specimen_dir) / "bonds.csv").string());
    }
    return fnv1a64(all);
}

CheckpointCase checkpoint_case(const CaseSpec& spec, const std::string& case_file,
                               const std::string& case_text, const std::vector<std::string>& overrides) {
    CheckpointCase c;
    c.case_file = case_file;
    c.case_path = std::filesystem::absolute(case_file).lexically_normal().string();
    c.case_text = case_text;
    c.overrides = overrides;
    c.resolved = resolved_drop_weight_case(spec);
    c.fingerprint = case_fingerprint(spec, c.resolved);
    return c;
}

int run_drop_weight_case(const CaseSpec& spec, const std::string& case_file, const std::string& out_dir,
                         int threads, std::ostream& out, std::ostream& err,
                         const DropWeightRunControl& control, std::vector<DropWeightResult>* results_out) {
    const DropWeightCase& dw = std::get<DropWeightCase>(spec.scenario);
    const MaterialTable mt(spec.materials, spec.material_pairs, spec.normal_damping);
    DropWeightSetup setup = drop_weight_setup(spec, threads);
    if (!dw.specimen_dir.empty()) setup.prebuilt = read_prebuilt_specimen(dw.specimen_dir, mt);
    // Lump r's packing serves every test.
    setup.packings = std::make_shared<PackingCache>(
        std::max<std::size_t>(64, static_cast<std::size_t>(dw.drop_weight.replicates)));
    const std::filesystem::path dir =
        out_dir.empty() ? std::filesystem::path("out") / std::filesystem::path(case_file).stem()
                        : std::filesystem::path(out_dir);
    ensure_directory(dir);
    const bool tty = control.display_progress && ::isatty(STDERR_FILENO) != 0;
    write_file_atomic(dir / "config.resolved.toml", resolved_drop_weight_case(spec));
    DropWeightCheckpoints checkpoints(spec, dir, control);
    std::vector<DropWeightResume> resumes = checkpoints.resume_points();
    std::optional<PsdTable> measured;
    if (!dw.measured_psd_csv.empty()) measured = read_psd_csv(dw.measured_psd_csv);
    const std::vector<EnergyScore> paper = paper_scores(spec, measured);

    std::vector<DropWeightResult> results;
    const StepHook hook = checkpoints.hook(results);
    for (std::size_t ti = 0; ti < dw.drop_weight.tests.size(); ++ti) {
        const std::filesystem::path tdir = dir / ("E" + dw.drop_weight.tests[ti].label);
        ensure_directory(tdir / "frames");
        ProgressLine line(spec, ti, resumes[ti].finished.size(), control, tty, err);
        const Progress progress = [&line](const LumpProgress& lp) { line.update(lp); };
        DropWeightResult res = run_drop_weight(setup, dw.drop_weight, ti, mt, frame_writer(tdir), progress,
                                               hook, std::move(resumes[ti]));
        line.clear();
        write_test_files(tdir, res);
        results.push_back(std::move(res));
    }
    const PsdTable simulated = simulated_table(dir, spec, results);
    write_psd_outputs(dir, spec, case_file, results, simulated, measured, err);

    DropWeightSummary summary = unscored_summary(spec, case_file, threads, results);
    out << drop_weight_report_header(summary, dw.drop_weight.replicates);
    if (measured) score_tests(spec, summary, simulated, *measured, err);
    print_score_table(out, summary, paper);
    summary.breakage = drop_weight_breakage(summary, measured ? &*measured : nullptr);
    print_breakage_line(out, summary.breakage);
    write_t10_plot(dir, case_file, summary.breakage, err);
    print_lump_lines(out, err, summary);
    write_file_atomic(dir / "summary.json", drop_weight_summary_json(summary));
    out << checkpoints.finish();  // complete: the checkpoints have served (the status says complete next)
    out << "  outputs: " << dir.string() << "/{summary.json,psd.csv,psd_plot.png,"
        << (summary.breakage.simulated.points.empty() ? "" : "t10_plot.png,")
        << "E*/fragments_r*.csv,E*/hammer_r*.csv,E*/drop_weight.pvd}\n";
    if (results_out) *results_out = std::move(results);
    return 0;
}

}  // namespace ob
