#!/usr/bin/env bash
# Set-up + build + the main job: the seed paper's drop weight test (examples/drop_weight/paper_dwt.toml):
# the 40 x 40 x 39 mm bonded specimen hit at 0.10 / 0.25 / 1.00 kWh/t, fragments sieved and scored
# against the measured Table 2, printed like the paper's Table 6 with the paper's own scores beside ours.
# Outputs (summary.json, psd.csv, psd_plot.png, fragments, ParaView frames) go to out/paper_dwt/.
# It builds the plain release preset (build/release); OREBREAK_PGO=1 builds and runs the profile-guided
# build instead (tools/build_pgo.sh, build/pgo: a second full build when src/ changed; the same results).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
if [ "${OREBREAK_PGO:-0}" = "1" ]; then
    bash tools/build_pgo.sh --target orebreak
    exe=./build/pgo/src/orebreak
else
    cmake --preset release
    cmake --build --preset release --target orebreak
    exe=./build/release/src/orebreak
fi
"$exe" run examples/drop_weight/paper_dwt.toml --out out/paper_dwt --overwrite "$@"
