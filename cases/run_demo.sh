#!/usr/bin/env bash
# Sets up and runs the main job: a small crater impact (cases/crater/demo.toml) — bed preparation
# (or reuse of the cached bed), a spinning bonded projectile, the crater analysis and its figures.
# Usage: bash cases/run_demo.sh [OUT_DIR]     (default demo-out)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-demo-out}
bash tests/setup.sh
cmake --preset none >/dev/null
cmake --build --preset none -j "$(nproc)"
build/none/odem run cases/crater/demo.toml --out "$out"
echo "demo: results in $out: summary.json, crater/*.csv, *.png figures, snapshots.xdmf (ParaView)"
