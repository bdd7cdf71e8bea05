#!/usr/bin/env bash
# Set-up + build + the whole default test suite (everything except the opt-in `validation` label), then
# the robustness stage: the `unit` and `physics` labels again under AddressSanitizer + UndefinedBehavior-
# Sanitizer (clang, preset `asan`, every finding fatal) and each libFuzzer target for 60 s, the two
# at once (tools/fuzz.sh). OREBREAK_SANITIZERS=0 skips the robustness stage (quick local runs).
# First it checks that the C++ sources are as clang-format writes them with .clang-format
# (tools/check_format.sh; OREBREAK_FORMAT_CHECK=0 skips it).
# Usage: bash tools/test.sh [extra ctest arguments, for the release tests]
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
if [ "${OREBREAK_FORMAT_CHECK:-1}" = "1" ]; then bash tools/check_format.sh; fi
# The plain release preset (profile-guided builds are opt-in: tools/build_pgo.sh). The build fails on an
# include of a module above the including one (tools/check_includes.sh).
cmake --preset release
cmake --build --preset release
mkdir -p build
ctest --preset release -j "$(nproc)" --label-exclude validation "$@" | tee build/test_release.log
if [ "${OREBREAK_SANITIZERS:-1}" = "0" ]; then exit 0; fi

cmake --preset asan >/dev/null
cmake --build --preset asan -j "$(nproc)"
ctest --preset asan -j "$(nproc)" | tee build/test_asan.log
bash tools/fuzz.sh 60 | tee build/test_fuzz.log

echo
echo "== summary =="
echo "release:             $(grep -E 'tests passed' build/test_release.log)"
echo "asan (unit+physics): $(grep -E 'tests passed' build/test_asan.log)"
cat build/test_fuzz.log
