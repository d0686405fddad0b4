// The host download: copies and reductions of the device state (device_state.h) for the host
// (output, analysis, summary.json), through Engine (engine.h) and Simulation (simulation.h).
#pragma once
#include <cstdint>
#include <vector>

#include "host/engine/device_state.h"
#include "host/engine/particle_state.h"
#include "host/engine/simulation.h"

namespace odem {

// All particles, in global-id order.
ParticleState download_particles(DeviceState& s);
// This MPI rank's own particles (ghosts aside), in global-id order; one rank: every particle.
ParticleState download_own_particles(DeviceState& s);

// Only the named particles (global ids), in the order given, without the removed ones: a small
// device gather (kernels/loops/tracked_particles.h). InputError for an id that never existed.
ParticleState download_tracked(DeviceState& s, const std::vector<int64_t>& ids,
                               const std::vector<RemovedParticle>& removed);

// The bonds in the order of the case's bonds, with the step each broke at.
BondState download_bonds(DeviceState& s);

// The energies: exact sums of per-particle terms (term_sums.h), independent of the thread count
// and the storage order.
EnergyReport total_kinetic_energy(DeviceState& s);
double total_gravitational_energy(DeviceState& s);   // -sum m g . x (J)
long contact_count(DeviceState& s);                  // touching particle pairs now
long wall_contact_count(DeviceState& s);             // touching particle-wall pairs now

}  // namespace odem
