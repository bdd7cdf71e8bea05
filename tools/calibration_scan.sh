#!/usr/bin/env bash
# A 1-D scan of the calibration objective around a known answer (docs/calibration.md, "Noise"): the
# "measured" PSD is orebreak's own (examples/drop_weight/small_dwt.toml, 3 ms impacts) at
# bonds.strength_scale = TRUTH, and `orebreak calibrate` in sweep mode scores a list of strength scales
# against it at 1.00 kWh/t with both scores (paper and passing), REPLICATES specimens per point.
# TRUTH_SEED is the specimen seed of the truth's first replicate: 1 (the calibration's own seeds, common
# random numbers: the objective is exactly 0 at TRUTH) or another (independent specimens, as a real test).
# Prints "strength_scale paper_score passing_score" per point.
#   tools/calibration_scan.sh [--truth 0.7] [--truth-seed 1] [--replicates 2] [--points "0.5 0.6 ..."]
#                             [--out out/calibration_scan] [--bin build/release/src/orebreak]
set -euo pipefail
cd "$(dirname "$0")/.."
truth=0.7 truth_seed=1 replicates=2 out=out/calibration_scan bin=build/release/src/orebreak
points="0.5 0.55 0.6 0.62 0.65 0.66 0.68 0.7 0.72 0.74 0.75 0.78 0.8 0.85 0.9 1.0 1.2 1.4"
while [ $# -gt 0 ]; do
    case $1 in
        --truth) truth=$2; shift 2 ;;
        --truth-seed) truth_seed=$2; shift 2 ;;
        --replicates) replicates=$2; shift 2 ;;
        --points) points=$2; shift 2 ;;
        --out) out=$2; shift 2 ;;
        --bin) bin=$2; shift 2 ;;
        *) echo "unknown argument $1 (see the header of $0)" >&2; exit 2 ;;
    esac
done
mkdir -p "$out"
out=$(cd "$out" && pwd)
case_file=$PWD/examples/drop_weight/small_dwt.toml
"$bin" run "$case_file" --out "$out/truth" --overwrite --set bonds.strength_scale="$truth" \
    --set specimen.seed="$truth_seed" --set drop_weight.replicates="$replicates" \
    --set drop_weight.max_time_s=0.003 > "$out/truth.log"
# With objective = passing_score the history has both scores per point (score_E1.00 is the paper's).
{
    echo "base_case = \"$case_file\""
    echo "measured_psd_csv = \"$out/truth/psd.csv\""
    echo 'set = ["drop_weight.max_time_s=0.003"]'
    echo 'fit_energies_kwh_t = [1.00]'
    echo 'objective = "passing_score"'
    echo "replicates = $replicates"
    echo 'seed = 1'
    echo 'mode = "sweep"'
    echo '[[parameters]]'
    echo 'key = "bonds.strength_scale"'
    echo 'min = 0.1'
    echo 'max = 10.0'
    echo 'log = true'
    echo '[sweep]'
    for p in $points; do printf '[[sweep.points]]\nvalues = [%s]\n' "$p"; done
} > "$out/scan.toml"
"$bin" calibrate "$out/scan.toml" --out "$out/scan" > "$out/scan.log"
python3 - "$out/scan/history.csv" <<'PY'
import csv, sys
with open(sys.argv[1]) as f:
    rows = [r for r in csv.DictReader(l for l in f if not l.startswith("#")) if r["stage"] == "sweep"]
print("strength_scale paper_score passing_score")
for r in sorted(rows, key=lambda r: float(r["bonds.strength_scale"])):
    print(f'{float(r["bonds.strength_scale"]):.3g} {float(r["score_E1.00"]):.2f} {float(r["passing_E1.00"]):.2f}')
PY
