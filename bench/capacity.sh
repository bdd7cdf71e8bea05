#!/usr/bin/env bash
# The 2-thread speed-up of a case against what this machine's two cores can do for it.
#
#   bash bench/capacity.sh [case.toml] [steps] [repeats] [orebreak binary]
#   (a case whose scenario has a `steps` key: the wall_press peer cases)
#   (defaults: bench/peer_case/bonded.toml, 2000 steps, 3 repeats, build/release/src/orebreak)
#
# Each repeat runs, one after the other:
#   - a 1-thread run pinned to CPU 0 and one pinned to CPU 1 (a VM's two cores need not be equally fast);
#   - the same two at the same time, still pinned (the machine's capacity for two independent jobs: on a VM
#     two busy cores can each run slower than one alone);
#   - the same two at the same time unpinned (the scheduler free to move them);
#   - a 2-thread run and a 1-thread run, unpinned, as a user runs them.
# It prints the medians of the particle-steps/s and
#   speed-up   = 2 threads / 1 thread
#   efficiency = 2 threads / capacity (the sum of the two simultaneous pinned 1-thread runs)
# so that a speed-up below 2 can be told apart into what the machine lacks and what the code loses. Run it
# on an otherwise idle machine. Without taskset (util-linux) the pinned rows are left out.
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

rate() {  # rate <threads> <out dir> [cpu]: the RESULT line's particle-steps/s
    local v pin=()
    [[ -n ${3:-} ]] && pin=(taskset -c "$3")
    v=$(OMP_NUM_THREADS=$1 "${pin[@]}" "$bin" run "$case_file" --out "$2" --overwrite --set "$scenario.steps=$steps" 2>"$2.err" |
        awk '/^RESULT/ {print $NF}') || true
    [[ -n $v ]] || { echo "capacity.sh: the run printed no RESULT line:" >&2; cat "$2.err" >&2; exit 2; }
    echo "$v"
}
sum() { python3 -c "import sys; print(float(sys.argv[1]) + float(sys.argv[2]))" "$(cat "$1")" "$(cat "$2")"; }

pinned=0
command -v taskset >/dev/null && [[ $(nproc) -ge 2 ]] && pinned=1
for r in $(seq "$repeats"); do
    if [[ $pinned == 1 ]]; then
        echo "cpu0 $(rate 1 "$tmp/e" 0)" >> "$tmp/all"
        echo "cpu1 $(rate 1 "$tmp/f" 1)" >> "$tmp/all"
        rate 1 "$tmp/a" 0 > "$tmp/pa" &
        rate 1 "$tmp/b" 1 > "$tmp/pb"
        wait $!
        echo "capacity $(sum "$tmp/pa" "$tmp/pb")" >> "$tmp/all"
    fi
    rate 1 "$tmp/a" > "$tmp/pa" &
    rate 1 "$tmp/b" > "$tmp/pb"
    wait $!
    echo "unpinned $(sum "$tmp/pa" "$tmp/pb")" >> "$tmp/all"
    echo "two $(rate 2 "$tmp/c")" >> "$tmp/all"
    echo "one $(rate 1 "$tmp/d")" >> "$tmp/all"
done

python3 - "$tmp/all" "$case_file" "$steps" "$repeats" <<'EOF'
import statistics, sys
rows = [line.split() for line in open(sys.argv[1])]
keys = [k for k in ("cpu0", "cpu1", "capacity", "unpinned", "two", "one") if any(kk == k for kk, _ in rows)]
med = {k: statistics.median(float(v) for kk, v in rows if kk == k) for k in keys}
print(f"case {sys.argv[2]}, {sys.argv[3]} steps, medians of {sys.argv[4]}")
print(f"  1 thread            {med['one']:.3g} particle-steps/s")
print(f"  2 threads           {med['two']:.3g}")
print(f"  speed-up            {med['two'] / med['one']:.2f}")
if "cpu0" in med:
    print(f"  1 thread on CPU 0   {med['cpu0']:.3g}, on CPU 1 {med['cpu1']:.3g}  (CPU 1 / CPU 0 = {med['cpu1'] / med['cpu0']:.2f})")
    print(f"  capacity (pinned)   {med['capacity']:.3g}  = {med['capacity'] / max(med['cpu0'], med['cpu1']):.2f} x the faster CPU alone"
          "  (two 1-thread runs at once, one per CPU)")
print(f"  two runs unpinned   {med['unpinned']:.3g}  = {med['unpinned'] / med['one']:.2f} x 1 thread")
cap = med.get("capacity", med["unpinned"])
print(f"  efficiency          {med['two'] / cap:.2f}  (2 threads / {'pinned capacity' if 'capacity' in med else 'two runs unpinned'})")
EOF
