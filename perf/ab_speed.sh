#!/usr/bin/env bash
# The speed of two odem binaries side by side: runs A and B alternately on one case (default the
# 50k reference bed, perf/cases/bed_50k.toml, which needs ../shared beside the clone), PAIRS pairs
# per thread count, and prints each run's particle-steps/s (summary.json), the medians and B / A.
# Alternating in one session is what makes the ratio mean something on a noisy machine.
# Usage: perf/ab_speed.sh ODEM_A ODEM_B [PAIRS] [CASE]   (defaults: 3, perf/cases/bed_50k.toml)
# Environment: THREADS (default "2 1").
set -euo pipefail
cd "$(dirname "$0")/.."
a=$1 b=$2 pairs=${3:-3} case_file=${4:-perf/cases/bed_50k.toml}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
speed() {  # binary threads -> particle-steps/s
  OMP_NUM_THREADS=$2 "$1" run "$case_file" --out "$work/run" --quiet >/dev/null
  /usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["particle_steps_per_second"])' \
    "$work/run/summary.json"
}
for t in ${THREADS:-2 1}; do
  ra=() rb=()
  for ((k = 0; k < pairs; ++k)); do
    ra+=("$(speed "$a" "$t")")
    rb+=("$(speed "$b" "$t")")
  done
  /usr/bin/python3 - "$t" "${ra[*]}" "${rb[*]}" <<'PY'
import statistics, sys
t, a, b = sys.argv[1], [float(x) for x in sys.argv[2].split()], [float(x) for x in sys.argv[3].split()]
ma, mb = statistics.median(a), statistics.median(b)
fmt = lambda xs: " / ".join(f"{x:.3e}" for x in xs)
print(f"threads {t}: A {fmt(a)}; median {ma:.3e} | B {fmt(b)}; median {mb:.3e} | B/A {mb / ma:.3f}")
PY
done
