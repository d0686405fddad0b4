#!/usr/bin/env bash
# odem under mpirun (issue 24's foundation; the ctests labelled `mpi` in tests/CMakeLists.txt, in
# ODEM_MPI builds only):
#   info      3 ranks, `odem info`: the mpi line and the build once (rank 0 prints), the layout
#             with ranks 0, 1, 2 exactly once each, and every rank ran itself again with passive
#             waiting before MPI_Init (host/common/wait_policy.h); 1 rank: no layout.
#   refused   2 ranks, `odem run` and `odem analyse` on a case: exit code 2 from mpirun, one
#             message (from rank 0), the output folder untouched (host/run/rank_guard.h).
#   one_rank  1 rank, `odem run` of a short case: it runs, and summary.json records the MPI
#             library and 1 rank.
# Usage: bash tests/run/mpi_ranks.sh MODE ODEM SOURCE_DIR MPIEXEC NUMPROC_FLAG [MPIEXEC_FLAG...]
# (running as root needs OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 for Open MPI).
set -uo pipefail
mode=$1 odem=$2 source_dir=$3 mpiexec=$4 np_flag=$5
shift 5
flags=("$@")
scratch=$(mktemp -d "${TMPDIR:-/tmp}/odem_mpi_${mode}.XXXXXX")
trap 'rm -rf "$scratch"' EXIT
unset OMP_WAIT_POLICY ODEM_WAIT_POLICY_SET  # odem chooses the policy itself, on every rank
failures=0

fail() {
  echo "FAIL: $*"
  failures=$((failures + 1))
}

# How many lines of `text` match the extended regular expression `pattern`.
count() { grep -cE -- "$2" <<<"$1"; }

# expect_count TEXT PATTERN N: N lines of TEXT match PATTERN.
expect_count() {
  local n
  n=$(count "$1" "$2")
  [ "$n" -eq "$3" ] || fail "'$2': $n line(s), expected $3"
}

# mpi NP ARGS...: runs odem on NP ranks; sets `out` (stdout + stderr) and `code`.
mpi() {
  local np=$1
  shift
  out=$("$mpiexec" "$np_flag" "$np" "${flags[@]}" "$odem" "$@" 2>&1)
  code=$?
}

check_info() {
  mpi 3 info
  [ "$code" -eq 0 ] || fail "odem info on 3 ranks: exit code $code"
  expect_count "$out" '^odem [0-9]' 1
  expect_count "$out" '^mpi: ' 1
  expect_count "$out" '^mpi: none' 0
  expect_count "$out" '^mpi ranks: 3 on 1 node$' 1
  for r in 0 1 2; do
    expect_count "$out" "^rank ${r}: host .*, node rank ${r} of 3, " 1
  done
  expect_count "$out" '^rank [0-9]+: ' 3
  expect_count "$out" '^rank [0-9]+: .* \(passive waiting\), kernels on ' 3
  mpi 1 info
  [ "$code" -eq 0 ] || fail "odem info on 1 rank: exit code $code"
  expect_count "$out" '^mpi: ' 1
  expect_count "$out" '^(mpi ranks|rank [0-9]+): ' 0
  expect_count "$out" '^OpenMP wait policy: passive \(odem' 1
}

check_refused() {
  local case_file="$source_dir/cases/examples/two_spheres.toml" command
  for command in run analyse; do
    mpi 2 "$command" "$case_file" --out "$scratch/out"
    [ "$code" -eq 2 ] || fail "odem $command on 2 ranks: exit code $code, expected 2"
    expect_count "$out" "^odem: error: odem $command on 2 MPI ranks is not available yet: " 1
    expect_count "$out" 'odem: ' 1  # nothing else from odem, from any rank
    [ ! -e "$scratch/out" ] || fail "odem $command on 2 ranks wrote $scratch/out"
  done
}

check_one_rank() {
  mpi 1 run "$source_dir/cases/examples/two_spheres.toml" --out "$scratch/out" --quiet \
    --set simulation.end_time=2e-5
  [ "$code" -eq 0 ] || fail "odem run on 1 rank: exit code $code"
  local library
  library=$("$odem" info | sed -n 's/^mpi: //p')
  /usr/bin/python3 - "$scratch/out/summary.json" "$library" <<'EOF' || fail "summary.json"
import json, sys
s = json.load(open(sys.argv[1]))
assert s["mpi_ranks"] == 1, s["mpi_ranks"]
assert s["mpi_library"] == sys.argv[2], (s["mpi_library"], sys.argv[2])
EOF
}

case "$mode" in
  info) check_info ;;
  refused) check_refused ;;
  one_rank) check_one_rank ;;
  *) echo "mpi_ranks.sh: unknown mode '$mode'"; exit 2 ;;
esac
if [ "$failures" -ne 0 ]; then
  echo "--- last output ---"
  echo "$out"
  echo "mpi_ranks.sh $mode: $failures failure(s)"
  exit 1
fi
echo "mpi_ranks.sh $mode: passed"
