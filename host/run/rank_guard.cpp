// The rank-count guard of the commands that run a case (rank_guard.h).
#include "host/run/rank_guard.h"

#include <cstdint>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "host/common/errors.h"
#include "host/common/mpi_context.h"

namespace odem {

void check_rank_count(const std::string& command) {
#if ODEM_HAVE_MPI
  (void)command;  // the ranks share the case
#else
  const int launched = MpiContext::launcher_size();
  if (launched <= 1) return;
  throw CollectiveInputError(
      command + " was started as one of " + std::to_string(launched) + " MPI ranks, but this " +
      "odem is built without MPI (ODEM_MPI=OFF): each rank would run the whole case into the " +
      "same folder; build with ODEM_MPI=ON (libopenmpi-dev) or run it without mpirun");
#endif
}

namespace {

// FNV-1a, 64 bits (Fowler, Noll, Vo): a digest for telling inputs apart, not a cryptographic one.
struct Digest {
  uint64_t h = 14695981039346656037ull;
  void add(const void* data, std::size_t bytes) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t k = 0; k < bytes; ++k) h = (h ^ p[k]) * 1099511628211ull;
  }
  template <class T>
  void add(const std::vector<T>& v) { add(v.data(), v.size() * sizeof(T)); }
  void add(const std::string& s) { add(s.data(), s.size() + 1); }  // with its end
};

uint64_t input_digest(const SimulationConfig& config, const std::string& arguments) {
  Digest d;
  d.add(std::string(ODEM_VERSION));
  d.add(arguments);
  std::ifstream in(config.case_file, std::ios::binary);
  d.add(std::string(std::istreambuf_iterator<char>(in), {}));
  const ParticleSpec& p = config.particles;
  d.add(p.position);
  d.add(p.velocity);
  d.add(p.angular_velocity);
  d.add(p.radius);
  d.add(p.material);
  d.add(p.flags);
  return d.h;
}

}  // namespace

void check_same_inputs(const SimulationConfig& config, const std::string& arguments) {
  const int ranks = mpi().size();
  if (ranks == 1) return;
  const uint64_t mine = input_digest(config, arguments);
  // Each rank's digest in its own slot (as two 32-bit halves, exact in a long); a max over the
  // ranks gathers them on every rank.
  std::vector<long> all(2 * static_cast<std::size_t>(ranks), 0);
  all[2 * mpi().rank()] = static_cast<long>(mine >> 32);
  all[2 * mpi().rank() + 1] = static_cast<long>(mine & 0xffffffffu);
  mpi().max(all.data(), static_cast<int>(all.size()));
  std::string differ;
  for (int r = 1; r < ranks; ++r)
    if (all[2 * r] != all[0] || all[2 * r + 1] != all[1])
      differ += (differ.empty() ? "" : ", ") + std::to_string(r);
  if (differ.empty()) return;
  throw CollectiveInputError(
      "the MPI ranks do not run the same input: rank(s) " + differ + " differ from rank 0 in "
      "odem's version, the command's arguments, the case file (" + config.case_file + ") or the "
      "particles it reads (a bed or particle file); every rank must see the same files");
}

}  // namespace odem
