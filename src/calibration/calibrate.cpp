#include "calibration/calibrate.hpp"

#include "calibration/bayes_opt.hpp"
#include "calibration/optimiser.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace ob {

const EvaluationRecord* History::find(const std::string& stage, const std::string& key) const {
    const auto it = m_index.find(stage + "|" + key);
    return it == m_index.end() ? nullptr : &m_records[it->second];
}

void History::add(EvaluationRecord r) {
    m_index[r.stage + "|" + r.key] = m_records.size();
    m_records.push_back(std::move(r));
}

int History::next_evaluation() const {
    int n = 0;
    for (const auto& r : m_records) n = std::max(n, r.evaluation);
    return n + 1;
}

CalibrationPlan plan_calibration(const CalibrationSpec& spec) {
    CalibrationPlan plan;
    auto index_of = [&](double e) -> std::size_t {
        for (std::size_t k = 0; k < plan.energies.size(); ++k)
            if (std::abs(plan.energies[k] - e) <= 1e-9 * e) return k;
        plan.energies.push_back(e);
        return plan.energies.size() - 1;
    };
    for (double e : spec.fit_energies) plan.fit.push_back(index_of(e));
    for (double e : spec.holdout_energies) plan.holdout.push_back(index_of(e));
    if (!spec.screening.candidates.empty()) plan.screening = index_of(spec.screening.energy);
    return plan;
}

std::optional<double> rock_target_value(const RockTarget& t, const std::vector<RockResult>& rock) {
    if (t.rock_case >= rock.size()) return std::nullopt;
    const RockResult& r = rock[t.rock_case];
    switch (t.quantity) {
        case RockQuantity::youngs_modulus:
            return r.youngs_modulus;
        case RockQuantity::youngs_modulus_mid:
            return r.youngs_modulus_mid;
        case RockQuantity::poisson_ratio:
            return r.poisson_ratio;
        case RockQuantity::ucs:
            return r.ucs;
        case RockQuantity::bts:
            return r.bts;
    }
    return std::nullopt;
}

double rock_target_term(const RockTarget& t, const std::vector<RockResult>& rock, double penalty) {
    const std::optional<double> x = rock_target_value(t, rock);
    if (!x || !std::isfinite(*x)) return t.weight * penalty;
    const double rel = (*x - t.measured) / t.measured;
    return t.weight * 100.0 * rel * rel;
}

std::string parameter_override(const CalibrationParameter& p, double value) {
    return fmt::format("{}={:.17g}", p.key, value);
}

std::string join_overrides(const std::vector<std::string>& overrides) {
    std::string s;
    for (const auto& o : overrides) s += (s.empty() ? "" : ";") + o;
    return s;
}

namespace {

struct Driver {
    const CalibrationSpec& spec;
    const CaseSource& source;
    const PsdTable& measured;
    Executor& exec;
    History& history;
    const CalibrationHooks& hooks;
    CalibrationPlan plan;
    EvaluationSettings settings;

    void log(const std::string& s) const {
        if (hooks.log && exec.is_root()) hooks.log(s);
    }

    double weight_sum() const {
        double w = 0.0;
        for (double v : spec.weights) w += v;
        for (const RockTarget& t : spec.rock_targets) w += t.weight;
        return w;
    }

    /// The record of a computed point; `energies` are indices into plan.energies.
    EvaluationRecord record(const PointOutcome& po, const std::vector<std::size_t>& energies,
                            std::string stage, std::string candidate, std::vector<double> params,
                            const std::string& key) const {
        EvaluationRecord r;
        r.stage = std::move(stage);
        r.candidate = std::move(candidate);
        r.parameters = std::move(params);
        r.key = key;
        r.wall_seconds = po.wall_seconds;
        const std::size_t n = plan.energies.size();
        r.score.assign(n, std::nullopt);
        r.largest.assign(n, std::nullopt);
        r.t10.assign(n, std::nullopt);
        const bool passing = spec.objective == ObjectiveScore::passing_score;
        if (passing) r.passing.assign(n, std::nullopt);
        if (!po.ok) {
            r.status = "failed: " + po.message;
            r.objective = spec.failure_penalty * weight_sum();
            return r;
        }
        for (std::size_t k = 0; k < energies.size(); ++k) {
            const EnergyOutcome& eo = po.energies[k];
            r.score[energies[k]] = eo.score;
            r.largest[energies[k]] = eo.pooled.largest_size;
            r.t10[energies[k]] = eo.t10;
            if (passing) r.passing[energies[k]] = eo.passing_score;
        }
        // Both scores exist at every fit energy: the config layer checked the energies and the sieves.
        const auto& terms = passing ? r.passing : r.score;
        r.objective = 0.0;
        for (std::size_t k = 0; k < plan.fit.size(); ++k)
            r.objective += spec.weights[k] * terms[plan.fit[k]].value_or(0.0);
        r.rock = po.rock;
        for (const RockTarget& t : spec.rock_targets)
            r.objective += rock_target_term(t, r.rock, spec.failure_penalty);
        return r;
    }

    /// The drop weight tests of `points` at `es` (none without a base case), then their rock cases, which
    /// take the points' overrides less the base case's own (`set`).
    std::vector<PointOutcome> points_outcome(const std::vector<std::vector<std::string>>& points,
                                             const std::vector<double>& es) {
        std::vector<PointOutcome> pos = spec.base_case.empty()
                                            ? std::vector<PointOutcome>(points.size())
                                            : evaluate_points(points, es, settings, source, measured, exec);
        if (spec.rock_cases.empty()) return pos;
        std::vector<std::vector<std::string>> rock_points;
        const auto skip = static_cast<std::ptrdiff_t>(spec.base_overrides.size());
        for (const auto& p : points) rock_points.emplace_back(p.begin() + skip, p.end());
        evaluate_rock_cases(rock_points, spec.rock_cases, settings, source, exec, pos);
        return pos;
    }

    /// Evaluates points (each: overrides, stage, candidate, parameters) at `energies`, replaying those the
    /// history has. Returns their records in order.
    struct Request {
        std::vector<std::string> overrides;
        std::string candidate;
        std::vector<double> parameters;
    };
    std::vector<EvaluationRecord> evaluate(const std::vector<Request>& reqs, const std::string& stage,
                                           const std::vector<std::size_t>& energies,
                                           std::vector<PointOutcome>* outcomes = nullptr) {
        std::vector<EvaluationRecord> out(reqs.size());
        std::vector<std::vector<std::string>> todo;
        std::vector<std::size_t> todo_index;
        for (std::size_t i = 0; i < reqs.size(); ++i) {
            const std::string key = join_overrides(reqs[i].overrides);
            if (const EvaluationRecord* r = history.find(stage, key)) {
                out[i] = *r;
                log(fmt::format("  [{}] evaluation {} replayed (in the history): objective {:.4f}", stage,
                                r->evaluation, r->objective));
            } else {
                todo.push_back(reqs[i].overrides);
                todo_index.push_back(i);
            }
        }
        if (todo.empty()) return out;
        std::vector<double> es;
        for (std::size_t k : energies) es.push_back(plan.energies[k]);
        std::vector<PointOutcome> pos;
        auto add_record = [&](std::size_t t, std::optional<double> elapsed) {
            const Request& rq = reqs[todo_index[t]];
            EvaluationRecord r =
                record(pos[t], energies, stage, rq.candidate, rq.parameters, join_overrides(rq.overrides));
            r.evaluation = history.next_evaluation();
            history.add(r);
            if (hooks.recorded) hooks.recorded(history);
            std::string params;
            for (std::size_t k = 0; k < r.parameters.size(); ++k)
                params += fmt::format(" {}={:.5g}", spec.parameters[k].key, r.parameters[k]);
            const std::string took =
                elapsed ? fmt::format("{:.1f} s of jobs, {:.1f} s elapsed", r.wall_seconds, *elapsed)
                        : fmt::format("{:.1f} s of jobs", r.wall_seconds);
            log(fmt::format("  [{}] evaluation {}{}{}: objective {:.4f} ({}, {})", stage, r.evaluation,
                            r.candidate.empty() ? "" : " " + r.candidate, params, r.objective, r.status,
                            took));
            out[todo_index[t]] = std::move(r);
        };
        if (exec.size() == 1) {
            // One process: point by point, each recorded as soon as it is done (an interruption loses only
            // the point in progress). The jobs and their results are those of the batch.
            for (std::size_t t = 0; t < todo.size(); ++t) {
                const auto t0 = std::chrono::steady_clock::now();
                pos.push_back(points_outcome({todo[t]}, es).front());
                add_record(t, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
                if (hooks.may_stop) hooks.may_stop();
            }
        } else {
            pos = points_outcome(todo, es);
            for (std::size_t t = 0; t < todo.size(); ++t) add_record(t, std::nullopt);
            if (hooks.may_stop) hooks.may_stop();
        }
        if (outcomes) {
            outcomes->assign(reqs.size(), PointOutcome{});
            for (std::size_t t = 0; t < todo.size(); ++t) (*outcomes)[todo_index[t]] = pos[t];
        }
        return out;
    }
};

std::vector<std::size_t> with(std::vector<std::size_t> v, std::optional<std::size_t> extra) {
    if (extra && std::find(v.begin(), v.end(), *extra) == v.end()) v.push_back(*extra);
    return v;
}

/// Stage 1's results: kept (status ok, largest fragment in the class), the kept candidate with the lowest
/// objective as chosen, else the nearest to the class (none_kept).
void choose_candidate(const Driver& d, CalibrationOutcome& out) {
    const CalibrationSpec& spec = d.spec;
    const std::size_t se = *d.plan.screening;
    double best = std::numeric_limits<double>::infinity();
    double nearest = std::numeric_limits<double>::infinity();
    std::optional<std::size_t> nearest_index;
    for (std::size_t i = 0; i < out.screening.size(); ++i) {
        const EvaluationRecord& r = out.screening[i];
        const std::optional<double> L = r.largest[se];
        const bool keep =
            r.status == "ok" && L && *L >= spec.screening.class_lo && *L < spec.screening.class_hi;
        out.kept.push_back(keep);
        if (keep && r.objective < best) {
            best = r.objective;
            out.chosen = i;
        }
        if (r.status == "ok" && L) {
            const double dist = *L < spec.screening.class_lo
                                    ? std::log(spec.screening.class_lo / *L)
                                    : std::log(*L / std::min(*L, spec.screening.class_hi));
            if (dist < nearest) {
                nearest = dist;
                nearest_index = i;
            }
        }
        d.log(fmt::format("  candidate {}: largest fragment {} mm -> {}", r.candidate,
                          L ? fmt::format("{:.2f}", *L * 1e3) : std::string("n/a"),
                          keep ? "kept" : "dropped"));
    }
    if (!out.chosen) {
        out.none_kept = true;
        out.chosen = nearest_index;
        if (out.chosen)
            d.log("  no candidate in the class: stage 2 builds on the nearest, " +
                  spec.screening.candidates[*out.chosen].name);
    }
}

/// The point stage 2 builds on: the base overrides and the chosen candidate's.
struct Stage2Base {
    std::vector<std::string> overrides;
    std::string candidate;
};

/// Stage 1: screening, all candidates in one batch (parallel across ranks).
void run_screening(Driver& d, Stage2Base& base, CalibrationOutcome& out) {
    const CalibrationSpec& spec = d.spec;
    d.log(fmt::format(
        "stage 1: screening {} candidate(s), keep a largest fragment in [{:.2f}, {}) mm at {:.2f} kWh/t",
        spec.screening.candidates.size(), spec.screening.class_lo * 1e3,
        std::isinf(spec.screening.class_hi) ? std::string("inf")
                                            : fmt::format("{:.2f}", spec.screening.class_hi * 1e3),
        spec.screening.energy / 3600.0));
    std::vector<Driver::Request> reqs;
    for (const ScreeningCandidate& c : spec.screening.candidates) {
        std::vector<std::string> ov = base.overrides;
        ov.insert(ov.end(), c.overrides.begin(), c.overrides.end());
        reqs.push_back({ov, c.name, {}});
    }
    out.screening = d.evaluate(reqs, "screening", with(d.plan.fit, d.plan.screening));
    choose_candidate(d, out);
    if (out.chosen) {
        const auto& c = spec.screening.candidates[*out.chosen];
        base.overrides.insert(base.overrides.end(), c.overrides.begin(), c.overrides.end());
        base.candidate = c.name;
    }
}

Driver::Request stage2_request(const CalibrationSpec& spec, const Stage2Base& base,
                               const std::vector<double>& values) {
    std::vector<std::string> ov = base.overrides;
    for (std::size_t k = 0; k < values.size(); ++k)
        ov.push_back(parameter_override(spec.parameters[k], values[k]));
    return Driver::Request{ov, base.candidate, values};
}

/// Stage 2 as a sweep: all points in one batch.
std::vector<EvaluationRecord> run_sweep(Driver& d, const Stage2Base& base, CalibrationOutcome& out) {
    const CalibrationSpec& spec = d.spec;
    d.log(fmt::format("stage 2: sweep of {} point(s)", spec.sweep_points.size()));
    std::vector<Driver::Request> reqs;
    for (const auto& p : spec.sweep_points) reqs.push_back(stage2_request(spec, base, p));
    std::vector<EvaluationRecord> stage2 = d.evaluate(reqs, "sweep", d.plan.fit);
    out.stop_reason = "sweep done";
    return stage2;
}

/// Stage 2 with GP_EI: the design and every round are one batch of evaluations.
std::vector<EvaluationRecord> run_gp_ei(Driver& d, const Stage2Base& base, CalibrationOutcome& out) {
    const CalibrationSpec& spec = d.spec;
    const OptimiseSpec& o = spec.optimise;
    std::vector<EvaluationRecord> stage2;
    d.log(fmt::format(
        "stage 2: GP_EI on {} parameter(s), a design of {} point(s), batches of {}, at most {} "
        "evaluations",
        spec.parameters.size(), gp_initial_points(o, spec.parameters.size()), o.batch, o.max_evaluations));
    double computing = 0.0;  // wall s computing (not replaying) since this run started or resumed
    const auto objective =
        [&](const std::vector<std::vector<double>>& us) -> std::optional<std::vector<double>> {
        std::vector<Driver::Request> reqs;
        bool fresh = false;
        for (const auto& u : us) {
            std::vector<double> values;
            for (std::size_t k = 0; k < u.size(); ++k) values.push_back(from_unit(spec.parameters[k], u[k]));
            reqs.push_back(stage2_request(spec, base, values));
            fresh = fresh || !d.history.find("optimise", join_overrides(reqs.back().overrides));
        }
        if (fresh) {
            // Rank 0's clock decides, so every rank stops at the same batch.
            const bool over = o.max_wall_time > 0.0 && computing >= o.max_wall_time;
            if (d.exec.broadcast(over ? "1" : "0") == "1") return std::nullopt;
        }
        const auto t0 = std::chrono::steady_clock::now();
        const std::vector<EvaluationRecord> rs = d.evaluate(reqs, "optimise", d.plan.fit);
        computing += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::vector<double> ys;
        for (const EvaluationRecord& r : rs) {
            stage2.push_back(r);
            ys.push_back(r.objective);
        }
        return ys;
    };
    const auto report = [&](const GpEiRound& r) {
        d.log(fmt::format(
            "  [gp] round {}: best posterior mean {:.4f} +- {:.4f} (evaluation {}; {} point(s) so far), "
            "largest expected improvement {:.4g}, {} of {} round(s) below {:g}{}",
            r.round + 1, r.best_mean, r.best_sd, stage2[r.best].evaluation, r.evaluated, r.max_ei,
            r.rounds_below, std::max(o.patience, 1), o.ei_tolerance, r.stops ? ": stop" : ""));
    };
    const GpEiOutcome go = minimise_gp_ei(o, spec.parameters.size(), objective, report);
    out.stop_reason = go.stop_reason;
    out.optimiser_calls = static_cast<int>(go.u.size());
    if (!go.u.empty()) {
        out.gp = CalibrationOutcome::GpSummary{go.best_mean, go.best_sd, go.hyper, go.max_ei};
        // The answer first: with GP_EI choose_best takes stage 2's first record.
        std::rotate(stage2.begin(), stage2.begin() + static_cast<std::ptrdiff_t>(go.best),
                    stage2.begin() + static_cast<std::ptrdiff_t>(go.best) + 1);
        d.log(fmt::format("  GP_EI: best posterior mean {:.4f} +- {:.4f} at evaluation {} (observed {:.4f})",
                          go.best_mean, go.best_sd, stage2.front().evaluation, stage2.front().objective));
    }
    return stage2;
}

/// Stage 2 with the optimiser (one evaluation at a time; its jobs in parallel), then the optional polish
/// from its best point.
std::vector<EvaluationRecord> run_optimise(Driver& d, const Stage2Base& base, CalibrationOutcome& out) {
    const CalibrationSpec& spec = d.spec;
    if (spec.optimise.algorithm == Optimiser::gp_ei) return run_gp_ei(d, base, out);
    std::vector<EvaluationRecord> stage2;
    d.log(fmt::format("stage 2: {} on {} parameter(s), at most {} evaluations",
                      optimiser_name(spec.optimise.algorithm), spec.parameters.size(),
                      spec.optimise.max_evaluations));
    std::vector<double> u0;
    for (const CalibrationParameter& p : spec.parameters) u0.push_back(to_unit(p, p.start));
    double computing = 0.0;  // wall s computing (not replaying) since this run started or resumed
    std::string stage = "optimise";
    const auto objective = [&](const std::vector<double>& u) -> std::optional<double> {
        std::vector<double> values;
        for (std::size_t k = 0; k < u.size(); ++k) values.push_back(from_unit(spec.parameters[k], u[k]));
        const Driver::Request rq = stage2_request(spec, base, values);
        const std::string key = join_overrides(rq.overrides);
        if (stage == "polish")
            if (const EvaluationRecord* r = d.history.find("optimise", key)) {
                d.log(
                    fmt::format("  [polish] the point of evaluation {} (first optimiser): "
                                "objective {:.4f}",
                                r->evaluation, r->objective));
                return r->objective;
            }
        if (!d.history.find(stage, key)) {
            // Rank 0's clock decides, so every rank stops at the same evaluation.
            const bool over = spec.optimise.max_wall_time > 0.0 && computing >= spec.optimise.max_wall_time;
            if (d.exec.broadcast(over ? "1" : "0") == "1") return std::nullopt;
        }
        const auto t0 = std::chrono::steady_clock::now();
        EvaluationRecord r = d.evaluate({rq}, stage, d.plan.fit).front();
        computing += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        stage2.push_back(r);
        return r.objective;
    };
    const OptimiserOutcome oo = minimise(spec.optimise, u0, objective);
    out.stop_reason = oo.stop_reason;
    out.optimiser_calls = oo.calls;
    if (spec.optimise.polish && oo.stop_reason != "wall-time budget reached" && !oo.u.empty()) {
        OptimiseSpec local = spec.optimise;
        local.algorithm = *spec.optimise.polish;
        local.max_evaluations = spec.optimise.polish_max_evaluations;
        local.initial_step = spec.optimise.polish_initial_step;
        d.log(fmt::format("stage 2, polish: {} from the best point, at most {} evaluations",
                          optimiser_name(local.algorithm), local.max_evaluations));
        stage = "polish";
        const OptimiserOutcome po = minimise(local, oo.u, objective);
        out.polish_stop_reason = po.stop_reason;
        out.polish_calls = po.calls;
    }
    return stage2;
}

/// The best point: lowest objective of stage 2 (first one on ties; with GP_EI the first record, which
/// run_gp_ei made the one of smallest posterior mean), else stage 1's chosen candidate;
/// and its overrides.
void choose_best(const CalibrationSpec& spec, const std::vector<EvaluationRecord>& stage2,
                 const Stage2Base& base, CalibrationOutcome& out) {
    if (!stage2.empty()) {
        out.best = stage2.front();
        if (!out.gp)
            for (const auto& r : stage2)
                if (r.objective < out.best.objective) out.best = r;
    } else if (out.chosen) {
        out.best = out.screening[*out.chosen];
    } else {
        out.best.key = join_overrides(base.overrides);
    }
    out.best_overrides = base.overrides;
    for (std::size_t k = 0; k < out.best.parameters.size(); ++k)
        out.best_overrides.push_back(parameter_override(spec.parameters[k], out.best.parameters[k]));
}

}  // namespace

CalibrationOutcome run_calibration(const CalibrationSpec& spec, const CaseSource& source,
                                   const PsdTable& measured, int threads, Executor& exec, History& history,
                                   const CalibrationHooks& hooks) {
    Driver d{spec, source, measured, exec, history, hooks, plan_calibration(spec), {}};
    d.settings.replicates = spec.replicates;
    d.settings.seed = spec.seed;
    d.settings.threads = threads;
    // Lump r's packing serves every energy and point (and a rock case's every point).
    d.settings.packings = std::make_shared<PackingCache>(
        std::max<std::size_t>(64, static_cast<std::size_t>(spec.replicates) + spec.rock_cases.size()));
    d.settings.poll = hooks.poll;
    CalibrationOutcome out;
    out.plan = d.plan;

    Stage2Base base{spec.base_overrides, {}};
    if (!spec.screening.candidates.empty()) run_screening(d, base, out);
    std::vector<EvaluationRecord> stage2;
    if (!spec.parameters.empty() && spec.mode == CalibrationMode::sweep)
        stage2 = run_sweep(d, base, out);
    else if (!spec.parameters.empty())
        stage2 = run_optimise(d, base, out);
    choose_best(spec, stage2, base, out);

    // Without a drop weight case the best point's record is final: its rock runs would repeat bit for bit.
    if (spec.base_case.empty()) {
        d.log("final: the best point's rock results (no drop weight case to run at other energies)");
        out.final_record = out.best;
        return out;
    }
    // The best point at every energy: the hold-out score and the t10 values for A, b.
    std::vector<std::size_t> all;
    for (std::size_t k = 0; k < d.plan.energies.size(); ++k) all.push_back(k);
    d.log("final: the best point at every energy");
    out.final_record = d.evaluate({{out.best_overrides, out.best.candidate, out.best.parameters}}, "final",
                                  all, &out.final_outcome)
                           .front();
    return out;
}

}  // namespace ob
