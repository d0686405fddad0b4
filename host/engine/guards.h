// The run guards (simulation.h: GuardReport, GuardError): the particle guards (a non-finite
// state, a particle outside the domain) at every rebuild, the overlap and energy guards every
// simulation.guard_every steps (step_phases.h). Each throws GuardError with its message and the
// report for failure.json; `step` is the steps completed (GuardReport).
#pragma once
#include <limits>
#include <vector>

#include "host/engine/device_state.h"
#include "host/engine/simulation.h"

namespace odem {

// What the guards keep between steps (and checkpoints keep): the energy guard's reference and
// start value (J), and the particles removed so far.
struct GuardState {
  double energy_reference = std::numeric_limits<double>::quiet_NaN();
  double energy_at_start = std::numeric_limits<double>::quiet_NaN();
  std::vector<RemovedParticle> removed;
};

// The particle guards, at every rebuild before the sort (which needs finite positions): a
// non-finite state always stops the run; a particle outside the domain stops it as well, unless
// outside_domain = remove. Returns how many particles are outside (to be removed).
long check_particles(DeviceState& s, long step);

// Stops the run when a contact overlaps beyond cfg.max_overlap of the smaller radius.
void check_overlaps(DeviceState& s, long step);

// The energy guard. A scene without energy input only loses energy, so the reference is the
// lowest total energy at a check so far (it follows dissipation, broken bonds and removed
// particles); the run stops when the energy exceeds it by more than max_energy_growth of it,
// plus 1e-12 of the energy at the start so that a scene at rest never trips on round-off.
// The first check sets the reference.
void check_energy(DeviceState& s, long step, GuardState& g);

// What the energy guard watches (J): kinetic + rotational + gravitational (from the domain
// corner lowest along g) + elastic energy of the contacts and of the intact bonds: the exact sum
// of their terms, rounded once (term_sums.h), so the same bits whatever the thread count and the
// storage order.
double total_energy(DeviceState& s);

}  // namespace odem
