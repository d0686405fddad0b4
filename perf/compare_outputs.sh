#!/usr/bin/env bash
# Runs the same scenes with two odem binaries of the same build kind (say, one built from an
# earlier commit and one from the working tree) and checks that every output is bitwise equal:
# each snapshot's datasets, timeseries.csv, the physics values of summary.json (everything but
# timings, speeds, dates, versions and the host) and the crater files (perf/compare_outputs.py).
# A refactoring that claims "outputs unchanged" proves it with this (perf/RESULTS.md).
# It refuses (exit 2) when both binaries are the same file: that comparison proves nothing.
# Usage: perf/compare_outputs.sh REFERENCE_ODEM NEW_ODEM [--quick]
#   --quick: the short scenes only (a few seconds each), for the edit-build-compare loop.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
ref=$(realpath "$1") new=$(realpath "$2")
quick=${3:-}
if [ "$ref" = "$new" ] || cmp -s "$ref" "$new"; then
  echo "compare_outputs: refused: both binaries are the same ($ref)" >&2
  exit 2
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# name | case file | --set overrides (space separated, no spaces inside one)
scenes=(
  "agreement_epsd2|tests/data/cases/agreement.toml|simulation.steps=4000"
  "agreement_cdt|tests/data/cases/agreement.toml|simulation.steps=4000 contact.rolling=\"cdt\""
  "agreement_none|tests/data/cases/agreement.toml|simulation.steps=4000 contact.rolling=\"none\""
  "two_spheres|cases/examples/two_spheres.toml|"
  "drop|cases/projectile/drop.toml|"
  "chung_ooi_1|perf/cases/chung_ooi_test1.toml|"
)
if [ "$quick" != "--quick" ]; then
  scenes+=(
    "agreement_long|tests/data/cases/agreement.toml|simulation.steps=40000"
    "chung_ooi_2|perf/cases/chung_ooi_test2.toml|"
    "stress_impact|perf/cases/stress_impact.toml|"
  )
fi
failed=0
for scene in "${scenes[@]}"; do
  IFS='|' read -r name case_file sets <<<"$scene"
  args=()
  for s in $sets; do args+=(--set "$s"); done
  for side in ref new; do
    bin=$ref; [ "$side" = new ] && bin=$new
    (cd "$work" && "$bin" run "$root/$case_file" --out "$work/$side/$name" --quiet "${args[@]}" \
       >"$work/$side.$name.log" 2>&1) || echo "($side $name exited $?)" >>"$work/$side.$name.log"
  done
  if /usr/bin/python3 "$root/perf/compare_outputs.py" "$work/ref/$name" "$work/new/$name"; then
    echo "compare_outputs: $name: bitwise equal"
  else
    echo "compare_outputs: $name: DIFFERS"; failed=1
    tail -n 3 "$work/ref.$name.log" "$work/new.$name.log"
  fi
done
[ "$failed" = 0 ] && echo "compare_outputs: all scenes bitwise equal" || echo "compare_outputs: FAILED"
exit "$failed"
