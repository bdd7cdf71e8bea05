#!/usr/bin/env bash
# The engine's speed guard: the peer block (bench_peer's PeerBlock, 6,000 spheres) of a baseline build
# against a candidate build, side by side, interleaved. Each round runs every case and thread count once
# per binary, the two binaries in alternating order (ABBA), so slow drifts of the machine's speed cancel;
# the figure per case is the median over the rounds of candidate / baseline particle-steps per second.
# A change to the engine must keep every figure at 0.97 or above (docs/performance.md).
#
#   tools/peer_guard.sh BASELINE_BUILD CANDIDATE_BUILD [ROUNDS] [THREADS...]
#   tools/peer_guard.sh /work/old/build/release build/release 5 1 2
#
# BUILD is a build directory holding bench/bench_peer (each binary finds its peer case in its own source
# tree). Run it on an otherwise idle machine: two-thread figures are meaningless beside another job.
set -euo pipefail

if [ $# -lt 2 ]; then
  sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//'
  exit 2
fi
baseline=$1
candidate=$2
rounds=${3:-5}
shift $(( $# >= 3 ? 3 : 2 ))
threads=("$@")
[ ${#threads[@]} -eq 0 ] && threads=(1 2)

for b in "$baseline" "$candidate"; do
  if [ ! -x "$b/bench/bench_peer" ]; then
    echo "peer_guard: $b/bench/bench_peer not found (build the bench_peer target there)" >&2
    exit 2
  fi
done

results=$(mktemp -d)
trap 'rm -rf "$results"' EXIT

rate() {  # binary case threads -> particle-steps per second
  "$1/bench/bench_peer" --benchmark_filter="PeerBlock/$2/1/$3/" --benchmark_format=json 2>/dev/null |
    /usr/bin/python3 -c 'import json,sys; print(json.load(sys.stdin)["benchmarks"][0]["items_per_second"])'
}

for r in $(seq 1 "$rounds"); do
  for t in "${threads[@]}"; do
    for c in bonded hertz; do
      if [ $((r % 2)) -eq 1 ]; then order=(baseline candidate); else order=(candidate baseline); fi
      for which in "${order[@]}"; do
        dir=$baseline
        [ "$which" = candidate ] && dir=$candidate
        v=$(rate "$dir" "$c" "$t")
        echo "$c $t $which $r $v" >> "$results/rates"
        printf 'round %d %-6s %d thread(s) %-9s %.4g particle-steps/s\n' "$r" "$c" "$t" "$which" "$v"
      done
    done
  done
done

/usr/bin/python3 - "$results/rates" <<'EOF'
import statistics, sys
from collections import defaultdict
rates = defaultdict(dict)
for line in open(sys.argv[1]):
    case, threads, which, rnd, value = line.split()
    rates[(case, int(threads))].setdefault(rnd, {})[which] = float(value)
worst = None
for (case, threads), rounds in sorted(rates.items()):
    ratios = [r["candidate"] / r["baseline"] for r in rounds.values() if len(r) == 2]
    med = statistics.median(ratios)
    worst = med if worst is None else min(worst, med)
    print(f"{case:6s} {threads} thread(s): candidate / baseline median {med:.3f} over {len(ratios)} rounds "
          f"(range {min(ratios):.3f}-{max(ratios):.3f})")
print(f"guard (>= 0.97): {'met' if worst >= 0.97 else 'NOT met'}, worst {worst:.3f}")
EOF
