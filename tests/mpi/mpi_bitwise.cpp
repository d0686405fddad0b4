// A run shared by the ranks of `mpirun -np R` is bitwise the run on one rank (issue 24;
// host/engine/rank_exchange.h): a bonded projectile breaking on a bed of grains between walls
// (tests/small_crater_case.h, faster and weaker), advanced on every rank alone
// (SimulationConfig::single_rank) and on all ranks together; every particle's position,
// velocity, spin, force and torque, every bond's breaking step and the run's counts must be the
// same bits, and so must the energies (exact sums, kernels/core/exact_sum.h) and the contact
// counts; and a checkpoint of the shared run, and particle removal on several ranks, are
// refused (not yet available). It refuses to pass when the shared run did not share (one rank holds every particle)
// or the scene broke no bond. Exit 0: equal; 1: differs (printed); 2: refused.
#include <omp.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>

#include <mpi.h>

#include "host/common/mpi_context.h"
#include "host/engine/simulation.h"
#include "host/scene/case_file.h"
#include "small_crater_case.h"

namespace {

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  if (at == std::string::npos) throw std::runtime_error("case text lacks " + from);
  return text.replace(at, from.size(), to);
}

bool same(const odem::Vec3& a, const odem::Vec3& b) { return std::memcmp(&a, &b, sizeof(a)) == 0; }

// The first difference between the two states, or "".
std::string difference(const odem::ParticleState& a, const odem::ParticleState& b) {
  if (a.size() != b.size()) return "particle counts " + std::to_string(a.size()) + " vs " + std::to_string(b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    const std::string at = "particle " + std::to_string(a.id[k]) + ": ";
    if (a.id[k] != b.id[k]) return at + "ids differ";
    if (!same(a.position[k], b.position[k])) return at + "position";
    if (!same(a.velocity[k], b.velocity[k])) return at + "velocity";
    if (!same(a.angular_velocity[k], b.angular_velocity[k])) return at + "spin";
    if (!same(a.force[k], b.force[k])) return at + "force";
    if (!same(a.torque[k], b.torque[k])) return at + "torque";
  }
  return "";
}


// The scene: the built-in bonded impact, or a case file (then a bonded scene is not required).
odem::SimulationConfig scene(const std::string& case_file, bool& needs_bonds) {
  needs_bonds = case_file.empty();
  if (!case_file.empty()) return odem::load_case_file(case_file);
  std::string text = odem::test::small_crater_case();
  text = replaced(text, "velocity = [0.0, 0.0, -1.0]",
                  "velocity = [0.3, 0.0, -4.0]\nspin_axis = [0.0, 1.0, 0.0]\nspin_energy_ratio = 0.5");
  text = replaced(text, "tensile_strength = 1e6", "tensile_strength = 2e5");
  return odem::load_case_string(text, ".");
}

// A checkpoint of a run shared by several ranks is refused (a rank's part of the run: no load
// could put it together; host/engine/checkpoint.cpp).
bool checkpoint_refused(odem::Simulation& sim) {
  try {
    sim.save_checkpoint("/nonexistent/odem_mpi_bitwise_checkpoint.h5");
  } catch (const odem::CollectiveInputError&) {
    return true;
  } catch (const std::exception&) {
  }
  return false;
}

// simulation.outside_domain = "delete" on several ranks is refused alike on every rank (not yet
// available: host/engine/rank_exchange.cpp).
bool removal_refused(const odem::SimulationConfig& cfg) {
  odem::SimulationConfig c = cfg;
  c.outside_domain = odem::OutsideDomain::remove;
  try {
    odem::Simulation sim(c);
  } catch (const odem::CollectiveInputError&) {
    return true;
  }
  return false;
}

// Steps in uneven calls (both ends of the fused steps, kernels/loops/force_assembly.h).
void advance(odem::Simulation& sim, long steps) {
  const long first[] = {1, 499, 700};
  long done = 0;
  for (long k : first) {
    const long now = std::min(k, steps - done);
    sim.advance(now);
    done += now;
  }
  sim.advance(steps - done);
}

// --time alone|shared: one of the two runs only, timed; rank 0 prints particle-steps per second.
int time_one(const odem::SimulationConfig& cfg, long steps, bool alone, int rank, int ranks) {
  odem::SimulationConfig c = cfg;
  c.single_rank = alone;
  odem::Simulation sim(c);
  MPI_Barrier(MPI_COMM_WORLD);
  const double t0 = MPI_Wtime();
  advance(sim, steps);
  MPI_Barrier(MPI_COMM_WORLD);
  const double seconds = MPI_Wtime() - t0;
  const odem::RankReport r = sim.rank_report();
  double halo[2] = {r.halo_bytes_per_step, r.halo_seconds};
  MPI_Allreduce(MPI_IN_PLACE, halo, 2, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  if (rank == 0)
    std::printf("{\"run\": \"%s\", \"ranks\": %d, \"threads\": %d, \"particles\": %zu, \"steps\": %ld, "
                "\"seconds\": %.3f, \"particle_steps_per_second\": %.4g, \"halo_bytes_per_step_max\": %.0f, "
                "\"halo_seconds_max\": %.3f}\n",
                alone ? "alone" : "shared", alone ? 1 : ranks, omp_get_max_threads(), cfg.particles.size(),
                steps, seconds, cfg.particles.size() * steps / seconds, halo[0], halo[1]);
  return 0;
}

int compare(int rank, int ranks, const odem::SimulationConfig& cfg, long steps, bool needs_bonds) {
  odem::SimulationConfig alone = cfg;
  alone.single_rank = true;
  odem::Simulation one(alone), all(cfg);
  advance(one, steps);
  advance(all, steps);
  const odem::ParticleState a = one.download(), b = all.download();
  const odem::BondState ba = one.download_bonds(), bb = all.download_bonds();
  // The shared run must have shared: at least two ranks own particles (on R > 1).
  long holding = all.rank_report().owned > 0;
  MPI_Allreduce(MPI_IN_PLACE, &holding, 1, MPI_LONG, MPI_SUM, MPI_COMM_WORLD);
  int code = 0;
  std::string why = difference(a, b);
  if (why.empty() && ba.broken_step != bb.broken_step) why = "bond breaking steps";
  if (why.empty() && one.counters().broken_bonds != all.counters().broken_bonds)
    why = "broken bond counts " + std::to_string(one.counters().broken_bonds) + " vs " +
          std::to_string(all.counters().broken_bonds);
  if (why.empty() && one.counters().rebuilds != all.counters().rebuilds) why = "rebuild counts";
  const odem::EnergyReport ka = one.kinetic_energy(), kb = all.kinetic_energy();
  const double ea = one.total_energy(), eb = all.total_energy();
  if (why.empty() && (std::memcmp(&ka, &kb, sizeof ka) != 0 || std::memcmp(&ea, &eb, sizeof ea) != 0))
    why = "energies";
  if (why.empty() && one.contact_count() != all.contact_count()) why = "contact counts";
  if (why.empty() && one.wall_contact_count() != all.wall_contact_count()) why = "wall contact counts";
  if (why.empty() && ranks > 1 && !checkpoint_refused(all)) why = "a checkpoint on several ranks was written";
  if (why.empty() && ranks > 1 && !removal_refused(cfg)) why = "outside_domain = \"delete\" on several ranks ran";
  if (!why.empty()) code = 1;
  if (code == 0 && needs_bonds && ba.broken() == 0) why = "refused: the impact broke no bond", code = 2;
  if (code == 0 && ranks > 1 && holding < 2) why = "refused: one rank held every particle", code = 2;
  if (rank == 0)
    std::printf("%d ranks (%ld own particles), %zu particles, %ld steps, %zu of %zu bonds broken, "
                "%ld rebuilds: %s\n", ranks, holding, a.size(), steps, ba.broken(), ba.size(),
                one.counters().rebuilds, code == 0 ? "bitwise equal" : why.c_str());
  return code;
}

}  // namespace

// mpi_bitwise [--case FILE] [--steps N] [--time alone|shared]
int main(int argc, char** argv) {
  odem::MpiSession session(argc, argv);
  try {
    std::string case_file, timed;
    long steps = 2000;
    for (int k = 1; k + 1 < argc; k += 2) {
      const std::string key = argv[k];
      if (key == "--case") case_file = argv[k + 1];
      else if (key == "--steps") steps = std::stol(argv[k + 1]);
      else if (key == "--time") timed = argv[k + 1];
      else throw std::runtime_error("unknown option " + key);
    }
    bool needs_bonds = false;
    odem::SimulationConfig cfg = scene(case_file, needs_bonds);
    const int rank = odem::mpi().rank(), ranks = odem::mpi().size();
    if (!timed.empty()) return time_one(cfg, steps, timed == "alone", rank, ranks);
    return compare(rank, ranks, cfg, steps, needs_bonds);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mpi_bitwise: %s\n", e.what());
    odem::mpi().abort_all(2);
  }
}
