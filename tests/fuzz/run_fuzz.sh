#!/usr/bin/env bash
# Fuzzes the case-file reader for a bounded time (tests/fuzz/fuzz_case_file.cpp), seeded with the
# repository's case files; exits non-zero on a finding (crash, hang, sanitizer report, uncaught
# exception other than InputError), whose input is kept in ARTIFACT_DIR.
# Usage: tests/fuzz/run_fuzz.sh FUZZER [SECONDS=60] [ARTIFACT_DIR=build/fuzz/findings]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
fuzzer=$(realpath "$1")
seconds=${2:-60}
artifacts=$(realpath -m "${3:-build/fuzz/findings}")
mkdir -p "$artifacts"
corpus=$(mktemp -d)
seeds=$(mktemp -d)
trap 'rm -rf "$corpus" "$seeds"' EXIT
cd "$here/../.."
git ls-files -- 'cases/*.toml' 'tests/data/*.toml' | while read -r f; do cp "$f" "$seeds/${f//\//_}"; done
# -timeout: one input taking 10 s is a hang; -rss_limit_mb: 2 GB is far beyond what parsing needs.
"$fuzzer" -dict="$here/case_file.dict" -max_total_time="$seconds" -timeout=10 \
  -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$artifacts/" "$corpus" "$seeds"
