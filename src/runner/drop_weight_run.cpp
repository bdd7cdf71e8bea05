#include "runner/drop_weight_run.hpp"

#include "analysis/fragments.hpp"
#include "analysis/score.hpp"
#include "core/error.hpp"
#include "core/interrupt.hpp"
#include "io/atomic_file.hpp"
#include "io/case_config.hpp"
#include "io/psd_csv.hpp"
#include "io/psd_plot.hpp"
#include "io/specimen_io.hpp"
#include "io/vtk.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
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

/// The hammer's time series of one lump.
std::string hammer_csv(const DropWeightRun& run) {
    std::string out = "time_s,face_height_mm,velocity_m_s,force_n,bonds_broken,dt_s\n";
    for (const HammerSample& h : run.series)
        out += fmt::format("{:.9g},{:.9g},{:.9g},{:.9g},{},{:.6g}\n", h.time, h.height * 1e3, h.velocity, h.force,
                           h.bonds_broken, h.dt);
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

}  // namespace

std::string state_hash(const ParticleStore& p) {
    std::string bits;
    bits.reserve(p.size() * 72);
    auto put = [&](const Vec3& v) { bits.append(reinterpret_cast<const char*>(v.data()), 3 * sizeof(double)); };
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
    std::string all = resolved;
    auto add = [&](const std::string& path) {
        if (path.empty()) return;
        all += "\n--- " + std::filesystem::path(path).filename().string() + "\n" + read_text_file(path);
    };
    add(spec.measured_psd_csv);
    if (!spec.specimen_dir.empty()) {
        add((std::filesystem::path(spec.specimen_dir) / "particles.csv").string());
        add((std::filesystem::path(spec.specimen_dir) / "bonds.csv").string());
    }
    return fnv1a64(all);
}

CheckpointCase checkpoint_case(const CaseSpec& spec, const std::string& case_file, const std::string& case_text,
                               const std::vector<std::string>& overrides) {
    CheckpointCase c;
    c.case_file = case_file;
    c.case_path = std::filesystem::absolute(case_file).lexically_normal().string();
    c.case_text = case_text;
    c.overrides = overrides;
    c.resolved = resolved_drop_weight_case(spec);
    c.fingerprint = case_fingerprint(spec, c.resolved);
    return c;
}

int run_drop_weight_case(const CaseSpec& spec, const std::string& case_file, const std::string& out_dir, int threads,
                         std::ostream& out, std::ostream& err, const DropWeightRunControl& control,
                         std::vector<DropWeightResult>* results_out) {
    const MaterialTable mt(spec.materials, spec.material_pairs, spec.normal_damping);
    DropWeightSetup setup = drop_weight_setup(spec, threads);
    if (!spec.specimen_dir.empty()) setup.prebuilt = read_prebuilt_specimen(spec.specimen_dir, mt);
    const std::filesystem::path dir =
        out_dir.empty() ? std::filesystem::path("out") / std::filesystem::path(case_file).stem() : std::filesystem::path(out_dir);
    ensure_directory(dir);
    const bool tty = control.display_progress && ::isatty(STDERR_FILENO) != 0;
    write_file_atomic(dir / "config.resolved.toml", resolved_drop_weight_case(spec));

    // Checkpoints: the finished impacts of every test (read back on a resume, their record files written
    // once), the step count over all impacts, and the triggers.
    const std::size_t n_tests = spec.drop_weight.tests.size();
    const auto n_reps = static_cast<std::size_t>(spec.drop_weight.replicates);
    std::vector<DropWeightResume> resumes(n_tests);
    std::map<std::pair<std::uint32_t, std::uint32_t>, FinishedImpactRef> persisted;
    std::uint64_t total_steps = 0;
    if (control.resume) {
        const DropWeightCheckpoint& c = *control.resume;
        if (c.test >= n_tests || c.replicate >= n_reps)
            throw InputError(dir.string(), 0, "", "the checkpoint is at a test or replicate the case does not have");
        std::size_t expect_t = 0, expect_r = 0;  // finished impacts come in run order, up to (test, replicate)
        for (const FinishedImpactRef& f : c.finished) {
            if (f.test != expect_t || f.replicate != expect_r)
                throw InputError(dir.string(), 0, "", "corrupt checkpoint: its finished impacts are out of order");
            const std::filesystem::path p = dir / f.file;
            const std::string bytes = read_binary_file(p);
            if (fnv1a64(bytes) != f.checksum)
                throw InputError(p.string(), 0, "",
                                 "this finished impact's record is not the one the checkpoint was written with "
                                 "(its checksum differs); the run cannot be resumed, rerun it with --overwrite");
            DropWeightRun run = decode_finished_impact(bytes, p.string());
            analyse_drop_weight_run(run, spec.drop_weight);
            resumes[f.test].finished.push_back(std::move(run));
            persisted[{f.test, f.replicate}] = f;
            if (++expect_r == n_reps) expect_r = 0, ++expect_t;
        }
        if (expect_t != c.test || expect_r != c.replicate)
            throw InputError(dir.string(), 0, "", "corrupt checkpoint: its finished impacts do not reach its position");
        if (c.current) resumes[c.test].current = c.current;
        total_steps = c.total_steps;
    }
    std::uint64_t checkpoint_steps = total_steps;
    auto checkpoint_clock = std::chrono::steady_clock::now();
    std::size_t checkpoints_written = 0;  // by this process, for the closing line: count, bytes, seconds
    std::size_t checkpoint_bytes = 0;
    double checkpoint_seconds = 0.0;
    std::vector<DropWeightResult> results;
    auto write_checkpoint = [&](const DropWeightPoint& pt) {
        const auto t0 = std::chrono::steady_clock::now();
        DropWeightCheckpoint c;
        c.source = control.source;
        c.total_steps = total_steps;
        c.test = static_cast<std::uint32_t>(pt.test);
        c.replicate = static_cast<std::uint32_t>(pt.replicate);
        auto add = [&](std::size_t ti, std::size_t r, const DropWeightRun& run) {
            const std::pair<std::uint32_t, std::uint32_t> key{static_cast<std::uint32_t>(ti), static_cast<std::uint32_t>(r)};
            auto it = persisted.find(key);
            if (it == persisted.end()) {
                FinishedImpactRef f{key.first, key.second, fmt::format("{}/t{}_r{}.bin", checkpoint_runs_dir, ti, r), 0};
                const std::string bytes = encode_finished_impact(run);
                ensure_directory(dir / checkpoint_runs_dir);
                write_file_atomic(dir / f.file, bytes);
                f.checksum = fnv1a64(bytes);
                it = persisted.emplace(key, f).first;
            }
            c.finished.push_back(it->second);
        };
        for (std::size_t ti = 0; ti < results.size(); ++ti)
            for (std::size_t r = 0; r < results[ti].runs.size(); ++r) add(ti, r, results[ti].runs[r]);
        for (std::size_t r = 0; r < pt.finished->size(); ++r) add(pt.test, r, (*pt.finished)[r]);
        if (pt.simulation) {
            DropWeightImpactState cur;
            cur.run = *pt.run;
            cur.run.wall_seconds = pt.wall_seconds;
            cur.hammer_start = *pt.hammer_start;
            cur.loop = *pt.loop;
            cur.simulation = pt.simulation->export_state();
            c.current = std::move(cur);
        }
        const std::string bytes = encode_checkpoint(c);
        write_checkpoint_file(dir, bytes);
        checkpoint_steps = total_steps;
        checkpoint_clock = std::chrono::steady_clock::now();
        ++checkpoints_written;
        checkpoint_bytes = bytes.size();
        checkpoint_seconds += std::chrono::duration<double>(checkpoint_clock - t0).count();
    };
    const CheckpointSpec& every = spec.checkpoint;
    StepHook hook = [&](const DropWeightPoint& pt) {
        total_steps += pt.new_steps;
        const int sig = control.handle_signals ? interrupt_requested() : 0;
        const bool stop = control.stop_after_steps && total_steps >= *control.stop_after_steps;
        bool due = false;
        if (pt.new_steps > 0 && !sig && !stop) {
            due = every.every_steps > 0 && total_steps - checkpoint_steps >= every.every_steps;
            if (!due && every.every_wall_s > 0.0)
                due = std::chrono::duration<double>(std::chrono::steady_clock::now() - checkpoint_clock).count() >=
                      every.every_wall_s;
        }
        if (!sig && !stop && !due) return;
        write_checkpoint(pt);
        if (!sig && !stop) return;
        const std::string where =
            pt.simulation ? fmt::format("test E{}, replicate {}, t = {:.6g} s", spec.drop_weight.tests[pt.test].label,
                                        pt.replicate, pt.simulation->time())
                          : fmt::format("before test E{}, replicate {}", spec.drop_weight.tests[pt.test].label, pt.replicate);
        const std::string why = sig ? fmt::format("interrupted by {}", signal_name(sig))
                                    : fmt::format("stopped after {} steps (--stop-after-steps)", total_steps);
        throw Interrupted(sig ? interrupt_exit_code(sig) : static_cast<int>(ExitCode::stopped),
                          fmt::format("{} at step {} ({}); checkpoint written to {}; the outputs written so far "
                                      "stay in place. Resume with: orebreak run --resume {}",
                                      why, total_steps, where, (dir / checkpoint_file).string(), dir.string()));
    };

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
    for (std::size_t ti = 0; ti < spec.drop_weight.tests.size(); ++ti) {
        const DropWeightTest& test = spec.drop_weight.tests[ti];
        const std::filesystem::path tdir = dir / ("E" + test.label);
        ensure_directory(tdir / "frames");
        // Called from the lumps' threads: everything here is the lump's own (its files, its state).
        FrameWriter frame = [&](std::size_t, int rep, std::size_t index, double, const Simulation& sim) {
            const std::string name = fmt::format("frames/r{}_{:05d}.vtu", rep, index);
            const std::string hammer_name = hammer_frame_name(name);
            // Fragment id per particle (the fragment's smallest particle id), as of this frame.
            const ParticleStore& p = sim.particles();
            const FragmentSet fs = find_fragments(p, sim.bonds());
            VtkPointArray frag{"fragment", std::vector<double>(p.size())};
            VtkPointArray frag_size{"fragment_particles", std::vector<double>(p.size())};
            for (std::size_t k = 0; k < p.size(); ++k) {
                const Fragment& f = fs.fragments[fs.fragment_of[p.id[k]]];
                frag.values[k] = static_cast<double>(f.particles.front());
                frag_size.values[k] = static_cast<double>(f.particle_count);
            }
            write_file_atomic(tdir / name, particles_vtu(p, &sim.bonds(), {frag, frag_size}, &sim.bond_tensile_stress(),
                                                         &sim.bond_shear_stress()));
            if (sim.hammer()) write_file_atomic(tdir / hammer_name, cylinder_vtu(*sim.hammer()));
            return name;
        };
        // Progress on a terminal: lumps done of all, and each running lump's simulated time and the wall time
        // it has left, estimated from the simulated time the finished lumps of this test took (max_time_s
        // before the first one finishes).
        const auto n_lumps = static_cast<std::size_t>(spec.drop_weight.replicates);
        std::size_t lumps_done = resumes[ti].finished.size();
        double finished_simulated = 0.0;
        std::map<int, LumpProgress> running;
        Progress progress = [&](const LumpProgress& lp) {
            if (lp.finished) {
                running.erase(lp.replicate);
                ++lumps_done;
                finished_simulated += lp.time;
            } else {
                running[lp.replicate] = lp;
            }
            if (control.observer) control.observer(ti, lp);
            if (!tty) return;
            const double typical = lumps_done > resumes[ti].finished.size()
                                       ? finished_simulated / static_cast<double>(lumps_done - resumes[ti].finished.size())
                                       : spec.drop_weight.max_time;
            std::string line = fmt::format("\r  E = {}: {} / {} lumps done", test.label, lumps_done, n_lumps);
            for (const auto& [rep, r] : running) {
                const double left = r.time > 0.0 ? r.wall_seconds * std::max(0.0, typical - r.time) / r.time : 0.0;
                line += fmt::format("; lump {} at {:.2f} ms, ~{:.0f} s left", rep, r.time * 1e3, left);
            }
            err << line << "   " << std::flush;
        };
        DropWeightResult res = run_drop_weight(setup, spec.drop_weight, ti, mt, frame, progress, hook, std::move(resumes[ti]));
        if (tty) err << "\r" << std::string(110, ' ') << "\r";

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
        double mean_ecs = 0.0;
        for (std::size_t r = 0; r < res.runs.size(); ++r) {
            const DropWeightRun& run = res.runs[r];
            mean_ecs += run.specific_energy / static_cast<double>(res.runs.size());
            nlohmann::json bp = nlohmann::json::object();
            for (const auto& [k, c] : run.broken_by_pair)
                bp[spec.types[k.first].name + "-" + spec.types[k.second].name] = {{"tension", c.first}, {"shear", c.second}};
            const char* faces[6] = {"-z", "+z", "-x", "+x", "-y", "+y"};
            runs.push_back({{"replicate", r},
                            {"specimen_mass_kg", run.specimen_mass},
                            {"lump_size_mm", run.lump_size * 1e3},
                            {"pose", run.pose_face < 0 ? nlohmann::json{{"random_3d", true}}
                                     : run.shape.polyhedron
                                         ? nlohmann::json{{"facet_down", run.pose_face},
                                                          {"turn_deg", run.pose_turn * 180.0 / pi}}
                                         : nlohmann::json{{"face_down", faces[run.pose_face]},
                                                          {"turn_deg", run.pose_turn * 180.0 / pi}}},
                            {"strength_factor", run.strength_factor},
                            {"drop_height_m", run.drop_height},
                            {"impact_speed_m_s", run.impact_speed},
                            {"input_energy_j", run.energy.input},
                            {"specific_energy_kwh_t", run.specific_energy / 3600.0},
                            {"delivered_energy_j", run.energy.delivered},
                            {"delivered_fraction_of_input", run.energy.delivered / run.energy.input},
                            {"net_specific_energy_kwh_t", run.net_specific_energy(test.hammer_mass) / 3600.0},
                            {"hammer_start_height_mm", run.hammer_start_height * 1e3},
                            {"hammer_final_height_mm", run.hammer_final_height() * 1e3},
                            {"hammer_final_velocity_m_s", run.series.empty() ? 0.0 : run.series.back().velocity},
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
                            {"min_dt_s", run.min_dt},
                            {"neighbor_list_builds", run.neighbor_list_builds},
                            {"max_particle_speed_m_s", run.max_particle_speed},
                            {"max_particle_speed_time_s", run.max_particle_speed_time},
                            {"max_particle_kinetic_energy_j", run.max_particle_energy},
                            {"deepest_overlap_ratio", run.deepest_overlap_ratio},
                            {"steps", run.steps},
                            {"simulated_time_s", run.simulated_time},
                            {"end_reason", impact_end_name(run.end)},
                            {"end_criterion_met", run.end_criterion_met()},
                            {"failure", run.failure.empty() ? nlohmann::json(nullptr) : nlohmann::json(run.failure)},
                            {"final_state_hash", state_hash(run.particles)},
                            {"wall_time_s", run.wall_seconds}});
            if (run.shape.polyhedron) {
                const LumpShape& sh = run.shape;
                runs.back()["shape"] = {{"envelope", "polyhedron"},
                                        {"faces", sh.faces},
                                        {"stable_facets", sh.stable_facets},
                                        {"elongation", sh.elongation},
                                        {"flatness", sh.flatness},
                                        {"semi_axes_mm", {sh.semi_axis_a * 1e3, sh.semi_axis_b * 1e3, sh.semi_axis_c * 1e3}},
                                        {"envelope_sieve_size_mm", sh.sieve_size * 1e3},
                                        {"envelope_volume_m3", sh.volume}};
            }
            write_file_atomic(tdir / fmt::format("hammer_r{}.csv", r), hammer_csv(run));
            write_file_atomic(tdir / fmt::format("fragments_r{}.csv", r), fragments_csv(run));
        }
        tj["replicates"] = runs;
        {
            // Replicate spread: per-class mean and sample standard deviation of the replicates' retained %.
            std::vector<std::vector<double>> rows;
            std::vector<std::vector<double>> largest;
            nlohmann::json t10s = nlohmann::json::array();
            for (const Psd& p : res.per_replicate) {
                rows.push_back(p.retained_pct);
                largest.push_back({p.largest_size * 1e3});
                t10s.push_back(opt(t_n(p, spec.drop_weight.original_size, 10.0)));
            }
            const ClassSpread cs = class_spread(rows);
            const ClassSpread ls = class_spread(largest);
            tj["replicate_spread"] = {{"replicates", rows.size()},
                                      {"mean_retained_pct", cs.mean},
                                      {"sd_retained_pct", cs.sd},
                                      {"largest_fragment_mm_mean", ls.mean[0]},
                                      {"largest_fragment_mm_sd", ls.sd[0]},
                                      {"t10_per_replicate", t10s}};
        }
        // One collection per replicate (their clocks all start at 0); drop_weight.pvd is the first one.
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
    {
        // The plot: simulated (lines) against measured (points) at the simulated energies.
        std::vector<PlotSeries> series = plot_series(simulated, false, "simulated");
        if (measured) {
            PsdTable m = *measured;
            std::vector<PsdSeries> keep;
            for (const PsdSeries& sm : m.series)
                for (std::size_t k = 0; k < simulated.series.size(); ++k)
                    if (std::abs(sm.energy - simulated.series[k].energy) <= 1e-6 * sm.energy) keep.push_back(sm);
            m.series = keep;
            std::vector<PlotSeries> ms = plot_series(m, true, "measured");
            for (auto& p : ms)
                for (std::size_t k = 0; k < simulated.series.size(); ++k)
                    if (p.label == "measured " + simulated.series[k].label + " kWh/t") p.colour = static_cast<int>(k);
            series.insert(series.end(), ms.begin(), ms.end());
        }
        write_file_atomic(dir / "psd_plot.gp",
                          psd_plot_script(series, "drop weight test: " + std::filesystem::path(case_file).filename().string(),
                                          "psd_plot.png"));
        if (const std::string why = run_gnuplot((dir / "psd_plot.gp").string(), "psd_plot.png"); !why.empty())
            err << "note: no psd_plot.png: " << why << "\n";
    }

    // Scores against the measured test, and the Table 6 style table.
    out << fmt::format("drop weight test {}: {} test(s), {} replicate(s) each\n", case_file, results.size(),
                       spec.drop_weight.replicates);
    // Only the energies the measured table has are scored; the others are reported without a score.
    std::vector<std::size_t> idx;  // scored test -> test index
    if (measured) {
        PsdTable scored = simulated;
        scored.series.clear();
        for (std::size_t k = 0; k < simulated.series.size(); ++k) {
            bool found = false;
            for (const PsdSeries& m : measured->series)
                found = found || std::abs(m.energy - simulated.series[k].energy) <= 1e-6 * m.energy;
            if (found) {
                idx.push_back(k);
                scored.series.push_back(simulated.series[k]);
            } else {
                err << fmt::format("note: {} has no measured series at {} kWh/t; that test is not scored\n",
                                   measured->source, simulated.series[k].label);
            }
        }
        simulated = scored;
    }
    if (measured && !idx.empty()) {
        const std::vector<EnergyScore> scores = score_psd(*measured, simulated);
        // The same 8 classes per replicate, for the spread (sample standard deviation) across replicates.
        const bool spread = spec.drop_weight.replicates > 1;
        std::vector<std::vector<std::vector<double>>> rep_classes(scores.size());  // [test][replicate][class]
        std::vector<std::vector<double>> rep_scores(scores.size());
        if (spread)
            for (std::size_t k = 0; k < idx.size(); ++k)
                for (const Psd& p : results[idx[k]].per_replicate) {
                    PsdTable one = simulated;
                    one.series = {simulated.series[k]};
                    one.series[0].retained_pct = p.retained_pct;
                    const EnergyScore sc = score_psd(*measured, one).front();
                    std::vector<double> cls;
                    for (const auto& c : sc.paper_classes) cls.push_back(c.simulated);
                    rep_classes[k].push_back(cls);
                    rep_scores[k].push_back(sc.paper_score);
                }
        std::vector<ClassSpread> class_sd;  // per scored test
        for (std::size_t k = 0; spread && k < scores.size(); ++k) class_sd.push_back(class_spread(rep_classes[k]));
        out << fmt::format("  {:<10}", "sieve mm");
        for (const auto& s : scores)
            out << fmt::format(" {:>10} {:>10}{}", "meas E" + s.label, "sim", spread ? fmt::format(" {:>6}", "+-sd") : "");
        out << "\n";
        for (std::size_t c = 0; c < scores.front().paper_classes.size(); ++c) {
            const double a = scores.front().paper_classes[c].aperture;
            out << fmt::format("  {:<10}", a > 0 ? fmt::format("{:.2f}", a * 1e3) : std::string("< 4.75"));
            for (std::size_t k = 0; k < scores.size(); ++k) {
                out << fmt::format(" {:>10.2f} {:>10.2f}", scores[k].paper_classes[c].measured,
                                   scores[k].paper_classes[c].simulated);
                if (spread) out << fmt::format(" {:>6.2f}", class_sd[k].sd[c]);
            }
            out << "\n";
        }
        for (std::size_t k = 0; spread && k < scores.size(); ++k) {
            std::vector<std::vector<double>> sc;
            for (double v : rep_scores[k]) sc.push_back({v});
            const ClassSpread ss = class_spread(sc);
            nlohmann::json& rs = summary["tests"][idx[k]]["replicate_spread"];
            rs["paper_classes_sd_pct"] = class_sd[k].sd;
            rs["score_paper_classes_mean"] = ss.mean[0];
            rs["score_paper_classes_sd"] = ss.sd[0];
        }
        // The seed paper's own scores (its Table 6 against Table 2), shown beside ours at its three energies.
        const std::map<std::string, double> paper = {{"0.10", 1.96}, {"0.25", 3.31}, {"1.00", 1.66}};
        for (std::size_t k = 0; k < scores.size(); ++k) {
            out << fmt::format("  score E = {} kWh/t: {:.2f} percentage points (8 classes)", scores[k].label, scores[k].paper_score);
            if (scores[k].all_classes_score) out << fmt::format(", {:.2f} over all {} classes", *scores[k].all_classes_score, scores[k].measured_classes);
            if (spread) out << fmt::format(", replicates {:.2f} +- {:.2f}", summary["tests"][idx[k]]["replicate_spread"]["score_paper_classes_mean"].get<double>(),
                                           summary["tests"][idx[k]]["replicate_spread"]["score_paper_classes_sd"].get<double>());
            if (auto it = paper.find(scores[k].label); it != paper.end()) out << fmt::format("   [paper: {:.2f}]", it->second);
            out << "\n";
            summary["tests"][idx[k]]["score_paper_classes"] = scores[k].paper_score;
            summary["tests"][idx[k]]["score_all_classes"] = opt(scores[k].all_classes_score);
        }
    }
    // Per test, over its lumps: the end criterion, the energy delivered and the ledger (their worst),
    // the fastest particle, breakage and the wall time.
    std::size_t failed_ends = 0;
    for (std::size_t k = 0; k < results.size(); ++k) {
        const std::vector<DropWeightRun>& runs = results[k].runs;
        const DropWeightRun& r0 = runs.front();
        std::size_t ended = 0, broken = 0, formed = 0;
        double delivered_min = 1e300, closure_worst = 0.0, fastest = 0.0, wall = 0.0, ecs_net = 0.0, hf = 0.0;
        std::uint64_t steps = 0;
        for (const DropWeightRun& r : runs) {
            ended += r.end_criterion_met() ? 1 : 0;
            broken += r.bonds_broken;
            formed += r.bonds_formed;
            delivered_min = std::min(delivered_min, r.energy.delivered / r.energy.input);
            if (std::abs(r.energy.closure) > std::abs(closure_worst)) closure_worst = r.energy.closure;
            fastest = std::max(fastest, r.max_particle_speed);
            wall += r.wall_seconds;
            steps += r.steps;
            ecs_net += r.net_specific_energy(results[k].test.hammer_mass) / 3600.0 / static_cast<double>(runs.size());
            hf += r.hammer_final_height() * 1e3 / static_cast<double>(runs.size());
        }
        failed_ends += runs.size() - ended;
        out << fmt::format("  E{}: {} lump(s), h = {:.1f} cm, v = {:.2f} m/s, {} / {} bonds broken, largest {:.1f} mm, "
                           "t10 = {}; end criterion met {} / {}, delivered >= {:.1f}% of input, net Ecs {:.3f} kWh/t, "
                           "hammer at {:.1f} mm, ledger closure within {:+.2f}%, fastest particle {:.1f} m/s; "
                           "{} steps, {:.1f} s of lump time\n",
                           results[k].test.label, runs.size(), r0.drop_height * 100, r0.impact_speed, broken, formed,
                           results[k].pooled.largest_size * 1e3,
                           results[k].t.t10 ? fmt::format("{:.1f}%", *results[k].t.t10) : std::string("n/a"), ended,
                           runs.size(), 100 * delivered_min, ecs_net, hf, 100 * closure_worst, fastest, steps, wall);
    }
    if (failed_ends > 0)
        err << fmt::format("warning: {} lump(s) did not meet the end criterion (the hammer at rest or rebounding "
                           "with breakage stopped): they reached drop_weight.max_time_s or failed numerically "
                           "(failed_lumps = \"keep\"); their fragments are pooled as they were then, see each "
                           "lump's end_reason and failure in summary.json\n",
                           failed_ends);
    write_file_atomic(dir / "summary.json", summary.dump(2) + "\n");
    // Complete: the checkpoints have served (the run directory's status says complete next).
    std::error_code ec;
    std::filesystem::remove(dir / checkpoint_file, ec);
    std::filesystem::remove(dir / checkpoint_prev_file, ec);
    std::filesystem::remove_all(dir / checkpoint_runs_dir, ec);
    if (checkpoints_written > 0)
        out << fmt::format("  checkpoints: {} written ({:.2f} MB the last), {:.3f} s in all\n", checkpoints_written,
                           checkpoint_bytes / 1e6, checkpoint_seconds);
    out << "  outputs: " << dir.string() << "/{summary.json,psd.csv,psd_plot.png,E*/fragments_r*.csv,E*/hammer_r*.csv,E*/drop_weight.pvd}\n";
    if (results_out) *results_out = std::move(results);
    return 0;
}

}  // namespace ob
