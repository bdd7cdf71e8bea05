#!/usr/bin/env bash
# Set-up + build + the whole default test suite (everything except the opt-in `validation` label).
# Usage: bash tools/test.sh [extra ctest arguments]
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)"
ctest --preset release -j "$(nproc)" --label-exclude validation "$@"
