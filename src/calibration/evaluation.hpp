#pragma once
// One calibration evaluation: a point (a list of case overrides) run at some energies with N replicates,
// its fragments pooled per energy and sieved, and the paper score against the measured PSD.
//
// Jobs: with a specimen built from the case's recipe, one job per (point, energy, replicate); replicate r
// is built with specimen seed s0 + r (s0 the case's seed or the calibration's `seed`), exactly as
// run_drop_weight builds its r-th replicate, so the same seeds are used at every point (common random
// numbers: differences between points are the parameters', not the seeds'). With a prebuilt specimen
// (drop_weight.specimen_dir) replicate r > 0 is a rotation seeded by r inside run_drop_weight, so the job
// is (point, energy) with all replicates. Pooling concatenates the replicates' fragments in replicate
// order and sieves them once, as run_drop_weight does: the pooled PSD is the same as `orebreak run`'s.
#include "analysis/psd.hpp"
#include "analysis/score.hpp"
#include "calibration/calibration_spec.hpp"
#include "calibration/executor.hpp"
#include "scenario/case_spec.hpp"
#include "scenario/specimen.hpp"

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace ob {

/// How the calibration gets its cases: the config layer's load_case (overrides applied) and its specimen
/// reader, injected so the calibration does not depend on io.
struct CaseSource {
    std::function<CaseSpec(const std::vector<std::string>& overrides)> load;
    std::function<Specimen(const CaseSpec& spec, const MaterialTable& mt)> prebuilt;  ///< reads specimen_dir
    /// Loads another case file (a rock test case) with overrides.
    std::function<CaseSpec(const std::string& file, const std::vector<std::string>& overrides)> load_file;
};

struct EnergyOutcome {
    double energy = 0.0;  ///< J/kg, the case test's nominal specific energy
    std::string label;    ///< the case test's label, e.g. "0.10"
    Psd pooled;
    std::vector<Psd> per_replicate;
    std::optional<double> t10;    ///< %, of the pooled PSD relative to the case's original size
    std::optional<double> score;  ///< paper score (percentage points) when the measured table has the energy
    std::optional<double> passing_score;  ///< passing score (pp), also needs every measured sieve simulated
};

/// What a rock test case of a point reported (nullopt: not defined, e.g. no peak before the run ended, or
/// a quantity the other test reports). SI: Pa, Poisson's ratio 1.
struct RockResult {
    std::optional<double> youngs_modulus;      ///< on the platen strain
    std::optional<double> youngs_modulus_mid;  ///< on the middle third's axial strain
    std::optional<double> poisson_ratio, ucs, bts;
};

struct PointOutcome {
    bool ok = true;
    std::string message;                  ///< why it failed (numerical failure or unstable step)
    std::vector<EnergyOutcome> energies;  ///< in the order asked
    std::vector<RockResult> rock;         ///< per rock case (evaluate_rock_cases)
    double wall_seconds = 0.0;            ///< sum over its jobs (CPU-side cost of the point)
};

struct EvaluationSettings {
    int replicates = 1;
    std::optional<std::uint64_t> seed;
    int threads =
        1;  ///< OpenMP threads of a rank, shared by the jobs it runs at once (Executor::side_by_side)
    /// The lumps' packings kept across jobs and points (null: each job packs its lump); the same bits.
    std::shared_ptr<PackingCache> packings;
    /// Called after every simulated step; it may throw Interrupted to abandon the evaluation (a signal):
    /// the exception passes through evaluate_points untouched.
    std::function<void()> poll;
};

/// Indices of the case's tests whose nominal energy is `energies` (relative 1e-6); nullopt for a missing one.
std::vector<std::optional<std::size_t>> match_tests(const CaseSpec& spec,
                                                    const std::vector<double>& energies);

/// Runs every point at every energy (all their jobs in one batch on `exec`) and scores them against
/// `measured`. Numerical failures make that point !ok; other errors propagate (on every rank).
std::vector<PointOutcome> evaluate_points(const std::vector<std::vector<std::string>>& points,
                                          const std::vector<double>& energies,
                                          const EvaluationSettings& settings, const CaseSource& source,
                                          const PsdTable& measured, Executor& exec);

/// Runs every rock case at every point (one job per (point, case), all in one batch on `exec`): case c of
/// point p is `rock_cases[c]` loaded with its own overrides, then `points[p]`. Fills each outcome's `rock`
/// and adds the jobs' wall time; a numerical failure makes that point !ok. `outcomes` has one per point.
void evaluate_rock_cases(const std::vector<std::vector<std::string>>& points,
                         const std::vector<RockCase>& rock_cases, const EvaluationSettings& settings,
                         const CaseSource& source, Executor& exec, std::vector<PointOutcome>& outcomes);

}  // namespace ob
