#!/usr/bin/env bash
# Runs each libFuzzer target (fuzz/), both at once, for a bounded time from a seed corpus made of examples/*/*.toml and
# ../shared/data (TOML for the case reader, CSV for the CSV reader). Fails on the first crash, sanitizer
# finding, leak, timeout (> 10 s for one input) or out-of-memory, leaving the input in
# BUILD/fuzz/run/artifacts/ (reproduce: BUILD/fuzz/fuzz_<target> ARTIFACT).
# Usage: bash tools/fuzz.sh [seconds per target, default 60] [build dir, default build/asan]
# The targets are built by the asan preset (cmake --preset asan && cmake --build --preset asan).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
build="$(cd "${2:-build/asan}" && pwd)"
root="$(pwd)"
shared="$(cd .. && pwd)/shared/data"
run="$build/fuzz/run"
rm -rf "$run"
mkdir -p "$run/artifacts" "$run/case_config" "$run/csv"
cp examples/*/*.toml "$run/case_config/"
[ -f "$shared/paper_model.toml" ] && cp "$shared/paper_model.toml" "$run/case_config/"
cp "$shared"/*.csv "$run/csv/"

# The two targets run at the same time (one core each), then report in a fixed order.
fuzz_one() {
  local target=$1 dict="fuzz/toml.dict"
  [ "$target" = csv ] && dict="fuzz/csv.dict"
  # The corpus directory grows with the inputs that add coverage (a scratch copy; the seeds stay put).
  # The case reader resolves relative paths from the working directory: run beside the drop weight
  # examples so that their "../../../shared/data" tables are found and read.
  (cd examples/drop_weight && ASAN_OPTIONS="detect_leaks=1:abort_on_error=1" UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" \
     "$build/fuzz/fuzz_$target" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=8192 \
       -dict="$root/$dict" -artifact_prefix="$run/artifacts/${target}-" -print_final_stats=1 \
       "$run/$target" >"$run/$target.log" 2>&1)
  echo $? >"$run/$target.rc"
}
targets="case_config csv"
for target in $targets; do fuzz_one "$target" & done
wait

status=0
for target in $targets; do
  log="$run/$target.log"
  if [ "$(cat "$run/$target.rc")" = 0 ]; then
    execs="$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")"
    echo "fuzz_$target: ${seconds} s, ${execs:-?} inputs, corpus $(ls "$run/$target" | wc -l) files, no finding"
  else
    echo "fuzz_$target: FAILED (log $log):"
    tail -n 40 "$log"
    ls "$run/artifacts"
    status=1
  fi
done
exit "$status"
