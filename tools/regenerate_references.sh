#!/usr/bin/env bash
# Regenerates the stored regression references (tests/regression/data/) from the current build.
# Run after an intended change of the physics or the pipeline, and say why in the commit message.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)" --target test_drop_weight_reference
OREBREAK_REGENERATE=1 build/release/tests/test_drop_weight_reference
git --no-pager diff --stat -- tests/regression/data || true
