#!/usr/bin/env bash
# Times `odem run` on the scene benchmarks (perf/README.md):
#   50k, 200k    the reference beds of ../shared/beds (needs that folder beside the clone), each
#                as in perf/cases/bed_*.toml (variant epsd2) and without rolling resistance
#                (variant no_rolling: --set contact.rolling="none")
#   projectile   the bonded projectile dropped on steel, cases/projectile/drop.toml for 1 ms
#                (10^4 steps; variant bonded)
# Prints particle-steps/s per run, then per (scene, variant, threads) the median, the time per phase
# of the median run, its peak resident memory (/usr/bin/time -v) and the device bytes per particle;
# appends one JSON line per run with commit, build, threads and machine (perf/check bench reads them).
# Usage: perf/bed_benchmark.sh [ODEM_BINARY] [REPEATS] [SCENES...]   (defaults: build/none/odem 3 50k projectile)
# Environment: THREADS (default "1 2"), STEPS (replaces every scene's length: smoke runs),
#              RESULTS (default perf/results/bed_benchmark.jsonl).
set -euo pipefail
cd "$(dirname "$0")/.."
odem=${1:-build/none/odem}
repeats=${2:-3}
shift $(( $# > 2 ? 2 : $# )) || true
if [ $# -gt 0 ]; then scenes=("$@"); else scenes=(50k projectile); fi
results=${RESULTS:-perf/results/bed_benchmark.jsonl}
[ -x "$odem" ] || { echo "bed_benchmark: $odem not found (build it first)" >&2; exit 2; }
commit=$(git rev-parse --short HEAD 2>/dev/null || echo unknown)
# Local changes to the engine make the commit name a different code.
git diff --quiet HEAD -- kernels host CMakeLists.txt 2>/dev/null || commit="$commit+dirty"
compiler=$("$odem" info | sed -n 's/^compiler: //p')
machine="$(hostname) / $(sed -n 's/^model name\s*: //p' /proc/cpuinfo | head -1) / $(nproc) cores"
mkdir -p "$(dirname "$results")"
runs=$(mktemp)
trap 'rm -f "$runs"' EXIT

# Case and --set overrides of one scene variant.
case_of() {
  case $1 in
    50k|200k) echo "perf/cases/bed_$1.toml" ;;
    projectile) echo "cases/projectile/drop.toml" ;;
    *) echo "bed_benchmark: unknown scene '$1' (50k, 200k, projectile)" >&2; exit 2 ;;
  esac
}
variants_of() { [ "$1" = projectile ] && echo bonded || echo "epsd2 no_rolling"; }
overrides_of() {
  case $1 in
    no_rolling) echo 'contact.rolling="none"' ;;
    bonded) echo 'simulation.end_time=1e-3' ;;
  esac
  [ -z "${STEPS:-}" ] || echo "simulation.steps=$STEPS"
}

for scene in "${scenes[@]}"; do
  case_file=$(case_of "$scene")
  if [ "$scene" != projectile ] && [ ! -f ../shared/beds/bed_50000.txt ]; then
    echo "bed_benchmark: ../shared/beds not found" >&2
    exit 2
  fi
  for variant in $(variants_of "$scene"); do
    sets=()
    while read -r s; do [ -z "$s" ] || sets+=(--set "$s"); done < <(overrides_of "$variant")
    for threads in ${THREADS:-1 2}; do
      : > "$runs"
      for r in $(seq "$repeats"); do
        out=$(mktemp -d)
        OMP_NUM_THREADS=$threads OMP_PROC_BIND=true /usr/bin/time -v -o "$out/time.txt" \
          "$odem" run "$case_file" --out "$out/run" --quiet "${sets[@]}"
        /usr/bin/python3 - "$out" "$commit" "$scene" "$variant" "$threads" "$odem" "$compiler" \
          "$machine" "${sets[*]}" >> "$runs" <<'PY'
import json, re, sys, time
out, commit, scene, variant, threads, odem, compiler, machine, sets = sys.argv[1:]
s = json.load(open(out + "/run/summary.json"))
rss_kb = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", open(out + "/time.txt").read()).group(1))
print(json.dumps({"commit": commit, "scene": scene, "variant": variant, "threads": int(threads),
                  "offload": s["offload"], "build": odem, "compiler": compiler, "machine": machine,
                  "date": time.strftime("%Y-%m-%dT%H:%M:%S"), "overrides": sets,
                  "particles": s["counts"]["particles"], "steps": s["steps"],
                  "particle_steps_per_second": s["particle_steps_per_second"],
                  "wall_seconds": s["wall_seconds"], "setup_seconds": s["setup_seconds"],
                  "phase_seconds": s["phase_seconds"], "contacts": s["counts"]["contacts"],
                  "neighbour_rebuilds": s["counts"]["neighbour_rebuilds"], "bonds": s["counts"]["bonds"],
                  "device_bytes_per_particle": s["device_bytes_per_particle"],
                  "peak_rss_mb": rss_kb / 1024}))
PY
        rm -rf "$out"
      done
      cat "$runs" >> "$results"
      /usr/bin/python3 - "$runs" <<'PY'
import json, sys
runs = sorted((json.loads(l) for l in open(sys.argv[1])), key=lambda r: r["particle_steps_per_second"])
m = runs[(len(runs) - 1) // 2]
rates = " ".join(f"{r['particle_steps_per_second']:.3e}" for r in runs)
print(f"{m['scene']:<10} {m['variant']:<10} threads {m['threads']}  runs: {rates}  "
      f"median {m['particle_steps_per_second']:.3e} particle-steps/s")
phases = "  ".join(f"{k} {v:.3f}" for k, v in m["phase_seconds"].items())
print(f"    {m['steps']} steps of {m['particles']} particles, phase seconds: {phases}")
print(f"    peak RSS {m['peak_rss_mb']:.1f} MB, device {m['device_bytes_per_particle']:.1f} B/particle, "
      f"set-up {m['setup_seconds']:.2f} s, {m['neighbour_rebuilds']} rebuilds")
PY
    done
  done
done
echo "records appended to $results"
