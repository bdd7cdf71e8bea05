#!/usr/bin/env bash
# Opt-in: a release build with GCC's profile-guided optimisation in build/pgo (the README's commands build
# the plain release preset, build/release). Two stages:
#   1. an instrumented orebreak (build/pgo-train) runs the training cases: the peer benchmark's bonded and
#      Hertz cases (bench/peer_case/, 1,000 steps) and the small drop weight example cut at 4 ms;
#   2. build/pgo is configured like the release preset plus that profile (OREBREAK_PGO_USE) and built.
# The profile (build/pgo-profile) is made again only when a file under src/ or a CMakeLists.txt changed,
# and costs a second full build then. The results are the same bits as the release preset's (same state
# hashes); the step loop is a little faster, more on Hertz than on bonded (docs/performance.md).
# Usage: bash tools/build_pgo.sh [cmake --build targets, e.g. --target orebreak]; then build/pgo/src/orebreak
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)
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
    if [ -f build/pgo/build.ninja ]; then cmake --build build/pgo --target clean >/dev/null; fi
fi
cmake -S . -B build/pgo -G Ninja -DCMAKE_BUILD_TYPE=Release -DOREBREAK_PGO_USE="$prof" >/dev/null
cmake --build build/pgo -j "$jobs" "$@"
