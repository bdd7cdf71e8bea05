#!/usr/bin/env bash
# The gold-ore calibration campaign (validation/gold_ore/, docs/validation.md), resumable: each finished
# evaluation is in validation/gold_ore/<run>/history.csv, and running this again replays them and goes on.
#   nohup bash tools/gold_ore_campaign.sh > validation/gold_ore/campaign.log 2>&1 &
#   bash tools/gold_ore_campaign.sh holdout          # the hold-out run (fitted on 0.10 and 1.00 kWh/t)
#   touch validation/gold_ore/campaign/stop          # stop after the evaluation in progress (exit 75)
# The hold-out run starts from the campaign's design points when it has no history of its own: the same
# Latin hypercube, whose lumps at 0.10 and 1.00 kWh/t the campaign has already run
# (tools/reuse_design_points.py).
# One process, one single-thread lump per core side by side (calibrate's default --at-once): each evaluation
# is recorded as it ends, so an interrupted campaign loses at most the evaluation in progress. On a cluster, `mpirun -n N` on the same
# command deals the 30 lumps of an evaluation (the 10 design points' 300 at once) to N ranks; the design's
# points are then recorded together when the batch ends.
set -euo pipefail
cd "$(dirname "$0")/.."
which=${1:-campaign}
case "$which" in
  campaign | holdout) ;;
  *) echo "usage: tools/gold_ore_campaign.sh [campaign|holdout]" >&2; exit 2 ;;
esac
bash tools/setup.sh
cmake --preset release > /dev/null
# Only the binary the campaign runs; the compiler's output goes to its own file, so that the campaign's log
# (committed with its history) holds the calibration alone.
build_log=build/release/campaign_build.log
if ! cmake --build --preset release --target orebreak > "$build_log" 2>&1; then
  tail -n 40 "$build_log" >&2
  echo "gold_ore_campaign: the build failed (all of its output: $build_log)" >&2
  exit 1
fi
echo "build: orebreak up to date (compiler output: $build_log)"
if [[ $which == holdout && ! -e validation/gold_ore/holdout/history.csv &&
      -e validation/gold_ore/campaign/history.csv ]]; then
  python3 tools/reuse_design_points.py validation/gold_ore/campaign.toml validation/gold_ore/campaign \
    validation/gold_ore/holdout.toml validation/gold_ore/holdout
fi
exec build/release/src/orebreak calibrate "validation/gold_ore/$which.toml" --out "validation/gold_ore/$which"
