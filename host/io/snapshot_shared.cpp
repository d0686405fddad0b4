// Snapshots written by every MPI rank into one file (snapshot.h, write_shared_snapshot): the
// layout of write_snapshot, value for value, each rank writing the rows of its own particles.
#include "host/io/snapshot.h"

#include "host/common/atomic_file.h"
#include "host/common/errors.h"
#include "host/common/mpi_context.h"
#include "host/io/snapshot_layout.h"

#if ODEM_HAVE_PARALLEL_HDF5
#include <mpi.h>

#include "host/common/hdf5_shared_file.h"
#endif

namespace odem {

#if ODEM_HAVE_PARALLEL_HDF5

bool shared_snapshots_available() { return true; }

namespace {

const double* doubles(const std::vector<Vec3>& v) { return reinterpret_cast<const double*>(v.data()); }

// Rank 0's temporary name for `path` (atomic_file.h), on every rank.
std::string shared_temporary_path(const std::string& path) {
  std::string tmp = mpi().is_root() ? temporary_path_for(path) : std::string();
  mpi().broadcast(tmp);
  return tmp;
}

}  // namespace

void write_shared_snapshot(const std::string& path, const ParticleState& mine, std::size_t total,
                           double time, long step, const BondState& bonds) {
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  std::vector<hsize_t> rows(mine.size());
  for (std::size_t k = 0; k < mine.size(); ++k) {
    if (mine.id[k] < 0 || static_cast<std::size_t>(mine.id[k]) >= total)
      throw OutputError("cannot write snapshot " + path + ": particle " +
                        std::to_string(mine.id[k]) + " has no row among " + std::to_string(total));
    rows[k] = static_cast<hsize_t>(mine.id[k]);
  }
  const std::string tmp = shared_temporary_path(path);
  hdf5::QuietHdf5 quiet;
  try {
    hdf5::SharedFileWriter out(tmp, "snapshot", MPI_COMM_WORLD);
    write_snapshot_attributes(out, time, step);
    out.begin_group("particles");
    out.rows("id", total, 1, rows, mine.id.data());
    out.rows("position", total, 3, rows, doubles(mine.position));
    out.rows("velocity", total, 3, rows, doubles(mine.velocity));
    out.rows("angular_velocity", total, 3, rows, doubles(mine.angular_velocity));
    out.rows("force", total, 3, rows, doubles(mine.force));
    out.rows("torque", total, 3, rows, doubles(mine.torque));
    out.rows("radius", total, 1, rows, mine.radius.data());
    out.rows("material", total, 1, rows, mine.material.data());
    out.rows("flags", total, 1, rows, mine.flags.data());
    out.end_group();
    if (bonds.size() > 0) {  // rank 0 writes every bond (each rank holds them all)
      std::vector<hsize_t> bond_rows(rank == 0 ? bonds.size() : 0);
      for (std::size_t k = 0; k < bond_rows.size(); ++k) bond_rows[k] = k;
      out.begin_group("bonds");
      out.rows("a", bonds.size(), 1, bond_rows, bonds.a.data());
      out.rows("b", bonds.size(), 1, bond_rows, bonds.b.data());
      out.rows("broken_step", bonds.size(), 1, bond_rows, bonds.broken_step.data());
      out.end_group();
    }
    out.close();
  } catch (const OutputError&) {
    if (rank == 0) discard_temporary(tmp);
    throw;
  }
  MPI_Barrier(MPI_COMM_WORLD);  // every rank's rows are in the file
  if (rank == 0) commit_temporary(tmp, path);
  MPI_Barrier(MPI_COMM_WORLD);  // the snapshot is there for every rank
}

#else  // no parallel HDF5: the run gathers the snapshot to rank 0

bool shared_snapshots_available() { return false; }

void write_shared_snapshot(const std::string& path, const ParticleState&, std::size_t, double,
                           long, const BondState&) {
  throw OutputError("cannot write snapshot " + path + " from several ranks: this odem is built "
                    "without parallel HDF5");
}

#endif

}  // namespace odem
