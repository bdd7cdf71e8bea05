#include "calibration/evaluation.hpp"
#include "calibration/job_bytes.hpp"
#include "calibration/job_outcome.hpp"

#include "core/error.hpp"
#include "scenario/drop_weight.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace ob {

namespace {

// A job's result as bytes (the executor moves bytes between ranks): status, message, then per replicate
// the specific energy and the (size, mass) of every fragment.
struct JobResult {
    enum Status : int { ok = 0, numerical = 1, fatal = 2 };
    int status = ok;
    std::string message;
    double wall_seconds = 0.0;
    std::vector<std::vector<SizedMass>> replicates;
};

std::string encode(const JobResult& r) {
    ByteWriter b;
    b.put(static_cast<std::uint64_t>(r.status));
    b.put(r.message);
    b.put(r.wall_seconds);
    b.put(static_cast<std::uint64_t>(r.replicates.size()));
    for (const auto& rep : r.replicates) {
        b.put(static_cast<std::uint64_t>(rep.size()));
        for (const SizedMass& f : rep) {
            b.put(f.size);
            b.put(f.mass);
        }
    }
    return b.take();
}

JobResult decode(const std::string& s) {
    ByteReader in(s, "job result");
    JobResult r;
    r.status = static_cast<int>(in.get<std::uint64_t>());
    r.message = in.text();
    r.wall_seconds = in.get<double>();
    r.replicates.resize(in.get<std::uint64_t>());
    for (auto& rep : r.replicates) {
        rep.resize(in.get<std::uint64_t>());
        for (SizedMass& f : rep) {
            f.size = in.get<double>();
            f.mass = in.get<double>();
        }
    }
    return r;
}

struct Job {
    std::size_t point = 0;
    std::size_t energy = 0;  ///< index into the energies asked
    std::size_t test = 0;    ///< the case's test index
    int replicate = -1;      ///< -1: all replicates (prebuilt specimen)
};

struct PlannedPoint {
    CaseSpec spec;
    std::vector<std::size_t> tests;  ///< per energy
};

JobResult run_job(const PlannedPoint& p, const Job& job, const EvaluationSettings& settings,
                  const CaseSource& source) {
    JobResult r;
    run_recorded(r, [&] {
        const CaseSpec& spec = p.spec;
        const MaterialTable mt(spec.materials, spec.material_pairs, spec.normal_damping);
        DropWeightSetup setup = drop_weight_setup(spec, settings.threads);
        setup.packings = settings.packings;
        const DropWeightCase& base = std::get<DropWeightCase>(spec.scenario);
        DropWeightSpec dw = base.drop_weight;
        if (job.replicate < 0) {
            setup.prebuilt = source.prebuilt(spec, mt);
            dw.replicates = settings.replicates;
        } else {
            // Replicate r alone: run_drop_weight's replicate r is built with seed s0 + r.
            setup.specimen.seed =
                settings.seed.value_or(base.recipe.specimen.seed) + static_cast<std::uint64_t>(job.replicate);
            dw.replicates = 1;
        }
        StepHook hook;
        if (settings.poll) hook = [&](const DropWeightPoint&) { settings.poll(); };
        const DropWeightResult res = run_drop_weight(setup, dw, job.test, mt, {}, {}, hook);
        for (const DropWeightRun& run : res.runs)
            r.replicates.push_back(lump_sieve_items(run, mt, dw.sieves));
    });
    return r;
}

}  // namespace

std::vector<std::optional<std::size_t>> match_tests(const CaseSpec& spec,
                                                    const std::vector<double>& energies) {
    const std::vector<DropWeightTest>& tests = std::get<DropWeightCase>(spec.scenario).drop_weight.tests;
    std::vector<std::optional<std::size_t>> out;
    for (double e : energies) {
        std::optional<std::size_t> found;
        for (std::size_t t = 0; t < tests.size() && !found; ++t) {
            const auto& se = tests[t].specific_energy;
            if (se && std::abs(*se - e) <= 1e-6 * e) found = t;
        }
        out.push_back(found);
    }
    return out;
}

namespace {

/// Every point's case loaded (cheap and deterministic, so the same on every rank) and its jobs: one per
/// energy and replicate (or one per energy for a prebuilt specimen).
void plan_points(const std::vector<std::vector<std::string>>& points, const std::vector<double>& energies,
                 const EvaluationSettings& settings, const CaseSource& source,
                 std::vector<PlannedPoint>& planned, std::vector<Job>& jobs) {
    for (std::size_t p = 0; p < points.size(); ++p) {
        PlannedPoint pp{source.load(points[p]), {}};
        const auto tests = match_tests(pp.spec, energies);
        // The highest energy's lumps first: they take longest, and side by side (LocalExecutor) the last
        // jobs then leave little of a core idle. The results do not depend on the order.
        std::vector<std::size_t> order(energies.size());
        std::iota(order.begin(), order.end(), std::size_t{0});
        std::stable_sort(order.begin(), order.end(),
                         [&](std::size_t a, std::size_t b) { return energies[a] > energies[b]; });
        pp.tests.resize(energies.size());
        for (std::size_t e : order) {
            if (!tests[e])
                throw InputError(pp.spec.file, 0, "drop_weight.tests",
                                 "the case has no test at " + std::to_string(energies[e] / 3600.0) +
                                     " kWh/t (ecs_kwh_t), which the calibration asks for");
            pp.tests[e] = *tests[e];
            if (std::get<DropWeightCase>(pp.spec.scenario).specimen_dir.empty())
                for (int r = 0; r < settings.replicates; ++r) jobs.push_back({p, e, *tests[e], r});
            else
                jobs.push_back({p, e, *tests[e], -1});
        }
        planned.push_back(std::move(pp));
    }
}

/// Point `pp`'s pooled PSD, t10 and scores per energy from its replicates' fragments `reps` [energy][rep].
void score_point(const PlannedPoint& pp, const std::vector<std::vector<std::vector<SizedMass>>>& reps,
                 const std::vector<double>& energies, const PsdTable& measured, PointOutcome& po) {
    const DropWeightSpec& dw = std::get<DropWeightCase>(pp.spec.scenario).drop_weight;
    PsdTable simulated;
    simulated.source = "calibration point";
    simulated.aperture = dw.sieves;
    for (std::size_t e = 0; e < energies.size(); ++e) {
        EnergyOutcome eo;
        const DropWeightTest& test = dw.tests[pp.tests[e]];
        eo.energy = *test.specific_energy;
        eo.label = test.label;
        std::vector<SizedMass> pooled;
        for (const auto& rep : reps[e]) {
            eo.per_replicate.push_back(sieve_fragments(rep, dw.sieves));
            pooled.insert(pooled.end(), rep.begin(), rep.end());
        }
        eo.pooled = sieve_fragments(pooled, dw.sieves);
        eo.t10 = t_n(eo.pooled, dw.original_size, 10.0);
        bool in_measured = false;
        for (const PsdSeries& m : measured.series)
            if (std::abs(m.energy - eo.energy) <= 1e-6 * eo.energy) in_measured = true;
        if (in_measured) {
            PsdSeries s;
            s.energy = eo.energy;
            s.label = eo.label;
            s.retained_pct = eo.pooled.retained_pct;
            simulated.series.push_back(s);
        }
        po.energies.push_back(std::move(eo));
    }
    const std::vector<EnergyScore> scores = score_psd(measured, simulated);
    for (const EnergyScore& sc : scores)
        for (EnergyOutcome& eo : po.energies)
            if (std::abs(sc.energy - eo.energy) <= 1e-6 * eo.energy) {
                eo.score = sc.paper_score;
                eo.passing_score = sc.passing_score;
            }
}

}  // namespace

std::vector<PointOutcome> evaluate_points(const std::vector<std::vector<std::string>>& points,
                                          const std::vector<double>& energies,
                                          const EvaluationSettings& settings, const CaseSource& source,
                                          const PsdTable& measured, Executor& exec) {
    std::vector<PlannedPoint> planned;
    std::vector<Job> jobs;
    plan_points(points, energies, settings, source, planned, jobs);
    // The jobs that run at once share the rank's threads.
    EvaluationSettings job_settings = settings;
    job_settings.threads = std::max(1, settings.threads / exec.side_by_side(jobs.size()));
    const std::vector<std::string> raw = exec.run(jobs.size(), [&](std::size_t j) {
        return encode(run_job(planned[jobs[j].point], jobs[j], job_settings, source));
    });

    std::vector<PointOutcome> out(points.size());
    std::vector<std::vector<std::vector<std::vector<SizedMass>>>> reps(
        points.size());  // [point][energy][rep]
    for (std::size_t p = 0; p < points.size(); ++p) reps[p].resize(energies.size());
    for (std::size_t j = 0; j < jobs.size(); ++j) {
        JobResult r = decode(raw[j]);
        PointOutcome& po = out[jobs[j].point];
        po.wall_seconds += r.wall_seconds;
        if (r.status == JobResult::fatal) throw std::runtime_error(r.message);
        if (r.status == JobResult::numerical) {
            if (po.ok) po.message = r.message;
            po.ok = false;
            continue;
        }
        for (auto& rep : r.replicates) reps[jobs[j].point][jobs[j].energy].push_back(std::move(rep));
    }

    for (std::size_t p = 0; p < points.size(); ++p)
        if (out[p].ok) score_point(planned[p], reps[p], energies, measured, out[p]);
    return out;
}

}  // namespace ob
