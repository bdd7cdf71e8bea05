#!/usr/bin/env bash
# Set-up + build + the main job: the seed paper's drop weight test (examples/drop_weight/paper_dwt.toml):
# the 40 x 40 x 39 mm bonded specimen hit at 0.10 / 0.25 / 1.00 kWh/t, fragments sieved and scored
# against the measured Table 2, printed like the paper's Table 6 with the paper's own scores beside ours.
# Outputs (summary.json, psd.csv, psd_plot.png, fragments, ParaView frames) go to out/paper_dwt/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
bash tools/build_release.sh --target orebreak  # the release preset with profile-guided optimisation
./build/release/src/orebreak run examples/drop_weight/paper_dwt.toml --out out/paper_dwt --overwrite "$@"
