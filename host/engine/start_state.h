// Checks of a run's start state that the first step depends on (host/engine/start_state.cpp): every
// state that would make the first step non-finite, or start it from particles placed inside each
// other, is an input error (exit code 2) with its own message, before anything reaches the device.
#pragma once
#include <cstdint>
#include <optional>

#include "host/engine/config.h"

namespace odem {

// Two particles whose spheres overlap at the start.
struct StartOverlap {
  int64_t a = -1, b = -1;  // global ids, a < b
  double distance = 0.0;   // between the centres (m)
  double ratio = 0.0;      // overlap r_a + r_b - distance over the smaller radius
};

struct StartOverlaps {
  std::optional<StartOverlap> coincident;  // the first pair (by ids) at distance 0
  std::optional<StartOverlap> largest;     // the pair of the largest ratio
  long beyond_limit = 0;                   // pairs whose ratio exceeds the limit
};

// Every overlapping pair of `particles`, found in O(N) with a grid of cells of the largest
// diameter (a hash of the occupied cells: no array over the whole domain).
StartOverlaps find_start_overlaps(const ParticleSpec& particles, double limit);

// Throws InputError, naming the particle(s), material or key and the value, for: a time step or
// a material density or Young's modulus that is not positive and finite, a Poisson's ratio
// outside [0, 0.5); a non-finite position,
// velocity or angular velocity; a radius that is not positive and finite; a material index
// that does not exist; two particles at the same position (no contact direction); two
// particles overlapping by more than config.max_start_overlap of the smaller radius.
void check_start_state(const SimulationConfig& config);

}  // namespace odem
