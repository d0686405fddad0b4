// Checkpoints in the current format (checkpoint.h); the earlier formats: checkpoint_legacy.cpp.
#include "host/engine/checkpoint.h"

#include <cstring>
#include <type_traits>
#include <vector>

#include "host/common/checkpoint_file.h"
#include "host/common/errors.h"
#include "host/engine/checkpoint_legacy.h"

namespace odem {
namespace {

// Host values as a checkpoint blob (raw bytes, like the device arrays).
template <class T>
std::vector<uint8_t> blob_of(const std::vector<T>& values) {
  std::vector<uint8_t> blob(values.size() * sizeof(T));
  if (!blob.empty()) std::memcpy(blob.data(), values.data(), blob.size());
  return blob;
}

const std::vector<std::string> kIntegers = {"step", "particles", "bonds", "walls", "rebuilds",
                                            "broken_bonds"};

// The integers that say which case a checkpoint belongs to must match the case's.
void expect_same_case(const CheckpointData& data, const std::string& path, DeviceState& s) {
  auto expect = [&](const char* what, int64_t here) {
    if (data.integers.at(what) != here)
      throw InputError("checkpoint " + path + " has " + std::to_string(data.integers.at(what)) +
                       " " + what + ", the case has " + std::to_string(here) +
                       ": it belongs to another case");
  };
  expect("particles", static_cast<int64_t>(s.cfg.particles.size()));
  expect("bonds", s.bonds.size());
  expect("walls", static_cast<int64_t>(s.walls.size()));
}

// Every state array the checkpoint holds, uploaded with the size it has there.
void upload_state_arrays(const CheckpointData& data, const std::string& path, DeviceState& s) {
  s.for_each_state_array([&](const std::string& name, auto& array) {
    using T = std::remove_reference_t<decltype(*array.data())>;
    if (!data.blobs.count(name)) return;  // an array that the earlier formats lack
    const std::vector<uint8_t>& blob = data.blobs.at(name);
    if (blob.size() % sizeof(T) != 0)
      throw InputError("checkpoint " + path + ": array '" + name + "' has a broken length");
    array.resize(blob.size() / sizeof(T));
    array.upload(reinterpret_cast<const T*>(blob.data()), array.size());
  });
}

// The contact conventions of a case as a checkpoint stores them ([contact] history_update and
// history_reset, as integers).
std::vector<int64_t> contact_conventions(const SimulationConfig& c) {
  return {static_cast<int64_t>(c.history_update), static_cast<int64_t>(c.history_reset)};
}

// A run resumed under other contact conventions would change its physics at the resume step:
// refused, naming the keys and the values that resume it.
void expect_same_conventions(const CheckpointData& data, const std::string& path,
                             const SimulationConfig& c) {
  const bool recorded = data.blobs.count("contact.conventions") > 0;
  const std::vector<int64_t> saved = saved_contact_conventions(data, path);
  const std::vector<int64_t> here = contact_conventions(c);
  auto name = [](const char* const* names, int64_t k, int64_t n) {
    return k >= 0 && k < n ? std::string("\"") + names[k] + "\"" : std::to_string(k);
  };
  const char* keys[] = {"contact.history_update", "contact.history_reset"};
  const char* const* names[] = {kHistoryUpdateNames, kHistoryResetNames};
  for (int k = 0; k < 2; ++k) {
    if (saved[k] == here[k]) continue;
    throw InputError("checkpoint " + path + " was written with " + keys[k] + " = " +
                     name(names[k], saved[k], 2) +
                     (recorded ? "" : " (odem before it followed LIGGGHTS' conventions)") +
                     ", the case has " + name(names[k], here[k], 2) + ": resume it with --set '" +
                     keys[k] + "=" + name(names[k], saved[k], 2) + "'");
  }
}

// A checkpoint holds one process's device arrays: on several MPI ranks, one rank's part of the
// run, which no load could put together again. Refused there until the rank-independent format
// (issue 24) exists.
void refuse_on_several_ranks(const StepPhases& run, const char* what, const std::string& path) {
  if (!run.ranks.active()) return;
  throw CollectiveInputError(std::string(what) + " " + path + " on " + std::to_string(run.ranks.ranks()) +
                             " MPI ranks: checkpoints of a run shared by several ranks are not "
                             "available yet (issue 24); run on one rank to checkpoint");
}

}  // namespace

void save_checkpoint(const std::string& path, StepPhases& run, const RunHistory* history) {
  refuse_on_several_ranks(run, "checkpoint", path);
  CheckpointData data;
  data.integers = {{"step", run.step},
                   {"particles", static_cast<int64_t>(run.cfg.particles.size())},
                   {"bonds", run.bonds.size()},
                   {"walls", static_cast<int64_t>(run.walls.size())},
                   {"rebuilds", run.counters.rebuilds},
                   {"broken_bonds", run.counters.broken_bonds}};
  run.for_each_state_array([&](const std::string& name, auto& array) {
    std::vector<uint8_t>& blob = data.blobs[name];
    blob.resize(array.size() * sizeof(*array.data()));
    array.download(reinterpret_cast<std::remove_reference_t<decltype(*array.data())>*>(blob.data()),
                   array.size());
  });
  const GuardState& g = run.guards;
  data.blobs["guards.energy"] = blob_of(std::vector<double>{g.energy_reference, g.energy_at_start});
  data.blobs["guards.removed"] = blob_of(g.removed);
  data.blobs["counters.pool_growths"] = blob_of(std::vector<int64_t>{run.counters.pool_growths});
  data.blobs["contact.conventions"] = blob_of(contact_conventions(run.cfg));
  if (history) data.blobs["run.history"] = blob_of(std::vector<RunHistory>{*history});
  write_checkpoint_file(path, data);
}

std::optional<RunHistory> load_checkpoint(const std::string& path, StepPhases& run) {
  refuse_on_several_ranks(run, "resume from", path);
  std::vector<std::string> names, optional = optional_blob_names();
  run.for_each_state_array([&](const std::string& name, auto&) {
    (added_later(name) ? optional : names).push_back(name);
  });
  const CheckpointData data = read_checkpoint_file(path, kIntegers, names, optional);
  expect_same_case(data, path, run);
  expect_same_conventions(data, path, run.cfg);
  upload_state_arrays(data, path, run);
  run.particles.adopt_sizes();
  if (has_dense_wall_history(data)) adopt_dense_wall_history(data, path, run);
  else run.wall_list.adopt_sizes();
  if (has_slot_history(data)) adopt_slot_history(path, run);
  run.neighbors.adopt_sizes(/*with_far=*/data.blobs.count("neighbors.far_start") > 0);
  run.shares.zero_forces(run.neighbors.contacts());
  const std::optional<RunHistory> history =
      restore_later_blobs(data, path, run.guards, run.counters);
  run.step = data.integers.at("step");
  run.counters.rebuilds = data.integers.at("rebuilds");
  run.counters.broken_bonds = data.integers.at("broken_bonds");
  run.counters.pairs = run.neighbors.pairs();
  run.counters.direct_sums = run.neighbors.direct_sums();
  return history;
}

}  // namespace odem
