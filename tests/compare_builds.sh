#!/usr/bin/env bash
# Runs the same case with two odem binaries (the CPU build and the offload build) and checks that
# the final states agree to round-off (tests/compare_snapshots.py). It refuses to compare (exit 2)
# unless the first runs its kernels on the host and the second on an offload device, as a short
# run's summary.json "execution" says: a comparison of the CPU path with itself proves nothing.
# Usage: tests/compare_builds.sh ODEM_CPU ODEM_OFFLOAD
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
a=$1 b=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
case_file="$here/data/cases/agreement.toml"
"$a" run "$case_file" --out "$work/probe_a" --quiet --set simulation.steps=10
"$b" run "$case_file" --out "$work/probe_b" --quiet --set simulation.steps=10
/usr/bin/python3 - "$work/probe_a/summary.json" "$work/probe_b/summary.json" <<'PY'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
def refuse(why):
    print(f"compare_builds: refused: {why}", file=sys.stderr)
    sys.exit(2)
where = lambda s: s.get("execution", {}).get("where")
if where(a) != "host" or a.get("offload") != "none":
    refuse(f"the first binary must be the CPU build (offload {a.get('offload')}, ran on {where(a)})")
if where(b) != "device":
    refuse(f"the second binary ran its kernels on {where(b)} ({b.get('device')}), not on an "
           "offload device: both sides would be the CPU path")
print(f"compare_builds: {a['device']} against {b['device']}")
PY
"$a" run "$case_file" --out "$work/a" --quiet
"$b" run "$case_file" --out "$work/b" --quiet
/usr/bin/python3 "$here/compare_snapshots.py" "$work/a" "$work/b"
