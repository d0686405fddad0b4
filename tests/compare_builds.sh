#!/usr/bin/env bash
# Runs the same case with two odem binaries (the CPU build and the offload build) and checks that
# the final states agree to round-off (tests/compare_snapshots.py).
# Usage: tests/compare_builds.sh ODEM_A ODEM_B
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
a=$1 b=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
case_file="$here/data/cases/agreement.toml"
"$a" run "$case_file" --out "$work/a" --quiet
"$b" run "$case_file" --out "$work/b" --quiet
/usr/bin/python3 "$here/compare_snapshots.py" "$work/a" "$work/b"
