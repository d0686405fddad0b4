#!/usr/bin/env bash
# Times `odem run` on the reference beds of ../shared/beds (needs that folder beside the clone).
# Prints particle-steps/s per run and the median per (bed, threads); appends JSON lines to
# perf/results/bed_benchmark.jsonl with commit, build and threads.
# Usage: perf/bed_benchmark.sh [ODEM_BINARY] [REPEATS] [BEDS...]   (defaults: build/none/odem 3 50k)
set -euo pipefail
cd "$(dirname "$0")/.."
odem=${1:-build/none/odem}
repeats=${2:-3}
shift $(( $# > 2 ? 2 : $# )) || true
beds=("${@:-50k}")
[ -f ../shared/beds/bed_50000.txt ] || { echo "bed_benchmark: ../shared/beds not found" >&2; exit 2; }
commit=$(git rev-parse --short HEAD 2>/dev/null || echo unknown)
mkdir -p perf/results
for bed in "${beds[@]}"; do
  for threads in 1 2; do
    rates=()
    for r in $(seq "$repeats"); do
      out=$(mktemp -d)
      OMP_NUM_THREADS=$threads OMP_PROC_BIND=true "$odem" run "perf/cases/bed_${bed}.toml" --out "$out" --quiet
      rate=$(/usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['particle_steps_per_second'])" "$out/summary.json")
      rates+=("$rate")
      /usr/bin/python3 - "$out/summary.json" "$commit" "$bed" "$threads" >> perf/results/bed_benchmark.jsonl <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
print(json.dumps({"commit": sys.argv[2], "bed": sys.argv[3], "threads": int(sys.argv[4]),
                  "offload": s["offload"], "particle_steps_per_second": s["particle_steps_per_second"],
                  "phase_seconds": s["phase_seconds"], "contacts": s["counts"]["contacts"],
                  "device_bytes_per_particle": s["device_bytes_per_particle"]}))
PY
      rm -rf "$out"
    done
    median=$(printf '%s\n' "${rates[@]}" | sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}')
    printf 'bed %-4s threads %d  runs: %s  median %.3e particle-steps/s\n' "$bed" "$threads" "${rates[*]}" "$median"
  done
done
