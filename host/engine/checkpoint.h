// Checkpoints of a run (Simulation::save_checkpoint / load_checkpoint): the state by global ids
// (checkpoint_state.h: the same for any MPI rank count), the step and counters, the guards'
// state and the run history, in the checkpoint file of host/common/checkpoint_file.h (format
// version 2). The adapters that load the earlier format (version 1: one process's device arrays,
// on one rank only) are in checkpoint_legacy.h.
#pragma once
#include <optional>
#include <string>

#include "host/engine/simulation.h"
#include "host/engine/step_phases.h"

namespace odem {

// Writes the state of `run` and, when known, the history of the run's earlier processes.
// Collective on several ranks: rank 0 writes the file (atomically), every rank throws its
// OutputError if it could not.
void save_checkpoint(const std::string& path, StepPhases& run, const RunHistory* history);

// Restores `run` from a checkpoint of the same case (same particles, bonds and walls; else
// InputError, CollectiveInputError on several ranks) written by this or an earlier version, on
// any rank count; returns the run history it holds, nullopt for a checkpoint that predates it.
std::optional<RunHistory> load_checkpoint(const std::string& path, StepPhases& run);

}  // namespace odem
