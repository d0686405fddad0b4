#!/usr/bin/env bash
# Sets up and runs every test: the CPU build (ODEM_OFFLOAD=none) runs the unit + physics tests;
# so do the emulated-device offload build (host-device) and the CPU build under ASan + UBSan
# (preset asan), except the tests labelled `long` (the crater impacts: several times slower
# there; tests/CMakeLists.txt); the case reader is fuzzed for 60 s (preset fuzz, tests/fuzz/);
# the nvptx (GPU) builds, clang-16 and GCC 12, are compiled.
# Usage: bash tests/run_all.sh [--no-nvptx]
set -euo pipefail
cd "$(dirname "$0")/.."
bash tests/setup.sh
jobs=$(nproc)
status=0
for preset in none host-device; do
  echo "=== build ${preset} ==="
  cmake --preset "$preset" >/dev/null
  cmake --build --preset "$preset" -j "$jobs"
  echo "=== test ${preset} ==="
  ctest --preset "$preset" -j "$jobs" --timeout 900 || status=1
done
echo "=== the two builds agree (tests/compare_builds.sh) ==="
bash tests/compare_builds.sh build/none/odem build/host-device/odem || status=1
echo "=== build asan (AddressSanitizer + UndefinedBehaviorSanitizer, CPU) ==="
cmake --preset asan >/dev/null
cmake --build --preset asan -j "$jobs"
echo "=== test asan (without the label long) ==="
ctest --preset asan -j "$jobs" --timeout 900 || status=1
echo "=== fuzz the case-file reader for 60 s (tests/fuzz/run_fuzz.sh) ==="
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz -j "$jobs"
bash tests/fuzz/run_fuzz.sh build/fuzz/tests/fuzz/fuzz_case_file 60 || status=1
if [ "${1:-}" != "--no-nvptx" ]; then
  for preset in nvptx nvptx-gcc; do
    echo "=== compile ${preset} ==="
    cmake --preset "$preset" -DODEM_TESTS=OFF >/dev/null
    cmake --build --preset "$preset" -j "$jobs" || status=1
    "build/${preset}/odem" info || status=1
  done
fi
[ $status -eq 0 ] && echo "all tests passed" || echo "SOME TESTS FAILED"
exit $status
