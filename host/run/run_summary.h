// summary.json of a run that reached its end (host/run/run_driver.cpp; the crater analysis adds
// its section after). On several MPI ranks every rank calls run_summary (it reduces and gathers
// over the ranks) and rank 0's is the complete one, the one written.
#pragma once
#include <cstddef>
#include <nlohmann/json.hpp>

#include "host/engine/config.h"
#include "host/engine/simulation.h"
#include "host/run/segment_clock.h"

namespace odem {

nlohmann::json vec_json(Vec3 v);

// What the run driver knows of the run beside the simulation.
struct RunFacts {
  double setup_seconds = 0;   // from the start of the set-up to the first step
  double bonds_total = 0;     // bonds at the start (intact + broken)
  std::size_t snapshots = 0;  // snapshots written, counting those of earlier segments
  long total_steps = 0;       // the case's steps (the run may stop earlier, at rest)
};

nlohmann::json run_summary(const Simulation& sim, const SimulationConfig& config,
                           const RunFacts& facts, const SegmentClock& clock);

}  // namespace odem
