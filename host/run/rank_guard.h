// Whether a command that runs or analyses a case may go on with the job it was started in.
#pragma once
#include <string>

#include "host/engine/config.h"

namespace odem {

// An odem built without MPI (ODEM_MPI=OFF) that a launcher started as one of several ranks
// (mpirun -np R, R > 1) would run R copies of the case into one folder: every process throws
// CollectiveInputError (exit code 2, printed by the launcher's rank 0 only) before the case is
// read. An ODEM_MPI build shares the case between the ranks (host/run/run_driver.h) and passes.
void check_rank_count(const std::string& command);

// On several MPI ranks, that every rank runs the same odem on the same input: a digest of odem's
// version, the command's arguments (`arguments`: all but the program's path), the case file's
// bytes and the particles read (positions, radii, velocities, spins, materials: a bed file or
// a particle file that differs between nodes) is compared over the ranks. Ranks that differ (a
// stale copy on a node, an MPMD launch of two cases) throw CollectiveInputError on every rank
// (exit code 2, rank 0 says which ranks differ from it). One rank: nothing to compare.
void check_same_inputs(const SimulationConfig& config, const std::string& arguments);

}  // namespace odem
