#pragma once
// The calibration driver: stage 1 (screening of candidate parameter groups by the largest fragment, the
// seed paper's §4.2.2 / Table 4), stage 2 (NLopt on a declared parameter space, or a sweep over listed or
// gridded points), then the best point at every energy (fit and hold-out). docs/calibration.md.
//
// Objective of a point: J = sum_e w_e S_e over the fit energies, S_e the paper score (mean |sim % - meas %|
// over the 8 classes, analysis/score.hpp) of the pooled replicates at energy e, or with objective =
// "passing_score" the passing score (mean |sim - meas| of the % passing each measured sieve). A point that
// fails numerically gets J = failure_penalty * (sum_e w_e + sum_t w_t) (the optimiser then steers away).
//
// Rock targets (CalibrationSpec::rock_targets) add J_rock = sum_t w_t 100 ((x_t - m_t) / m_t)^2, x_t the
// point's simulated E, nu, UCS or BTS and m_t the measured value: a relative error of 10 % costs w_t, the
// same as 1 percentage point of a PSD score at weight 1. A target whose quantity is not defined at the point
// (no peak before the rock test ended) costs w_t failure_penalty. J = J_psd + J_rock; without a base case
// (no drop weight test, no measured PSD) J = J_rock.
//
// With optimise.algorithm = GP_EI (calibration/bayes_opt.hpp) stage 2 is a Bayesian optimisation; its
// design and each round are batches (in parallel across ranks), and its best point is the evaluated point
// with the smallest posterior mean of the surrogate, not the smallest (luckiest) observation.
//
// With optimise.polish, a second (local) NLopt run starts from the first one's best point: global, then
// local. Its evaluations are recorded as stage "polish"; a point the first run already evaluated is taken
// from the history, not recomputed.
//
// Every evaluation is recorded in a History. A History read back from an earlier run is a cache keyed by
// (stage, the point's overrides): evaluations found there are replayed without recomputing, and since
// NLopt is deterministic (its seed is fixed) the rerun asks for the same points in the same order, so an
// interrupted calibration resumes where it stopped. On one process the points of a batch (screening,
// sweep) are evaluated and recorded one by one, so an interruption loses at most the point in progress.
#include "calibration/calibration_spec.hpp"
#include "calibration/gaussian_process.hpp"
#include "calibration/evaluation.hpp"
#include "calibration/executor.hpp"

#include <functional>
#include <map>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace ob {

struct EvaluationRecord {
    int evaluation = 0;     ///< 1-based, in the order evaluations were first computed
    std::string stage;      ///< "screening", "optimise", "polish", "sweep" or "final"
    std::string candidate;  ///< the screening candidate (stage 1's name, or the one stage 2 builds on)
    std::vector<double> parameters;  ///< values of CalibrationSpec::parameters (empty in screening)
    /// Per energy of `CalibrationPlan::energies`: paper score (pp), largest fragment (m), t10 (%).
    std::vector<std::optional<double>> score, largest, t10;
    /// Per energy: the passing score (pp); recorded (and in history.csv) only with objective = passing_score.
    std::vector<std::optional<double>> passing;
    /// Per rock case of CalibrationSpec::rock_cases: what it reported (empty when the point failed).
    std::vector<RockResult> rock;
    double objective = 0.0;
    double wall_seconds = 0.0;  ///< summed over the evaluation's jobs
    std::string status = "ok";  ///< "ok" or "failed: <why>"
    std::string key;            ///< the point's overrides joined by ';'
};

class History {
public:
    const std::vector<EvaluationRecord>& records() const { return m_records; }
    const EvaluationRecord* find(const std::string& stage, const std::string& key) const;
    void add(EvaluationRecord r);
    int next_evaluation() const;

private:
    std::vector<EvaluationRecord> m_records;
    std::map<std::string, std::size_t> m_index;
};

/// The energies a calibration reports (fit, then hold-out, then the screening energy if it is neither), and
/// the index of each group in that list.
struct CalibrationPlan {
    std::vector<double> energies;  ///< J/kg
    std::vector<std::size_t> fit, holdout;
    std::optional<std::size_t> screening;
};
CalibrationPlan plan_calibration(const CalibrationSpec& spec);

/// The simulated value of `t` in `rock` (SI), nullopt when not defined.
std::optional<double> rock_target_value(const RockTarget& t, const std::vector<RockResult>& rock);
/// Target t's objective term: weight x 100 x (relative error)^2, or weight x penalty when not defined.
double rock_target_term(const RockTarget& t, const std::vector<RockResult>& rock, double penalty);

/// The override that sets parameter p to `value` ("key=value", 17 significant digits: exact round trip).
std::string parameter_override(const CalibrationParameter& p, double value);
std::string join_overrides(const std::vector<std::string>& overrides);

struct CalibrationOutcome {
    CalibrationPlan plan;
    std::vector<EvaluationRecord> screening;  ///< one per candidate
    std::vector<bool> kept;
    std::optional<std::size_t> chosen;  ///< the candidate stage 2 builds on
    bool none_kept = false;             ///< no candidate passed; `chosen` is the nearest to the class
    std::string stop_reason;            ///< of stage 2 (its first optimiser)
    int optimiser_calls = 0;
    std::string polish_stop_reason;  ///< of the polish (empty: none ran)
    int polish_calls = 0;
    /// With GP_EI: the final GP's posterior mean and standard deviation at the best point, its
    /// hyperparameters and each round's largest expected improvement (calibration/bayes_opt.hpp).
    struct GpSummary {
        double mean = 0.0, sd = 0.0;
        GpHyper hyper;
        std::vector<double> max_ei;
    };
    std::optional<GpSummary> gp;
    EvaluationRecord
        best;  ///< the best point of stage 2 (with GP_EI the smallest posterior mean), or stage 1's
    EvaluationRecord final_record;            ///< the best point at every energy
    std::vector<std::string> best_overrides;  ///< base + candidate + parameters
    std::vector<PointOutcome> final_outcome;  ///< the final point's PSDs (empty when replayed)
};

struct CalibrationHooks {
    /// Called (on every rank) after each new record; rank 0 writes history.csv from it.
    std::function<void(const History&)> recorded;
    /// Progress lines (rank 0 only prints).
    std::function<void(const std::string&)> log;
    /// Called after every simulated step; may throw Interrupted to abandon the evaluation in progress
    /// (EvaluationSettings::poll). The history then holds every evaluation finished before it.
    std::function<void()> poll;
    /// Called (on every rank) where the calibration can stop without losing work: after each newly
    /// recorded point on one process, after a batch's records under MPI. May throw (a stop the user asked
    /// for; the caller catches what it throws); the history then holds every evaluation finished.
    std::function<void()> may_stop;
};

/// Runs the calibration on `threads` OpenMP threads per rank (shared by the jobs a rank runs at once,
/// Executor::side_by_side). `history` holds the records of an earlier run to replay (empty for a fresh
/// run) and receives the new ones.
CalibrationOutcome run_calibration(const CalibrationSpec& spec, const CaseSource& source,
                                   const PsdTable& measured, int threads, Executor& exec, History& history,
                                   const CalibrationHooks& hooks);

}  // namespace ob
