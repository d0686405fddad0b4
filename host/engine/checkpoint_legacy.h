// The adapters that load checkpoints of earlier versions of the format (checkpoint.h reads the
// current one and calls these). Within format version 1 the versions are told apart by the
// blobs they hold:
// - the optional later blobs: what commits after 0b1d893 added, absent in earlier checkpoints
//   (tests/data/checkpoints/agreement_step2000_0b1d893.h5): the guards' state "guards.*" (c45d03a),
//   the wall list "walls.list.*" (6dfd450), the far region "neighbors.far_*" (176a12f, d644251),
//   "counters.pool_growths" (d644251) and "run.history" (383aba7);
// - the dense wall history: checkpoints before the wall list (6dfd450), e.g. 0b1d893's, hold a
//   wall history for every wall and particle;
// - the slot history: checkpoints from the far region (176a12f) to the contact pool (d644251),
//   e.g. tests/data/checkpoints/agreement_step60000_b224bdd.h5, hold a history and a contact
//   flag for every neighbour slot.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "host/common/checkpoint_file.h"
#include "host/engine/device_state.h"
#include "host/engine/guards.h"
#include "host/engine/simulation.h"

namespace odem {

// Format version 1 (the file's "version" attribute; version 2 is checkpoint_state.h): one
// process's device arrays by name (DeviceState::for_each_state_array), resumed on one rank only.
// The arrays to read (the optional ones into `optional`), and their upload into `s`.
std::vector<std::string> version1_blob_names(DeviceState& s, std::vector<std::string>& optional);
void restore_version1_arrays(const CheckpointData& data, const std::string& path, DeviceState& s);

// Whether a state array is one that later versions added (optional when reading).
bool added_later(const std::string& array_name);
// The other blobs that a checkpoint may lack: the later blobs and the dense wall history.
std::vector<std::string> optional_blob_names();

// The later blobs' values, where present; without them the defaults: no removed particles and
// the energy reference taken at the next check, no pool growths, no run history (nullopt).
// The contact conventions a checkpoint was written with ([contact] history_update, history_reset
// as integers, blob "contact.conventions"); one written before it existed (before odem followed
// LIGGGHTS' conventions, issue 29) had the objective update and the reset at separation.
std::vector<int64_t> saved_contact_conventions(const CheckpointData& data, const std::string& path);

std::optional<RunHistory> restore_later_blobs(const CheckpointData& data, const std::string& path,
                                              GuardState& guards, RunCounters& counters);

// A checkpoint from before the wall list: its dense wall history becomes the wall list.
bool has_dense_wall_history(const CheckpointData& data);
void adopt_dense_wall_history(const CheckpointData& data, const std::string& path, DeviceState& s);

// A checkpoint from before the contact pool holds a history and a flag for every slot.
bool has_slot_history(const CheckpointData& data);
void adopt_slot_history(const std::string& path, DeviceState& s);

}  // namespace odem
