// Checkpoints of a run (Simulation::save_checkpoint / load_checkpoint): the device state arrays
// by name (DeviceState::for_each_state_array), the step and counters, the guards' state and the
// run history, in the checkpoint file of host/common/checkpoint_file.h. This is the current
// format; the adapters that load the earlier ones are in checkpoint_legacy.h.
#pragma once
#include <optional>
#include <string>

#include "host/engine/simulation.h"
#include "host/engine/step_phases.h"

namespace odem {

// Writes the state of `run` and, when known, the history of the run's earlier processes.
void save_checkpoint(const std::string& path, StepPhases& run, const RunHistory* history);

// Restores `run` from a checkpoint of the same case (same particles, bonds and walls; else
// InputError) written by this or an earlier version; returns the run history it holds, nullopt
// for a checkpoint that predates it.
std::optional<RunHistory> load_checkpoint(const std::string& path, StepPhases& run);

}  // namespace odem
