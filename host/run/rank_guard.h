// How many MPI ranks a command that runs or analyses a case can use (issue 24).
#pragma once
#include <string>

namespace odem {

// The one place that decides whether `command` ("odem run", "odem analyse") goes on with this
// job's ranks (host/common/mpi_context.h); the distributed engine replaces it. Until it exists a
// case runs on one rank only: on R > 1 ranks every rank throws CollectiveInputError (exit code
// 2, printed by rank 0 only) before the case is read or the output folder touched, so that R
// copies of one run never write into one folder. One rank (no mpirun, or mpirun -np 1) passes.
void check_rank_count(const std::string& command);

}  // namespace odem
