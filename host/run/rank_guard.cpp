// The rank-count guard of the commands that run a case (rank_guard.h).
#include "host/run/rank_guard.h"

#include <string>

#include "host/common/errors.h"
#include "host/common/mpi_context.h"

namespace odem {

void check_rank_count(const std::string& command) {
  const int ranks = mpi().size();
  if (ranks == 1) return;
  throw CollectiveInputError(
      command + " on " + std::to_string(ranks) + " MPI ranks is not available yet: the engine "
      "shares a case between ranks, but a run's outputs on several ranks (snapshots, checkpoints, "
      "resume) are still to come; run it without mpirun or with mpirun -np 1 (that rank uses "
      "OMP_NUM_THREADS threads, or an offload device); of odem's commands only odem info runs on "
      "several ranks");
}

}  // namespace odem
