#!/usr/bin/env bash
# A 2-point sweep on the small example, serial and with `mpirun -n 2`: the histories must be identical
# except the wall-time column (each job's result depends only on its inputs, and the ranks share the jobs
# round-robin; calibration/executor.hpp). Reference: the serial run itself; tolerance: none (exact text).
# Usage: mpi_sweep.sh ORBREAK_BINARY MPIRUN SOURCE_DIR
set -euo pipefail
bin=$1 mpirun=$2 src=$3
dir=$(mktemp -d "${TMPDIR:-/tmp}/orebreak_mpi_sweep.XXXXXX")
trap 'rm -rf "$dir"' EXIT
cat > "$dir/sweep.toml" <<TOML
base_case = "$src/examples/drop_weight/small_dwt.toml"
set = ["drop_weight.max_time_s=0.0015"]
fit_energies_kwh_t = [1.00]
mode = "sweep"
[[parameters]]
key = "bonds.strength_scale"
min = 0.5
max = 2.0
log = true
[sweep]
steps = [2]
TOML
export OMP_WAIT_POLICY=PASSIVE
"$bin" calibrate "$dir/sweep.toml" --out "$dir/serial" --threads 1 > "$dir/serial.log"
as_root=()
if [ "$(id -u)" -eq 0 ]; then as_root=(--allow-run-as-root); fi
"$mpirun" -n 2 "${as_root[@]}" --oversubscribe "$bin" calibrate "$dir/sweep.toml" --out "$dir/mpi" --threads 1 \
    > "$dir/mpi.log"
grep -q "2 rank(s)" "$dir/mpi.log" || { echo "the MPI run did not use 2 ranks:"; cat "$dir/mpi.log"; exit 1; }
# Drop the wall_time_s column (the only one that may differ).
strip() {
    awk -F, 'NR == 2 { for (i = 1; i <= NF; ++i) if ($i == "wall_time_s") w = i }
             { out = ""; for (i = 1; i <= NF; ++i) if (i != w) out = out (out == "" ? "" : ",") $i; print out }' "$1"
}
if ! diff <(strip "$dir/serial/history.csv") <(strip "$dir/mpi/history.csv"); then
    echo "MPI history differs from the serial one"; exit 1
fi
rows=$(grep -c '^[0-9]' "$dir/serial/history.csv")
[ "$rows" -eq 3 ] || { echo "expected 3 evaluations (2 sweep + final), got $rows"; exit 1; }
echo "serial and 2-rank histories agree ($rows evaluations)"
