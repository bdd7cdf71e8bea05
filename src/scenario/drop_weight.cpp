#include "scenario/drop_weight.hpp"

#include "scenario/drop_weight_setup.hpp"

#include "analysis/bond_statistics.hpp"
#include "core/error.hpp"
#include "core/rng.hpp"

#include "engine/stable_step.hpp"
#include "scenario/heterogeneity.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace ob {

TimeStepReport drop_weight_time_step(const DropWeightSetup& setup, const Specimen& sp,
                                     const MaterialTable& mt, const GuidedCylinder& hammer, double speed) {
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
        t_c = std::min(t_c, contact_duration(setup.contact, m_star, p.radius[k], ch, v));
        const PairCoefficients& cp = mt.pair(p.material[k], p.material[k]);
        t_c = std::min(t_c, contact_duration(setup.contact, 0.5 * p.mass[k], 0.5 * p.radius[k], cp, v));
    }
    char d[160];
    std::snprintf(d, sizeof d, "%.3g x T_R, T_R = %.4g s (smallest particle)", setup.time.rayleigh_fraction,
                  t_r);
    if (uses_rayleigh_criterion(setup.contact))
        r.criteria.push_back({"rayleigh", setup.time.rayleigh_fraction * t_r, d});
    r.criteria.push_back({contact_criterion_name(setup.contact), t_c / setup.time.steps_per_contact,
                          contact_criterion_detail(setup.contact, setup.time.steps_per_contact, t_c, v)});
    add_bond_criteria(r, p, sp.bonds, setup.time.bond_step);
    finalise(r);
    return r;
}

namespace {

double hammer_energy(const GuidedCylinder& h) {
    return 0.5 * h.mass * h.velocity * h.velocity + h.mass * g_earth * h.base_centre.z();
}

HammerSample hammer_sample(const Simulation& sim) {
    const GuidedCylinder& h = *sim.hammer();
    return {sim.time(), h.base_centre.z(), h.velocity, sim.hammer_axial_force(), sim.bonds().breaks.size(),
            sim.dt()};
}

/// Bonds broken and particles crushed in the last `window` seconds (both logs are in time order).
std::size_t breaks_within(const Simulation& sim, double now, double window) {
    const std::vector<BondBreakEvent>& b = sim.bonds().breaks;
    const std::vector<CrushEvent>& c = sim.crushes();
    const auto first_break = std::upper_bound(b.begin(), b.end(), now - window,
                                              [](double t, const BondBreakEvent& e) { return t < e.time; });
    const auto first_crush = std::upper_bound(c.begin(), c.end(), now - window,
                                              [](double t, const CrushEvent& e) { return t < e.time; });
    return static_cast<std::size_t>(b.end() - first_break) + static_cast<std::size_t>(c.end() - first_crush);
}

/// The fastest particle's speed and the largest kinetic energy of translation of one particle.
struct Fastest {
    double speed = 0.0;   ///< m/s
    double energy = 0.0;  ///< J
};

Fastest fastest_particle(const ParticleStore& p) {
    Fastest f;
    for (std::size_t k = 0; k < p.size(); ++k) {
        const double v2 = p.velocity[k].squaredNorm();
        f.speed = std::max(f.speed, v2);
        f.energy = std::max(f.energy, 0.5 * p.mass[k] * v2);
    }
    f.speed = std::sqrt(f.speed);
    return f;
}

/// Everything one impact needs besides its own state.
struct ImpactContext {
    const DropWeightSetup& setup;
    const DropWeightSpec& spec;
    const MaterialTable& mt;
    std::size_t test_index;
    const FrameWriter& frame;
    int threads;
};

/// An impact being run: its Simulation and bookkeeping, from its set-up or from a checkpoint.
class Impact {
public:
    Impact(const ImpactContext& c, int rep, std::optional<DropWeightImpactState> resume)
        : m_c(c), m_rep(rep) {
        if (resume) {
            m_run = std::move(resume->run);
            m_hammer_start = resume->hammer_start;
            m_loop = resume->loop;
            m_sim.emplace(make_impact_simulation(c.setup, c.spec, c.mt, m_loop.dt, m_run.neighbor_skin,
                                                 m_hammer_start, ParticleStore{}, BondStore{}, c.threads));
            m_sim->import_state(std::move(resume->simulation));
            return;
        }
        ImpactSetup is = set_up_impact(c.setup, c.spec, c.spec.tests.at(c.test_index), rep, c.mt);
        m_run = std::move(is.run);
        m_hammer_start = is.hammer;
        m_loop.dt = m_run.dt;
        m_sim.emplace(make_impact_simulation(c.setup, c.spec, c.mt, m_run.dt, m_run.neighbor_skin,
                                             m_hammer_start, std::move(is.specimen.particles),
                                             std::move(is.specimen.bonds), c.threads));
        if (!is.crushing.force.empty())
            m_sim->set_crushing(std::move(is.crushing.force), std::move(is.crushing.remnant_ratio),
                                c.spec.sieves.back());  // a remnant that would pass every sieve is dust
        m_sim->refresh_forces();
        m_loop.e0 = m_sim->energy();
        m_loop.hammer_e0 = hammer_energy(m_hammer_start);
        if (frames_on()) {
            write_frame();
            m_loop.next_frame = c.spec.frame_interval;
        }
        m_run.series.push_back(hammer_sample(*m_sim));
        m_loop.next_sample = c.spec.series_interval;
    }

    const Simulation& simulation() const { return *m_sim; }
    const DropWeightRun& run() const { return m_run; }
    const GuidedCylinder& hammer_start() const { return m_hammer_start; }
    const DropWeightLoopState& loop() const { return m_loop; }

    /// One step and the checks after it; true once the impact has ended.
    bool step() {
        Simulation& sim = *m_sim;
        const DropWeightSpec& spec = m_c.spec;
        if (sim.time() >= spec.max_time) {
            m_run.end = ImpactEnd::max_time;
            return true;
        }
        if (spec.keep_failed_lumps) {
            try {
                sim.step();
            } catch (const NumericalError& e) {
                m_run.end = ImpactEnd::numerical_failure;
                m_run.failure = e.what();
                return true;
            }
        } else {
            sim.step();
        }
        if (!(sim.hammer()->base_centre.z() > 0.0)) {
            // Nothing is left under the hammer (the hammer has no contact of its own with the anvil): the bed
            // was crushed to dust, or its particles were squeezed out from under the face.
            const bool crushed = !sim.crushes().empty();
            const std::string why =
                "the hammer reached the anvil at t = " + std::to_string(sim.time()) + " s: " +
                (crushed
                     ? "the bed under it was crushed to dust or squeezed out; raise "
                       "materials.crush_strength_mpa, stiffen or strengthen the bonds, or lower the energy"
                     : "the particles under it were squeezed out from under its face; stiffen or "
                       "strengthen the bonds, or lower the energy");
            if (!spec.keep_failed_lumps) throw NumericalError(why);
            m_run.end = ImpactEnd::numerical_failure;
            m_run.failure = why;
            return true;
        }
        if (sim.hammer_axial_force() > 0.0) m_loop.touched = true;
        const int every = m_c.setup.recheck_every_steps;
        if (every > 0 && sim.step_count() % static_cast<std::uint64_t>(every) == 0) recheck();
        if (frames_on() && sim.time() >= m_loop.next_frame) {
            write_frame();
            m_loop.next_frame += spec.frame_interval;
        }
        if (sim.time() >= m_loop.next_sample) {
            m_run.series.push_back(hammer_sample(sim));
            m_loop.next_sample += spec.series_interval;
        }
        // The hammer is at rest once its speed has stayed below rest_speed_fraction of the impact speed for
        // quiet_time (a bouncing hammer passes through zero speed at each turn; a bed that relaxes lifts it
        // slowly), rebounding once it moves up faster and the lump pushes it with less than its weight (the
        // bounce is over: the test's guide catches it then).
        const GuidedCylinder& h = *sim.hammer();
        const double vh = h.velocity;
        const double v_rest = spec.rest_speed_fraction * m_run.impact_speed;
        if (std::abs(vh) > v_rest) m_loop.moving_at = sim.time();
        if (!m_loop.touched) return false;
        const bool rebounding = vh > v_rest && sim.hammer_axial_force() < h.mass * g_earth;
        const bool at_rest = sim.time() - m_loop.moving_at >= spec.quiet_time;
        if ((rebounding || at_rest) &&
            static_cast<double>(breaks_within(sim, sim.time(), spec.quiet_time)) <=
                spec.quiet_break_fraction * static_cast<double>(m_run.bonds_formed)) {
            m_run.end = rebounding ? ImpactEnd::hammer_rebounding : ImpactEnd::hammer_at_rest;
            return true;
        }
        return false;
    }

    /// The end: the final frame and series row, the energy account, the final state and its analysis.
    DropWeightRun finish() {
        Simulation& sim = *m_sim;
        if (frames_on() && (m_run.frames.empty() || m_run.frames.back().first < sim.time())) write_frame();
        if (m_run.series.empty() || m_run.series.back().time < sim.time())
            m_run.series.push_back(hammer_sample(sim));
        m_run.steps = sim.step_count();
        m_run.neighbor_list_builds = sim.neighbors().builds();
        m_run.simulated_time = sim.time();
        note_fastest(sim);

        const EnergyLedger e1 = sim.energy();
        m_run.energy.delivered = m_loop.hammer_e0 - hammer_energy(*sim.hammer());
        m_run.energy.bond_released = e1.bond_energy_released;
        m_run.energy.contact_dissipated = e1.dissipated_contact;
        m_run.energy.bond_dissipated = e1.dissipated_bond;
        m_run.energy.kinetic_left = e1.kinetic_translational + e1.kinetic_rotational;
        m_run.energy.elastic_left = e1.contact_elastic + e1.bond_elastic;
        m_run.energy.crushed = e1.crushed_energy;
        m_run.energy.closure = (e1.balance() - m_loop.e0.balance()) / m_run.energy.input;
        m_run.crushes = sim.crushes();
        m_run.crushable = sim.crushable();

        m_run.particles = sim.particles();
        m_run.bonds = sim.bonds();
        analyse_drop_weight_run(m_run, m_c.spec, m_c.threads);
        return std::move(m_run);
    }

private:
    bool frames_on() const {
        return m_c.spec.frame_interval > 0.0 && m_rep < m_c.spec.frame_replicates && m_c.frame;
    }

    void write_frame() {
        const Simulation& sim = *m_sim;
        m_run.frames.emplace_back(sim.time(),
                                  m_c.frame(m_c.test_index, m_rep, m_run.frames.size(), sim.time(), sim));
    }

    /// The running step check: the step the contacts and bonds need now (never above the set-up step), and
    /// the records of the fastest particle and the deepest overlap.
    void recheck() {
        Simulation& sim = *m_sim;
        const RunningStepLimits l = running_step_limits(sim);
        m_run.deepest_overlap_ratio = std::max(m_run.deepest_overlap_ratio, l.deepest_overlap_ratio);
        note_fastest(sim);
        const double need =
            std::min(m_run.dt, m_c.setup.time.safety_factor * l.limit(m_run.bond_omega_squared));
        if (need != sim.dt()) {
            sim.set_dt(need);
            m_loop.dt = need;
            m_run.min_dt = std::min(m_run.min_dt, need);
        }
    }

    void note_fastest(const Simulation& sim) {
        const Fastest f = fastest_particle(sim.particles());
        if (f.speed > m_run.max_particle_speed) {
            m_run.max_particle_speed = f.speed;
            m_run.max_particle_speed_time = sim.time();
        }
        m_run.max_particle_energy = std::max(m_run.max_particle_energy, f.energy);
    }

    const ImpactContext& m_c;
    int m_rep;
    DropWeightRun m_run;
    GuidedCylinder m_hammer_start;
    DropWeightLoopState m_loop;
    std::optional<Simulation> m_sim;
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// The lumps one at a time (each with all the threads): the hook after every step can checkpoint the
/// impact in progress.
void run_in_turn(const ImpactContext& c, DropWeightResult& result, const Progress& progress,
                 const StepHook& hook, std::optional<DropWeightImpactState> current) {
    for (int rep = static_cast<int>(result.runs.size()); rep < c.spec.replicates; ++rep) {
        const auto t0 = std::chrono::steady_clock::now();
        DropWeightPoint point;
        point.test = c.test_index;
        point.replicate = rep;
        point.finished = &result.runs;
        if (!current && hook) hook(point);  // before the (possibly long) specimen build: a stop between lumps
        Impact impact(c, rep, std::move(current));
        current.reset();
        const double wall_before = impact.run().wall_seconds;
        point.simulation = &impact.simulation();
        point.run = &impact.run();
        point.hammer_start = &impact.hammer_start();
        point.loop = &impact.loop();
        point.new_steps = 1;
        LumpProgress lp;
        lp.replicate = rep;
        while (!impact.step()) {
            const Simulation& sim = impact.simulation();
            if (progress && sim.step_count() % 2000 == 0) {
                lp.time = sim.time();
                lp.steps = sim.step_count();
                lp.bonds_broken = sim.bonds().breaks.size();
                lp.wall_seconds = wall_before + seconds_since(t0);
                progress(lp);
            }
            if (hook) {
                point.wall_seconds = wall_before + seconds_since(t0);
                hook(point);
            }
        }
        result.runs.push_back(impact.finish());
        result.runs.back().wall_seconds = wall_before + seconds_since(t0);
        if (progress) {
            lp.finished = true;
            lp.time = result.runs.back().simulated_time;
            lp.steps = result.runs.back().steps;
            lp.wall_seconds = result.runs.back().wall_seconds;
            progress(lp);
        }
    }
}

/// The lumps side by side, `at_once` of them, each with threads / at_once threads. The hook (and the
/// progress display) are called under one lock every `poll_steps` steps of each lump and after each lump;
/// it sees the finished lumps of the unbroken run from replicate 0 (a lump finished out of turn waits for
/// the ones before it), and no impact state.
class SideBySide {
public:
    SideBySide(const ImpactContext& c, DropWeightResult& result, const Progress& progress,
               const StepHook& hook)
        : m_c(c), m_result(result), m_progress(progress), m_hook(hook), m_n(c.spec.replicates),
          m_done(static_cast<std::size_t>(m_n)), m_next(static_cast<int>(result.runs.size())) {}

    void run(int at_once) {
        std::vector<std::thread> team;
        try {
            for (int t = 0; t < at_once; ++t) team.emplace_back([this] { work(); });
        } catch (...) {  // a thread that could not start: the started ones take no new lump and are joined
            const std::lock_guard<std::mutex> g(m_lock);
            if (!m_failure) m_failure = std::current_exception();
            m_stop = true;
        }
        for (std::thread& t : team) t.join();
        if (m_failure) std::rethrow_exception(m_failure);
    }

private:
    static constexpr std::uint64_t poll_steps = 200;

    /// One thread: takes the next lump until none is left or another thread failed.
    void work() {
        for (;;) {
            int rep;
            {
                std::lock_guard<std::mutex> g(m_lock);
                if (m_stop || m_next >= m_n) return;
                rep = m_next++;
            }
            try {
                if (!run_lump(rep)) return;
            } catch (...) {
                std::lock_guard<std::mutex> g(m_lock);
                if (!m_failure) m_failure = std::current_exception();
                m_stop = true;
                return;
            }
        }
    }

    /// Lump `rep` to its end; false if the run was stopped meanwhile.
    bool run_lump(int rep) {
        const auto t0 = std::chrono::steady_clock::now();
        Impact impact(m_c, rep, std::nullopt);
        LumpProgress lp;
        lp.replicate = rep;
        std::uint64_t unreported = 0;
        for (bool ended = false; !ended;) {
            ended = impact.step();
            if (++unreported < poll_steps && !ended) continue;
            std::lock_guard<std::mutex> g(m_lock);
            if (m_stop) return false;
            const Simulation& sim = impact.simulation();
            if (m_progress) {
                lp.time = sim.time();
                lp.steps = sim.step_count();
                lp.bonds_broken = sim.bonds().breaks.size();
                lp.wall_seconds = seconds_since(t0);
                m_progress(lp);
            }
            call_hook(unreported);
            unreported = 0;
        }
        DropWeightRun run = impact.finish();
        run.wall_seconds = seconds_since(t0);
        std::lock_guard<std::mutex> g(m_lock);
        if (m_progress) {
            lp.finished = true;
            lp.time = run.simulated_time;
            lp.steps = run.steps;
            lp.wall_seconds = run.wall_seconds;
            m_progress(lp);
        }
        m_done[static_cast<std::size_t>(rep)] = std::move(run);
        collect();
        call_hook(0);
        return true;
    }

    /// Moves the finished lumps that follow the unbroken run into result.runs (under the lock).
    void collect() {
        while (static_cast<int>(m_result.runs.size()) < m_n && m_done[m_result.runs.size()]) {
            m_result.runs.push_back(std::move(*m_done[m_result.runs.size()]));
            m_done[m_result.runs.size() - 1].reset();
        }
    }

    /// The hook, told of the unbroken run's finished lumps (under the lock).
    void call_hook(std::uint64_t new_steps) {
        if (!m_hook) return;
        DropWeightPoint point;
        point.test = m_c.test_index;
        point.replicate = static_cast<int>(m_result.runs.size());
        point.new_steps = new_steps;
        point.finished = &m_result.runs;
        if (point.replicate < m_n) m_hook(point);
    }

    const ImpactContext& m_c;
    DropWeightResult& m_result;
    const Progress& m_progress;
    const StepHook& m_hook;
    const int m_n;
    std::vector<std::optional<DropWeightRun>> m_done;
    std::mutex m_lock;
    int m_next;
    bool m_stop = false;
    std::exception_ptr m_failure;
};

void run_side_by_side(const ImpactContext& c, DropWeightResult& result, const Progress& progress,
                      const StepHook& hook, int at_once) {
    SideBySide(c, result, progress, hook).run(at_once);
}

}  // namespace

const char* impact_end_name(ImpactEnd end) {
    switch (end) {
        case ImpactEnd::running:
            return "running";
        case ImpactEnd::hammer_at_rest:
            return "hammer at rest, breakage stopped";
        case ImpactEnd::hammer_rebounding:
            return "hammer rebounding, breakage stopped";
        case ImpactEnd::max_time:
            return "max_time: the end criterion was not met";
        case ImpactEnd::numerical_failure:
            return "numerical failure: the end criterion was not met";
    }
    return "running";
}

double DropWeightRun::net_specific_energy(double hammer_mass) const {
    return hammer_mass * g_earth * (drop_height + hammer_start_height - hammer_final_height()) /
           specimen_mass;
}

void analyse_drop_weight_run(DropWeightRun& run, const DropWeightSpec& spec, int threads) {
    const BreakCounts bc = count_breaks(run.bonds, run.particles);
    run.bonds_broken = bc.total;
    run.broken_tension = bc.tension;
    run.broken_shear = bc.shear;
    run.broken_by_pair = bc.by_pair;
    run.fragments = find_fragments(run.particles, run.bonds);
    run.fragment_sizes = fragment_sizes(run.particles, run.fragments, spec.size_measure, {}, threads);
}

std::vector<SizedMass> lump_sieve_items(const DropWeightRun& run, const MaterialTable& mt,
                                        std::span<const double> sieves) {
    // A crushed particle's remnant (or dust) is a one-particle fragment: its mass goes on the sieves as the
    // crushed grain's fines instead.
    std::vector<std::uint8_t> crushed(run.particles.size(), 0);
    for (const CrushEvent& c : run.crushes) crushed[c.id] = 1;
    std::vector<SizedMass> items;
    for (std::size_t f = 0; f < run.fragments.fragments.size(); ++f) {
        const Fragment& fr = run.fragments.fragments[f];
        if (fr.particle_count == 1 && crushed[fr.particles.front()]) continue;
        items.push_back({run.fragment_sizes[f], fr.mass});
    }
    // A grain's first crush has its diameter (its remnant's crush again later).
    const ParticleStore& p = run.particles;
    for (const CrushEvent& c : run.crushes) {
        if (crushed[c.id] != 1) continue;
        crushed[c.id] = 2;
        const std::size_t a = p.index_of(c.id);
        add_crushed_fines(items, c.diameter, p.mass[a], *mt.material(p.material[a]).crushing, sieves);
    }
    return items;
}

int lumps_at_once(const DropWeightSpec& spec, int threads, std::size_t lumps_left) {
    const int left =
        static_cast<int>(std::min<std::size_t>(lumps_left, static_cast<std::size_t>(spec.replicates)));
    const int want = spec.lumps_at_once > 0 ? spec.lumps_at_once : threads;
    return std::max(1, std::min({want, threads, left}));
}

DropWeightResult run_drop_weight(const DropWeightSetup& setup, const DropWeightSpec& spec, std::size_t ti,
                                 const MaterialTable& mt, const FrameWriter& frame, const Progress& progress,
                                 const StepHook& hook, DropWeightResume resume) {
    DropWeightResult result;
    result.test = spec.tests.at(ti);
    if (resume.finished.size() > static_cast<std::size_t>(spec.replicates))
        throw std::invalid_argument("run_drop_weight: more finished replicates than the test has");
    result.runs = std::move(resume.finished);
    const std::size_t left = static_cast<std::size_t>(spec.replicates) - result.runs.size();
    // An impact resumed from its checkpoint continues one lump at a time; the lumps after it may go side
    // by side.
    if (resume.current && left > 0) {
        DropWeightSpec upto = spec;
        upto.replicates = static_cast<int>(result.runs.size()) + 1;
        const ImpactContext c{setup, upto, mt, ti, frame, setup.threads};
        run_in_turn(c, result, progress, hook, std::move(resume.current));
    }
    const int at_once =
        lumps_at_once(spec, setup.threads, static_cast<std::size_t>(spec.replicates) - result.runs.size());
    if (static_cast<int>(result.runs.size()) < spec.replicates) {
        if (at_once <= 1) {
            ImpactContext c{setup, spec, mt, ti, frame, setup.threads};
            run_in_turn(c, result, progress, hook, std::nullopt);
        } else {
            ImpactContext c{setup, spec, mt, ti, frame, std::max(1, setup.threads / at_once)};
            run_side_by_side(c, result, progress, hook, at_once);
        }
    }
    std::vector<SizedMass> pooled;
    for (const DropWeightRun& run : result.runs) {
        const std::vector<SizedMass> mine = lump_sieve_items(run, mt, spec.sieves);
        result.per_replicate.push_back(sieve_fragments(mine, spec.sieves));
        pooled.insert(pooled.end(), mine.begin(), mine.end());
    }
    result.pooled = sieve_fragments(pooled, spec.sieves);
    result.t = t_family(result.pooled, spec.original_size);
    return result;
}

}  // namespace ob
