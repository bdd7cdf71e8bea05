// The rock test cases of a calibration point (evaluate_rock_cases, calibration/evaluation.hpp): each case
// built from its recipe, its step chosen as `orebreak run` chooses it, and the platen test run once
// (the case's rate_check and frames are not used: the calibration needs the reductions only; the frame
// callback polls for a signal).
#include "calibration/evaluation.hpp"
#include "calibration/job_bytes.hpp"
#include "calibration/job_outcome.hpp"

#include "core/error.hpp"
#include "integrate/time_step.hpp"
#include "scenario/platen_test.hpp"
#include "scenario/specimen_build.hpp"

#include <algorithm>
#include <stdexcept>

namespace ob {

namespace {

struct RockJobResult {
    enum Status : int { ok = 0, numerical = 1, fatal = 2 };
    int status = ok;
    std::string message;
    double wall_seconds = 0.0;
    RockResult values;
};

std::string encode(const RockJobResult& r) {
    ByteWriter b;
    b.put(static_cast<std::uint64_t>(r.status));
    b.put(r.message);
    b.put(r.wall_seconds);
    for (const std::optional<double>* v : {&r.values.youngs_modulus, &r.values.youngs_modulus_mid,
                                           &r.values.poisson_ratio, &r.values.ucs, &r.values.bts}) {
        b.put(v->has_value() ? 1.0 : 0.0);
        b.put(v->value_or(0.0));
    }
    return b.take();
}

RockJobResult decode(const std::string& s) {
    ByteReader in(s, "rock job result");
    RockJobResult r;
    r.status = static_cast<int>(in.get<std::uint64_t>());
    r.message = in.text();
    r.wall_seconds = in.get<double>();
    for (std::optional<double>* v : {&r.values.youngs_modulus, &r.values.youngs_modulus_mid,
                                     &r.values.poisson_ratio, &r.values.ucs, &r.values.bts}) {
        const double has = in.get<double>();
        const double x = in.get<double>();
        if (has != 0.0) *v = x;
    }
    return r;
}

/// The reductions a calibration uses. Every one is taken at or from the peak, so none is defined unless
/// the load fell after a peak (end "post_peak"); E and nu are the uniaxial test's, BTS the brazilian's.
RockResult rock_values(const PlatenTestResult& r, bool uniaxial) {
    RockResult v;
    if (!r.reached_stop || !(r.peak_stress > 0.0)) return v;
    if (uniaxial) {
        v.ucs = r.peak_stress;
        if (r.youngs_modulus > 0.0) v.youngs_modulus = r.youngs_modulus;
        if (r.youngs_modulus_mid > 0.0) v.youngs_modulus_mid = r.youngs_modulus_mid;
        v.poisson_ratio = r.poisson_ratio;
    } else {
        v.bts = r.peak_stress;
    }
    return v;
}

RockJobResult run_rock_job(const CaseSpec& spec, bool uniaxial, const EvaluationSettings& settings) {
    RockJobResult r;
    run_recorded(r, [&] {
        if (settings.poll) settings.poll();
        const MaterialTable mt(spec.materials, spec.material_pairs, spec.normal_damping);
        const PlatenCase& pc = std::get<PlatenCase>(spec.scenario);
        // Built and checked as `orebreak run` builds it: a packing over the overlap limits is a numerical
        // failure of the point.
        Specimen sp = build_checked_specimen(spec.file, pc.recipe.specimen, pc.recipe.types, mt,
                                             pc.recipe.bond_rules, settings.threads, settings.packings.get())
                          .specimen;
        BuiltSpecimen b{std::move(sp.particles), std::move(sp.bonds)};
        const TimeStepReport report =
            platen_test_time_step(b, mt, pc.platen_test, sp.envelope, spec.time.criteria, spec.contact);
        const double dt = choose_time_step(spec.time.dt, spec.time.force_dt, report);
        PlatenTestSetup setup = platen_test_setup(spec, dt, settings.threads);
        setup.test.rate_check = false;
        // No files: the frame callback only polls (a signal abandons the run within one curve row).
        setup.test.frame_interval_strain = settings.poll ? setup.test.curve_interval_strain : 0.0;
        PlatenFrameWriter poll;
        if (settings.poll) poll = [&](int, const Simulation&) { settings.poll(); };
        r.values = rock_values(run_platen_test(std::move(b), mt, sp.envelope, setup, poll), uniaxial);
    });
    return r;
}

}  // namespace

void evaluate_rock_cases(const std::vector<std::vector<std::string>>& points,
                         const std::vector<RockCase>& rock_cases, const EvaluationSettings& settings,
                         const CaseSource& source, Executor& exec, std::vector<PointOutcome>& outcomes) {
    if (rock_cases.empty()) return;
    // Planned on every rank: the same job list everywhere; job j is (point j / cases, case j % cases).
    std::vector<CaseSpec> specs;
    for (const auto& point : points)
        for (const RockCase& c : rock_cases) {
            std::vector<std::string> ov = c.overrides;
            ov.insert(ov.end(), point.begin(), point.end());
            specs.push_back(source.load_file(c.file, ov));
        }
    const std::size_t nc = rock_cases.size();
    // The jobs that run at once share the rank's threads.
    EvaluationSettings job_settings = settings;
    job_settings.threads = std::max(1, settings.threads / exec.side_by_side(specs.size()));
    const std::vector<std::string> raw = exec.run(specs.size(), [&](std::size_t j) {
        return encode(run_rock_job(specs[j], rock_cases[j % nc].uniaxial, job_settings));
    });
    for (std::size_t p = 0; p < points.size(); ++p) {
        PointOutcome& po = outcomes[p];
        po.rock.assign(nc, RockResult{});
        for (std::size_t c = 0; c < nc; ++c) {
            const RockJobResult r = decode(raw[p * nc + c]);
            po.wall_seconds += r.wall_seconds;
            if (r.status == RockJobResult::fatal) throw std::runtime_error(r.message);
            if (r.status == RockJobResult::numerical) {
                if (po.ok) po.message = r.message;
                po.ok = false;
                continue;
            }
            po.rock[c] = r.values;
        }
    }
}

}  // namespace ob
