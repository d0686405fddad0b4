// The rebuild and the velocity Verlet loop (step_phases.h); the force phases and their dispatch
// are templates in the header.
#include "host/engine/step_phases.h"

#include <climits>
#include <string>
#include <vector>

#include "kernels/loops/integrator.h"
#include "kernels/loops/reductions.h"
#include "kernels/loops/tracked_particles.h"

namespace odem {

// F(t0) for the first half-kick as LIGGGHTS' set-up pass computes it (Verlet::setup with
// shearupdate = 0): the tangential springs do not advance, the rolling torques have one step's
// spring increment, and nothing is kept (SpringSteps, kernels/contact/contact_params.h); a
// contact rolling at t0 feels it. Bonds (odem's own) get no spring increment there.
StepPhases::StepPhases(const SimulationConfig& c) : DeviceState(c) {
  ranks.start(*this);
  rebuild(/*carry_history=*/false);
  compute_forces(cfg.dt, /*kick=*/false, /*drift=*/false, /*setup=*/true);
  forget_contact_springs();
  if (cfg.max_energy_growth > 0.0) check_energy(*this, step, guards);  // the reference: the energy at start
}

void StepPhases::advance(long steps) {
  const double half_skin2 = 0.25 * skin * skin;
  bool drifted = false;  // the first half-kick and drift of this step are done
  double max_disp2 = 0.0;
  for (long k = 0; k < steps; ++k) {
    if (!drifted) max_disp2 = half_kick_and_drift(cfg.dt);
    ranks.exchange_ghosts(particles);
    max_disp2 = ranks.max(max_disp2);
    if (max_disp2 > half_skin2 || rebuild_requested) rebuild(/*carry_history=*/true);
    const bool guard_next = cfg.guard_every > 0 && (step + 1) % cfg.guard_every == 0;
    drifted = k + 1 < steps && !guard_next;
    max_disp2 = compute_forces(cfg.dt, /*kick=*/true, drifted);
    ++step;
    if (guard_next) {
      check_overlaps(*this, step);
      if (cfg.max_energy_growth > 0.0) check_energy(*this, step, guards);
    }
  }
}

void StepPhases::forget_contact_springs() {
  std::vector<double> zero;
  auto clear = [&](DeviceArray<double>& a) {
    zero.assign(a.size(), 0.0);
    a.upload(zero.data(), zero.size());
  };
  for (int k = 0; k < PairHistory::kFields; ++k) clear(neighbors.history().field(k));
  for (int k = 0; k < WallList::kHistoryFields; ++k) clear(wall_list.history_field(k));
}

double StepPhases::half_kick_and_drift(double dt) {
  const double t0 = omp_get_wtime();
  const double max_disp2 = kick_and_drift(particles.view(), dt);
  counters.integrate_seconds += omp_get_wtime() - t0;
  return max_disp2;
}

void StepPhases::rebuild(bool carry_history) {
  const double t0 = omp_get_wtime();
  const long outside = sort_and_reorder();
  build_lists(carry_history, outside);
  rebuild_requested = false;
  counters.rebuilds += 1;
  counters.build_seconds += omp_get_wtime() - t0;
}

long StepPhases::sort_and_reorder() {
  const long outside = check_particles(*this, step);
  if (ranks.active()) {  // outside > 0 stopped the run: no removal on several ranks (RankExchange::start)
    ranks.redistribute(*this);
    sorter.sort(grid, particles.view());
    permuter.apply(particles, sorter.order());
    return outside;
  }
  const DomainBox box = domain();
  sorter.sort(grid, particles.view(), outside > 0 ? &box : nullptr);
  const int32_t* order = sorter.order();
  permuter.apply(particles, order);
  const int kept = particles.size() - static_cast<int>(outside);
  if (outside > 0) drop_removed(kept);
  return outside;
}

void StepPhases::drop_removed(int kept) {
  const int n = particles.size();
  std::vector<int64_t> ids(n - kept);
  particles.gid().download(ids.data(), ids.size(), kept);
  for (int64_t id : ids) guards.removed.push_back({id, step});
  forget_particles(particles.gid().data(), kept, n, index_of_gid.data());
  particles.resize(kept);
}

void StepPhases::build_lists(bool carry_history, long removed_now) {
  const int32_t* previous = ranks.previous_index(sorter.order(), particles.size());
  const long pairs = neighbors.build(grid, sorter.cell_start(), particles.view(), skin, previous,
                                     carry_history, shares.forces(), cfg.contact_pool);
  wall_list.build(particles.view(), walls.data(), static_cast<int>(walls.size()), skin, previous,
                  carry_history);
  shares.resize(neighbors.near_pairs(), neighbors.contacts());
  index_particles_by_gid(particles.view(), index_of_gid.data());
  ranks.restore_arrivals(*this);
  if (has_bonds()) {
    refresh_bond_ends(bonds.view(), index_of_gid.data());
    if (ranks.active()) check_bond_ends();
    if (removed_now > 0) counters.broken_bonds += break_bonds_of_removed(bonds.view(), step);
    find_bond_slots();
  }
  reset_reference_positions(particles.view());
  counters.pairs = pairs;
  counters.direct_sums = neighbors.direct_sums();
}

void StepPhases::check_bond_ends() {
  const int64_t k = ranks.min(first_bond_missing_an_end(particles.view(), bonds.view()));
  if (k == INT64_MAX) return;
  throw RunError("step " + std::to_string(step) + ": bond " + std::to_string(k) + " (particles " +
                 std::to_string(cfg.bonds[k].a) + " and " + std::to_string(cfg.bonds[k].b) +
                 ") is intact but its particles are more than a neighbour cell apart, beyond the "
                 "layer of cells another MPI rank shares: run on fewer ranks, or with a larger "
                 "simulation.skin (a larger cell)");
}

void StepPhases::find_bond_slots() {
  bond_of_slot.resize(neighbors.pairs());
  find_bonds_of_slots(particles.view(), neighbors.view(), bonds.view(), bonds.by_gid_start(),
                      bonds.by_gid_entry(), bond_of_slot.data());
}

}  // namespace odem
