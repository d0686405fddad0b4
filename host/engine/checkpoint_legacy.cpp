// The adapters for checkpoints of earlier versions (checkpoint_legacy.h says which serves which).
#include "host/engine/checkpoint_legacy.h"

#include <type_traits>

#include "host/common/errors.h"

namespace odem {
namespace {

// The wall history in checkpoints before the wall list: one array per field, index w * n + i.
const std::string kDenseWallHistory = "walls.history.";

}  // namespace

std::vector<std::string> version1_blob_names(DeviceState& s, std::vector<std::string>& optional) {
  std::vector<std::string> names;
  optional = optional_blob_names();
  s.for_each_state_array([&](const std::string& name, auto&) {
    (added_later(name) ? optional : names).push_back(name);
  });
  return names;
}

void restore_version1_arrays(const CheckpointData& data, const std::string& path, DeviceState& s) {
  s.for_each_state_array([&](const std::string& name, auto& array) {
    using T = std::remove_reference_t<decltype(*array.data())>;
    if (!data.blobs.count(name)) return;  // an array that the earlier versions lack
    const std::vector<T> values = values_of<T>(data.blobs.at(name), name, path);
    array.resize(values.size());
    array.upload(values.data(), values.size());
  });
  s.particles.adopt_sizes();
  if (has_dense_wall_history(data)) adopt_dense_wall_history(data, path, s);
  else s.wall_list.adopt_sizes();
  if (has_slot_history(data)) adopt_slot_history(path, s);
  s.neighbors.adopt_sizes(/*with_far=*/data.blobs.count("neighbors.far_start") > 0);
  s.shares.zero_forces(s.neighbors.contacts());
}

bool added_later(const std::string& name) {
  return name.rfind("walls.list.", 0) == 0 || name == "neighbors.far_start" ||
         name == "neighbors.far_contact";
}

std::vector<std::string> optional_blob_names() {
  std::vector<std::string> names = {"guards.energy", "guards.removed", "walls.touching",
                                    "counters.pool_growths", "run.history", "contact.conventions"};
  for (int k = 0; k < 6; ++k) names.push_back(kDenseWallHistory + std::to_string(k));
  return names;
}

std::vector<int64_t> saved_contact_conventions(const CheckpointData& data, const std::string& path) {
  if (data.blobs.count("contact.conventions"))
    return values_of<int64_t>(data, "contact.conventions", path, 2);
  return {static_cast<int64_t>(HistoryUpdate::objective),
          static_cast<int64_t>(HistoryReset::at_separation)};
}

std::optional<RunHistory> restore_later_blobs(const CheckpointData& data, const std::string& path,
                                              GuardState& guards, RunCounters& counters) {
  if (data.blobs.count("guards.energy")) {
    const std::vector<double> energy = values_of<double>(data, "guards.energy", path, 2);
    guards.energy_reference = energy[0];
    guards.energy_at_start = energy[1];
  }
  if (data.blobs.count("guards.removed"))
    guards.removed = values_of<RemovedParticle>(data.blobs.at("guards.removed"), "guards.removed", path);
  if (data.blobs.count("counters.pool_growths"))
    counters.pool_growths = values_of<int64_t>(data, "counters.pool_growths", path, 1)[0];
  if (!data.blobs.count("run.history")) return std::nullopt;
  return values_of<RunHistory>(data, "run.history", path, 1)[0];
}

bool has_dense_wall_history(const CheckpointData& data) {
  return !data.blobs.count("walls.list.start");
}

void adopt_dense_wall_history(const CheckpointData& data, const std::string& path, DeviceState& s) {
  const std::size_t dense = s.walls.size() * s.particles.size();
  std::vector<double> fields[6];
  for (int k = 0; k < 6; ++k) {
    const std::string name = kDenseWallHistory + std::to_string(k);
    if (!data.blobs.count(name) || !data.blobs.count("walls.touching"))
      throw InputError("checkpoint " + path + " has no wall contact history (neither "
                       "'walls.list.*' nor '" + name + "')");
    fields[k] = values_of<double>(data.blobs.at(name), name, path);
    if (fields[k].size() != dense)
      throw InputError("checkpoint " + path + ": array '" + name + "' has a broken length");
  }
  const std::vector<uint8_t>& touching = data.blobs.at("walls.touching");
  if (touching.size() != dense)
    throw InputError("checkpoint " + path + ": array 'walls.touching' has a broken length");
  s.wall_list.adopt_dense_history(s.particles.view(), s.walls.data(), static_cast<int>(s.walls.size()),
                                  s.skin, fields, touching);
}

bool has_slot_history(const CheckpointData& data) {
  return data.blobs.count("neighbors.far_start") > 0 && !data.blobs.count("neighbors.far_contact");
}

void adopt_slot_history(const std::string& path, DeviceState& s) {
  const std::size_t pairs = s.neighbors.stored_slots();
  for (int k = 0; k < PairHistory::kFields; ++k)
    if (s.neighbors.history().field(k).size() != pairs)
      throw InputError("checkpoint " + path + ": array 'neighbors.history." + std::to_string(k) +
                       "' has a broken length");
  if (s.shares.touching_array().size() != pairs)
    throw InputError("checkpoint " + path + ": array 'shares.touching' has a broken length");
  s.neighbors.adopt_slot_history(s.shares.touching_array(), s.cfg.contact_pool);
}

}  // namespace odem
