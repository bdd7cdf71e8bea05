#pragma once
// The console report of a drop weight run, from what its summary.json records
// (io/drop_weight_summary.hpp): a Table 6 style comparison of each scored test with the measured PSD in
// the paper's 8 classes (with more than one replicate, each class's sample standard deviation over the
// replicates), each scored test's scores, beside them the score of the case's reference PSD at the same
// energy (drop_weight.paper_psd_csv: the seed paper's own simulated PSD, its Table 6), with more than one
// replicate the band of resampled tests' scores and, on a line of its own, the floor (two resampled tests
// against each other) and whether the band's median lies within it (analysis/score_band.hpp), a line
// of the breakage parameters A, b, A·b (simulated beside measured), and one line per test over its lumps.
#include "analysis/score.hpp"
#include "io/drop_weight_summary.hpp"

#include <iosfwd>
#include <span>
#include <string>

namespace ob {

/// "drop weight test CASE: N test(s), R replicate(s) each".
std::string drop_weight_report_header(const DropWeightSummary& summary, int replicates);

/// The comparison table and the score lines of the tests that carry a score (nothing when none does).
/// `paper`: the reference PSD's scores against the same measured table (none: no "[paper: ...]").
void print_score_table(std::ostream& out, const DropWeightSummary& summary,
                       std::span<const EnergyScore> paper);

/// One line of the breakage parameters: A, b and A·b of the simulated t10 against Ecs beside the measured
/// table's, or why a side has no fit.
void print_breakage_line(std::ostream& out, const BreakageComparison& breakage);

/// Per test over its lumps: the end criterion, the energy delivered and the ledger (their worst), the
/// fastest particle, breakage and the wall time; on `err` a warning when lumps missed the end criterion.
void print_lump_lines(std::ostream& out, std::ostream& err, const DropWeightSummary& summary);

}  // namespace ob
