#!/usr/bin/env bash
# Speed of one case shared by MPI ranks against the same case on one rank with threads, side by
# side in one run (issue 24): for each repeat, 1 rank x T threads ("alone") then R ranks x 1
# thread ("shared"), both through tests/mpi/mpi_bitwise --time (the engine's own stepping, no
# output), alternating so that a change in the machine's load hits both; --bind-to none: Open
# MPI would bind a lone rank to one core, leaving its threads one core. Prints each run's JSON
# line, then the medians of particle-steps/s and their ratio shared / alone.
# Usage: perf/mpi_speed.sh [BUILD] [REPEATS] [CASE] [STEPS] [RANKS]
#   defaults: build/none 5 perf/cases/bed_50k.toml (needs ../shared/beds) 2000 2 (T = RANKS)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/none} repeats=${2:-5} case_file=${3:-perf/cases/bed_50k.toml} steps=${4:-2000}
ranks=${5:-2}
program="$build/tests/mpi_bitwise"
[ -x "$program" ] || { echo "mpi_speed: $program not found (an ODEM_MPI build with tests)" >&2; exit 2; }
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
lines=$(mktemp)
trap 'rm -f "$lines"' EXIT
for _ in $(seq "$repeats"); do
  OMP_NUM_THREADS=$ranks mpirun --bind-to none -np 1 "$program" --case "$case_file" --steps "$steps" --time alone | tee -a "$lines"
  OMP_NUM_THREADS=1 mpirun --bind-to none --oversubscribe -np "$ranks" "$program" --case "$case_file" --steps "$steps" --time shared | tee -a "$lines"
done
/usr/bin/python3 - "$lines" <<'PY'
import json, statistics, sys
runs = [json.loads(l) for l in open(sys.argv[1]) if l.startswith("{")]
median = {k: statistics.median(r["particle_steps_per_second"] for r in runs if r["run"] == k) for k in ("alone", "shared")}
halo = statistics.median(r["halo_seconds_max"] / r["seconds"] for r in runs if r["run"] == "shared")
print(f"median particle-steps/s: alone {median['alone']:.4g}, shared {median['shared']:.4g}; "
      f"shared / alone = {median['shared'] / median['alone']:.3f}; halo exchange {100 * halo:.1f} % of the shared run's time")
PY
