#include "runner/drop_weight_checkpoints.hpp"

#include "core/error.hpp"
#include "core/interrupt.hpp"
#include "io/atomic_file.hpp"
#include "runner/drop_weight_run.hpp"

#include <fmt/format.h>

#include <system_error>

namespace ob {

DropWeightCheckpoints::DropWeightCheckpoints(const CaseSpec& spec, std::filesystem::path dir,
                                             const DropWeightRunControl& control)
    : m_case(std::get<DropWeightCase>(spec.scenario)), m_dir(std::move(dir)), m_control(control) {}

std::vector<DropWeightResume> DropWeightCheckpoints::resume_points() {
    const std::size_t n_tests = m_case.drop_weight.tests.size();
    const auto n_reps = static_cast<std::size_t>(m_case.drop_weight.replicates);
    std::vector<DropWeightResume> resumes(n_tests);
    if (m_control.resume) {
        const DropWeightCheckpoint& c = *m_control.resume;
        const std::string dir = m_dir.string();
        if (c.test >= n_tests || c.replicate >= n_reps)
            throw InputError(dir, 0, "", "the checkpoint is at a test or replicate the case does not have");
        std::size_t expect_t = 0,
                    expect_r = 0;  // finished impacts come in run order, up to (test, replicate)
        for (const FinishedImpactRef& f : c.finished) {
            if (f.test != expect_t || f.replicate != expect_r)
                throw InputError(dir, 0, "", "corrupt checkpoint: its finished impacts are out of order");
            const std::filesystem::path p = m_dir / f.file;
            const std::string bytes = read_binary_file(p);
            if (fnv1a64(bytes) != f.checksum)
                throw InputError(
                    p.string(), 0, "",
                    "this finished impact's record is not the one the checkpoint was written with "
                    "(its checksum differs); the run cannot be resumed, rerun it with --overwrite");
            DropWeightRun run = decode_finished_impact(bytes, p.string());
            analyse_drop_weight_run(run, m_case.drop_weight);
            resumes[f.test].finished.push_back(std::move(run));
            m_persisted[{f.test, f.replicate}] = f;
            if (++expect_r == n_reps) expect_r = 0, ++expect_t;
        }
        if (expect_t != c.test || expect_r != c.replicate)
            throw InputError(dir, 0, "",
                             "corrupt checkpoint: its finished impacts do not reach its position");
        if (c.current) resumes[c.test].current = c.current;
        m_total_steps = c.total_steps;
    }
    m_checkpoint_steps = m_total_steps;
    m_checkpoint_clock = std::chrono::steady_clock::now();
    return resumes;
}

StepHook DropWeightCheckpoints::hook(const std::vector<DropWeightResult>& done) {
    return [this, &done](const DropWeightPoint& pt) { on_step(pt, done); };
}

void DropWeightCheckpoints::on_step(const DropWeightPoint& pt, const std::vector<DropWeightResult>& done) {
    m_total_steps += pt.new_steps;
    const int sig = m_control.handle_signals ? interrupt_requested() : 0;
    const bool stop_now = m_control.stop_after_steps && m_total_steps >= *m_control.stop_after_steps;
    if (!sig && !stop_now && !(pt.new_steps > 0 && due())) return;
    write(pt, done);
    if (sig || stop_now) stop(pt, sig);
}

/// Whether a [checkpoint] trigger (steps or wall time since the last checkpoint) has come.
bool DropWeightCheckpoints::due() const {
    const CheckpointSpec& every = m_case.checkpoint;
    if (every.every_steps > 0 && m_total_steps - m_checkpoint_steps >= every.every_steps) return true;
    return every.every_wall_s > 0.0 &&
           std::chrono::duration<double>(std::chrono::steady_clock::now() - m_checkpoint_clock).count() >=
               every.every_wall_s;
}

const FinishedImpactRef& DropWeightCheckpoints::persist(std::size_t test, std::size_t replicate,
                                                        const DropWeightRun& run) {
    const std::pair<std::uint32_t, std::uint32_t> key{static_cast<std::uint32_t>(test),
                                                      static_cast<std::uint32_t>(replicate)};
    auto it = m_persisted.find(key);
    if (it != m_persisted.end()) return it->second;
    FinishedImpactRef f{key.first, key.second,
                        fmt::format("{}/t{}_r{}.bin", checkpoint_runs_dir, test, replicate), 0};
    const std::string bytes = encode_finished_impact(run);
    ensure_directory(m_dir / checkpoint_runs_dir);
    write_file_atomic(m_dir / f.file, bytes);
    f.checksum = fnv1a64(bytes);
    return m_persisted.emplace(key, f).first->second;
}

void DropWeightCheckpoints::write(const DropWeightPoint& pt, const std::vector<DropWeightResult>& done) {
    const auto t0 = std::chrono::steady_clock::now();
    DropWeightCheckpoint c;
    c.source = m_control.source;
    c.total_steps = m_total_steps;
    c.test = static_cast<std::uint32_t>(pt.test);
    c.replicate = static_cast<std::uint32_t>(pt.replicate);
    for (std::size_t ti = 0; ti < done.size(); ++ti)
        for (std::size_t r = 0; r < done[ti].runs.size(); ++r)
            c.finished.push_back(persist(ti, r, done[ti].runs[r]));
    for (std::size_t r = 0; r < pt.finished->size(); ++r)
        c.finished.push_back(persist(pt.test, r, (*pt.finished)[r]));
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
    write_checkpoint_file(m_dir, bytes);
    m_checkpoint_steps = m_total_steps;
    m_checkpoint_clock = std::chrono::steady_clock::now();
    ++m_written;
    m_last_bytes = bytes.size();
    m_seconds += std::chrono::duration<double>(m_checkpoint_clock - t0).count();
}

void DropWeightCheckpoints::stop(const DropWeightPoint& pt, int sig) const {
    const std::string& label = m_case.drop_weight.tests[pt.test].label;
    const std::string where =
        pt.simulation
            ? fmt::format("test E{}, replicate {}, t = {:.6g} s", label, pt.replicate, pt.simulation->time())
            : fmt::format("before test E{}, replicate {}", label, pt.replicate);
    const std::string why = sig ? fmt::format("interrupted by {}", signal_name(sig))
                                : fmt::format("stopped after {} steps (--stop-after-steps)", m_total_steps);
    throw Interrupted(
        sig ? interrupt_exit_code(sig) : static_cast<int>(ExitCode::stopped),
        fmt::format("{} at step {} ({}); checkpoint written to {}; the outputs written so far "
                    "stay in place. Resume with: orebreak run --resume {}",
                    why, m_total_steps, where, (m_dir / checkpoint_file).string(), m_dir.string()));
}

std::string DropWeightCheckpoints::finish() {
    std::error_code ec;
    std::filesystem::remove(m_dir / checkpoint_file, ec);
    std::filesystem::remove(m_dir / checkpoint_prev_file, ec);
    std::filesystem::remove_all(m_dir / checkpoint_runs_dir, ec);
    if (m_written == 0) return "";
    return fmt::format("  checkpoints: {} written ({:.2f} MB the last), {:.3f} s in all\n", m_written,
                       m_last_bytes / 1e6, m_seconds);
}

}  // namespace ob
