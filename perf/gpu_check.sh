#!/usr/bin/env bash
# The GPU check: on a fresh x86-64 Linux machine with an NVIDIA GPU and its driver (no compiler,
# no network), runs a bundle made beforehand by perf/gpu_bundle.sh on a development machine:
#   1. `odem info` (offload devices seen; fails when the bundle's device is missing),
#   2. the device-side tests under OMP_TARGET_OFFLOAD=MANDATORY (where the kernel regions run:
#      fails if one ran on the host; contact laws vs theory, rolling, energy, bonds, neighbour
#      list),
#   3. the bed benchmark at 1e5 and 1e6 grains (perf/cases/gpu_bed.toml: copies of the settled
#      50k reference bed, Hertz-Mindlin + EPSD2, dt = 1e-7 s, 2000 steps),
#   4. the paper's bonded projectile dropped on steel (cases/projectile/drop.toml, 1710 grains),
# and prints one table (particle-steps/s, time per phase, device memory per grain); a run whose
# summary.json does not say it ran on the offload device fails the check. About 2-4
# minutes on an H100; everything it writes goes to OUT_DIR (default $OUT/gpu_check when the
# device tool's $OUT is set, else a temporary folder).
#
# Usage: perf/gpu_check.sh [--bundle DIR] [--steps N] [--out OUT_DIR]
#   --bundle DIR  the bundle (default build/gpu-bundle)
#   --steps N     benchmark steps (default 2000; fewer to prove the script on an emulated device)
# Exit status: 0 all passed, 1 a test or run failed, 2 bad arguments or no bundle.
set -uo pipefail
cd "$(dirname "$0")/.."
bundle=build/gpu-bundle
steps=2000
out=${OUT:+$OUT/gpu_check}
while [ $# -gt 0 ]; do
  case "$1" in
    --bundle) bundle=$2; shift 2 ;;
    --steps) steps=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    -h|--help) sed -n '2,17p' "$0"; exit 0 ;;
    *) echo "gpu_check: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
[ -f "$bundle/bundle.tar.xz" ] || { echo "gpu_check: no bundle at $bundle (make it with perf/gpu_bundle.sh)" >&2; exit 2; }
bundle=$(cd "$bundle" && pwd)
out=${out:-$(mktemp -d)}
mkdir -p "$out"
# The bundle comes packed (perf/gpu_bundle.sh): unpack bin/, lib/ and data/ into a work folder.
work=$(mktemp -d)
if command -v xz >/dev/null; then
  xz -dc "$bundle/bundle.tar.xz" | tar -C "$work" -xf -
else
  python3 -c "import sys, tarfile; tarfile.open(sys.argv[1]).extractall(sys.argv[2])" "$bundle/bundle.tar.xz" "$work"
fi || { echo "gpu_check: cannot unpack $bundle/bundle.tar.xz" >&2; exit 2; }
# The bundle's shared libraries (HDF5, libomp, ...). The offload plugin needs no path: odem looks
# for it beside itself (bin/../lib, host/engine/offload_runtime.h) as well.
export LD_LIBRARY_PATH="$work/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
export OMP_TARGET_OFFLOAD=MANDATORY  # a missing device is an error, never a silent CPU run
unset ODEM_DEVICE                    # the default device, never a choice of the host
odem="$work/bin/odem"
export ODEM_TEST_BINARY="$odem"      # the tests that run odem run the bundle's
status=0
start=$(date +%s)
note() { printf '%s\n' "$*" | tee -a "$out/gpu_check.log"; }

note "== bundle: $(tr '\n' ' ' < "$bundle/BUNDLE.txt")"
command -v nvidia-smi >/dev/null && nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader | tee -a "$out/gpu_check.log"
"$odem" info | tee "$out/info.txt"
if grep -q "^offload devices seen: 0" "$out/info.txt" || ! grep -q "^execution device: device " "$out/info.txt"; then
  note "gpu_check: the bundle's offload device is not there"; exit 1
fi

note "== device-side tests"
for t in "$work"/bin/test_*; do
  t0=$(date +%s.%N)
  if (cd tests && timeout 300 "$t" --gtest_brief=1 > "$out/$(basename "$t").log" 2>&1); then r=passed; else r=FAILED; status=1; fi
  note "$(printf '%-24s %-7s %6.1f s' "$(basename "$t")" "$r" "$(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN {print b - a}')")"
  [ "$r" = passed ] || tail -20 "$out/$(basename "$t").log"
done

run() {  # run NAME CASE ARGS...: one odem run into $out/NAME
  local name=$1 case=$2; shift 2
  if ! timeout 300 "$odem" run "$case" --out "$out/$name" --quiet "$@" > "$out/$name.log" 2>&1; then
    note "gpu_check: $name failed:"; tail -5 "$out/$name.log"; status=1
  fi
}
note "== runs"
for size in 1e5 1e6; do
  case $size in 1e5) nx=2; ny=1 ;; 1e6) nx=5; ny=4 ;; esac
  run "bed_$size" perf/cases/gpu_bed.toml --set "particles.0.file=\"$work/data/bed_50000.txt\"" \
    --set "particles.0.replicate=[$nx, $ny, 1]" --set "simulation.steps=$steps" \
    --set "domain.max=[$(awk -v n=$nx 'BEGIN {print -0.021 + n * 0.041}'), $(awk -v n=$ny 'BEGIN {print -0.021 + n * 0.041}'), 0.05]"
done
run drop cases/projectile/drop.toml --set bond.tensile_strength=5e7 --set bond.shear_strength=5e7

note "== table"
table=0
/usr/bin/env python3 - "$out" > "$out/table.txt" <<'PY' || table=$?
import json, os, sys
out = sys.argv[1]
status = 0
devices = set()
print("%-8s %9s %6s %10s %9s %7s  %s" % ("scene", "particles", "steps", "p-steps/s", "B/grain",
                                          "broken%", "phase seconds"))
for name in ("bed_1e5", "bed_1e6", "drop"):
    f = os.path.join(out, name, "summary.json")
    if not os.path.exists(f):
        print("%-8s (no summary)" % name); continue
    s = json.load(open(f))
    devices.add(s.get("device"))
    if s.get("execution", {}).get("where") != "device":
        print("%-8s ran on %s, not on the offload device: FAILED" % (name, s.get("device")))
        status = 1
    ph = " ".join("%s %.3g" % (k, v) for k, v in s.get("phase_seconds", {}).items())
    print("%-8s %9d %6d %10.3e %9.0f %7.1f  %s" % (name, s["counts"]["particles"], s["steps"],
          s["particle_steps_per_second"], s["device_bytes_per_particle"],
          s["broken_bonds_percent"], ph))
print("device: %s" % ", ".join(sorted(str(d) for d in devices)))
sys.exit(status)
PY
tee -a "$out/gpu_check.log" < "$out/table.txt"
case $table in
  0) ;;
  1) status=1 ;;
  *) note "(python3 failed or missing: see $out/*/summary.json)"; status=1 ;;
esac
note "gpu_check: $( [ $status -eq 0 ] && echo passed || echo FAILED ) in $(( $(date +%s) - start )) s; files in $out"
exit $status
