#!/usr/bin/env bash
# The 2-thread speed-up of a case against what this machine's two cores can do for it.
#
#   bash bench/capacity.sh [case.toml] [steps] [repeats] [orebreak binary]
#   (a case whose scenario has a `steps` key: the wall_press peer cases)
#   (defaults: bench/peer_case/bonded.toml, 2000 steps, 3 repeats, build/release/src/orebreak)
#
# Each repeat runs, one after the other: two 1-thread runs at the same time (the machine's capacity for two
# independent jobs: on a VM the two cores need not be equally fast, nor twice one core), a 2-thread run and
# a 1-thread run. It prints the medians of the particle-steps/s and
#   speed-up   = 2 threads / 1 thread
#   efficiency = 2 threads / capacity (the sum of the two simultaneous 1-thread runs)
# so that a speed-up below 2 can be told apart into what the machine lacks and what the code loses. Run it
# on an otherwise idle machine.
set -euo pipefail
cd "$(dirname "$0")/.."
case_file=${1:-bench/peer_case/bonded.toml}
steps=${2:-2000}
repeats=${3:-3}
bin=${4:-build/release/src/orebreak}
[[ -x $bin ]] || { echo "capacity.sh: no binary $bin (build it: cmake --build --preset release)" >&2; exit 2; }
[[ -f $case_file ]] || { echo "capacity.sh: no case file $case_file" >&2; exit 2; }
scenario=$(sed -n 's/^scenario *= *"\(.*\)"/\1/p' "$case_file" | head -1)
[[ -n $scenario ]] || { echo "capacity.sh: $case_file has no scenario key" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

rate() {  # rate <threads> <out dir>: the RESULT line's particle-steps/s
    local v
    v=$(OMP_NUM_THREADS=$1 "$bin" run "$case_file" --out "$2" --overwrite --set "$scenario.steps=$steps" 2>"$2.err" |
        awk '/^RESULT/ {print $NF}') || true
    [[ -n $v ]] || { echo "capacity.sh: the run printed no RESULT line:" >&2; cat "$2.err" >&2; exit 2; }
    echo "$v"
}

for r in $(seq "$repeats"); do
    rate 1 "$tmp/a" > "$tmp/pa" &
    rate 1 "$tmp/b" > "$tmp/pb"
    wait $!
    echo "capacity $(( $(printf '%.0f' "$(cat "$tmp/pa")") + $(printf '%.0f' "$(cat "$tmp/pb")") ))" >> "$tmp/all"
    echo "two $(rate 2 "$tmp/c")" >> "$tmp/all"
    echo "one $(rate 1 "$tmp/d")" >> "$tmp/all"
done

python3 - "$tmp/all" "$case_file" "$steps" "$repeats" <<'EOF'
import statistics, sys
rows = [line.split() for line in open(sys.argv[1])]
med = {k: statistics.median(float(v) for kk, v in rows if kk == k) for k in ("capacity", "two", "one")}
print(f"case {sys.argv[2]}, {sys.argv[3]} steps, medians of {sys.argv[4]}")
print(f"  1 thread            {med['one']:.3g} particle-steps/s")
print(f"  2 threads           {med['two']:.3g}")
print(f"  capacity (2 x 1)    {med['capacity']:.3g}")
print(f"  speed-up            {med['two'] / med['one']:.2f}")
print(f"  capacity / 1 thread {med['capacity'] / med['one']:.2f}  (what the machine gives two jobs)")
print(f"  efficiency          {med['two'] / med['capacity']:.2f}  (2 threads / capacity)")
EOF
