// The checkpoint file of a run: attributes "format" = "odem-checkpoint", "version" = 1, the
// integers as int64 attributes on "/" and the byte arrays (the engine's raw device arrays,
// host/engine/device_state.h, saved by host/engine/checkpoint.h) as uint8 datasets in "/state".
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace odem {

// A checkpoint file: integer attributes and named byte arrays (the raw device arrays of a
// Simulation, host/engine/simulation.h), format "odem-checkpoint". Written atomically.
struct CheckpointData {
  std::map<std::string, int64_t> integers;
  std::map<std::string, std::vector<uint8_t>> blobs;
};
void write_checkpoint_file(const std::string& path, const CheckpointData& data);
// Reads the named attributes and blobs; a missing one, a wrong format or version: InputError.
// Optional blobs (added to the format later) are read where present and left out of `blobs`
// otherwise.
CheckpointData read_checkpoint_file(const std::string& path,
                                    const std::vector<std::string>& integer_names,
                                    const std::vector<std::string>& blob_names,
                                    const std::vector<std::string>& optional_blob_names = {});

}  // namespace odem
