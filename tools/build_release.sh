#!/usr/bin/env bash
# Builds the release preset (build/release) with profile-guided optimisation, GCC's two stages:
#   1. an instrumented orebreak (build/pgo-train) runs the training cases: the peer benchmark's bonded and
#      Hertz cases (bench/peer_case/, 1,000 steps) and the small drop weight example cut at 4 ms;
#   2. build/release is configured with that profile (OREBREAK_PGO_USE) and built.
# The profile (build/pgo-profile) is made again only when a file under src/ or CMakeLists.txt changed.
# The results do not change (same state hashes); the step loop is faster on both peer cases, more on
# Hertz (docs/performance.md). OREBREAK_PGO=0 builds the plain release preset instead.
# Usage: bash tools/build_release.sh [cmake --build targets, e.g. --target orebreak]
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)
if [ "${OREBREAK_PGO:-1}" = "0" ]; then
    cmake --preset release -DOREBREAK_PGO_USE= >/dev/null
    cmake --build --preset release -j "$jobs" "$@"
    exit 0
fi
prof=$PWD/build/pgo-profile
stamp=$(cat CMakeLists.txt $(find src -type f \( -name '*.cpp' -o -name '*.hpp' -o -name CMakeLists.txt \) | sort) |
        sha256sum | cut -d' ' -f1)
if [ ! -f "$prof/stamp" ] || [ "$(cat "$prof/stamp")" != "$stamp" ]; then
    echo "== profile-guided optimisation: training build (build/pgo-train) =="
    rm -rf "$prof"
    cmake -S . -B build/pgo-train -G Ninja -DCMAKE_BUILD_TYPE=Release -DOREBREAK_BUILD_TESTS=OFF \
        -DOREBREAK_BUILD_BENCH=OFF -DOREBREAK_PGO_GENERATE="$prof" >/dev/null
    cmake --build build/pgo-train -j "$jobs" --target orebreak
    train=$(mktemp -d)
    trap 'rm -rf "$train"' EXIT
    exe=build/pgo-train/src/orebreak
    for c in bonded hertz; do
        "$exe" run "bench/peer_case/$c.toml" --set wall_press.steps=1000 --threads 1 --out "$train/$c" >/dev/null
    done
    "$exe" run examples/drop_weight/small_dwt.toml --set drop_weight.max_time_s=0.004 --threads 1 \
        --out "$train/dwt" >/dev/null
    echo "$stamp" > "$prof/stamp"
    # A new profile: the objects built with the old one are stale although no flag changed.
    if [ -f build/release/build.ninja ]; then cmake --build --preset release --target clean >/dev/null; fi
fi
cmake --preset release -DOREBREAK_PGO_USE="$prof" >/dev/null
cmake --build --preset release -j "$jobs" "$@"
