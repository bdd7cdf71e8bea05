#!/usr/bin/env bash
# Set-up + build + the main job. Until the drop weight test lands, the main job is the Chung & Ooi
# (2011) impact benchmark set: every example in examples/chung_ooi/ is run and its simulated values
# are printed next to the closed-form Hertz values.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)" --target orebreak
for case in examples/chung_ooi/*.toml; do
  ./build/release/src/orebreak run "$case" --out "out/chung_ooi/$(basename "$case" .toml)" --overwrite
  echo
done
