// The engine: owns the device-resident state of one run and advances it.
//
//   Simulation sim(config);      // validates geometry, uploads the state, builds neighbours
//   sim.advance(1000);           // 1000 steps of dt, all on the device
//   ParticleState s = sim.download();   // host copy in global-id order (output, analysis)
//
// Per step: kick+drift (returns max displacement) -> rebuild if > skin/2 (cell sort, reorder,
// Verlet list, history carried over) -> pair forces -> bond forces (if any) -> partner and bond
// shares + walls + gravity + kick.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "config.h"
#include "particle_state.h"

namespace odem {

struct RunCounters {
  long rebuilds = 0;       // neighbour-list builds (the initial one included)
  long pairs = 0;          // neighbour pairs in the current list
  double build_seconds = 0.0;  // wall time spent in rebuilds
  double force_seconds = 0.0;  // wall time in pair forces
  double assemble_seconds = 0.0;  // partner shares, walls, gravity, kick
  double integrate_seconds = 0.0; // kick and drift
  double bond_seconds = 0.0;      // bond forces and breakage
  long broken_bonds = 0;          // bonds broken so far
};

struct EnergyReport {
  double translational = 0.0;  // sum 1/2 m v^2 (J)
  double rotational = 0.0;     // sum 1/2 I w^2 (J)
  double total_kinetic() const { return translational + rotational; }
};

class Simulation {
 public:
  explicit Simulation(const SimulationConfig& config);
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  void advance(long steps);
  long step() const;
  double time() const;
  const SimulationConfig& config() const;

  ParticleState download() const;
  // Only the named particles (global ids), in the order given: a small device gather.
  ParticleState download(const std::vector<int64_t>& ids) const;
  EnergyReport kinetic_energy() const;    // device reduction, two scalars back
  double gravitational_energy() const;    // sum m g.(x) relative to origin, -m g . x (J)
  long contact_count() const;             // touching particle pairs now
  long wall_contact_count() const;        // touching particle-wall pairs now
  const RunCounters& counters() const;
  long bond_count() const;                // bonds at start (intact + broken)
  BondState download_bonds() const;       // in the order of config().bonds
  std::size_t device_bytes() const;       // memory held on the execution device

  // The complete state (particles in storage order, neighbour list, contact and bond history,
  // step): a run continued from it is bitwise identical to one that never stopped. The
  // checkpoint must come from the same case (the constructor's config); throws InputError.
  void save_checkpoint(const std::string& path) const;
  void load_checkpoint(const std::string& path);

  // Force a neighbour rebuild (and re-sort) at the next step, e.g. to test history carry-over.
  void request_rebuild();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace odem
