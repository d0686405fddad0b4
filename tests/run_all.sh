#!/usr/bin/env bash
# Sets up and runs every test: the CPU build (ODEM_OFFLOAD=none) runs the unit + physics tests
# and, built with MPI (ODEM_MPI), the tests under mpirun (label `mpi`); so do the emulated-device
# offload build (host-device) and the CPU build under ASan + UBSan (preset asan, built without
# MPI: its binary must link no MPI library), except the tests labelled `long` (the crater
# impacts: several times slower there; tests/CMakeLists.txt); the case reader is fuzzed for 60 s
# (preset fuzz, tests/fuzz/); the nvptx (GPU) builds, clang-16 and GCC 12, are compiled.
# A failed test step does not stop the run (a failed build does): every failed step, and the
# failed tests run again with their output, are listed at the end, where a CI log's tail shows
# them.
# Usage: bash tests/run_all.sh [--no-nvptx]
set -euo pipefail
cd "$(dirname "$0")/.."
bash tests/setup.sh
jobs=$(nproc)
failed=()  # the steps that failed, in order

# ctest of one preset; a failure is noted for the summary (ctest keeps the failed tests' names
# in build/PRESET/Testing/Temporary/LastTestsFailed.log).
run_ctest() {
  local preset=$1
  echo "=== test ${preset} ==="
  ctest --preset "$preset" -j "$jobs" --timeout 900 || failed+=("test ${preset}")
}

# CITATION.cff gives the version of project() in CMakeLists.txt (the one place it is set).
project_version=$(sed -n 's/^project(odem VERSION \([0-9.]*\).*/\1/p' CMakeLists.txt)
grep -qx "version: ${project_version}" CITATION.cff ||
  { echo "CITATION.cff: version is not ${project_version} (CMakeLists.txt)"; failed+=("citation version"); }
for preset in none host-device; do
  echo "=== build ${preset} ==="
  cmake --preset "$preset" >/dev/null
  cmake --build --preset "$preset" -j "$jobs"
  run_ctest "$preset"
done
echo "=== the two builds agree (tests/compare_builds.sh) ==="
bash tests/compare_builds.sh build/none/odem build/host-device/odem || failed+=("compare builds")
echo "=== the comparison refuses the CPU path on both sides (ODEM_DEVICE=host) ==="
code=0
ODEM_DEVICE=host bash tests/compare_builds.sh build/none/odem build/host-device/odem || code=$?
[ "$code" -eq 2 ] || { echo "compare_builds.sh: exit $code, expected 2 (refused)"; failed+=("compare refusal"); }
echo "=== build asan (AddressSanitizer + UndefinedBehaviorSanitizer, CPU) ==="
cmake --preset asan >/dev/null
cmake --build --preset asan -j "$jobs"
run_ctest asan
echo "=== the ODEM_MPI=OFF build (asan) links no MPI library ==="
if ! dynamic=$(readelf -d build/asan/odem); then
  failed+=("MPI-free OFF build")
elif grep libmpi <<<"$dynamic"; then
  echo "build/asan/odem (ODEM_MPI=OFF) links the MPI library above"
  failed+=("MPI-free OFF build")
fi
echo "=== fuzz the case-file reader for 60 s (tests/fuzz/run_fuzz.sh) ==="
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz -j "$jobs"
bash tests/fuzz/run_fuzz.sh build/fuzz/tests/fuzz/fuzz_case_file 60 || failed+=("fuzz")
if [ "${1:-}" != "--no-nvptx" ]; then
  for preset in nvptx nvptx-gcc; do
    echo "=== compile ${preset} ==="
    cmake --preset "$preset" -DODEM_TESTS=OFF >/dev/null
    { cmake --build --preset "$preset" -j "$jobs" && "build/${preset}/odem" info; } ||
      failed+=("compile ${preset}")
  done
fi
if [ ${#failed[@]} -eq 0 ]; then
  echo "all tests passed"
  exit 0
fi
# The failed tests once more, one at a time, with their output (ctest's own list scrolled away
# above): a test that passes here is flaky, which is a failure all the same.
for preset in none host-device asan; do
  log="build/${preset}/Testing/Temporary/LastTestsFailed.log"
  [[ " ${failed[*]} " == *" test ${preset} "* && -f "$log" ]] || continue
  echo "=== failed in ${preset}: $(cut -d: -f2 "$log" | tr '\n' ' '); run again one at a time ==="
  ctest --preset "$preset" --rerun-failed --output-on-failure --timeout 900 2>&1 | tail -n 60 || true
done
[[ " ${failed[*]} " != *" fuzz "* ]] || ls -l build/fuzz/findings || true  # the failing inputs
printf 'FAILED: %s\n' "${failed[@]}"
echo "SOME TESTS FAILED"
exit 1
