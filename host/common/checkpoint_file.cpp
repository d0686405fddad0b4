// The checkpoint file (host/common/checkpoint_file.h), an HDF5 file built in memory and written
// atomically (host/common/hdf5_file.h, host/common/atomic_file.h).
#include "host/common/checkpoint_file.h"

#include "host/common/atomic_file.h"
#include "host/common/errors.h"
#include "host/common/hdf5_file.h"

namespace odem {

namespace {
constexpr const char* kCheckpointFormat = "odem-checkpoint";

// The format and version attributes of an open checkpoint, checked; returns the version.
int32_t checked_version(hdf5::FileReader& in, const std::string& path) {
  const std::string format = in.string_attribute("format");
  if (format != kCheckpointFormat)
    throw InputError("checkpoint " + path + ": attribute 'format' is '" + format +
                     "', expected '" + kCheckpointFormat + "'");
  const int32_t version = in.attribute<int32_t>("version");
  if (version < kOldestCheckpointVersion || version > kCheckpointVersion)
    throw InputError("checkpoint " + path + ": unsupported version " + std::to_string(version) +
                     " (this odem reads versions " + std::to_string(kOldestCheckpointVersion) +
                     " to " + std::to_string(kCheckpointVersion) +
                     "); delete it to start the run afresh");
  return version;
}
}  // namespace

void write_checkpoint_file(const std::string& path, const CheckpointData& data) {
  hdf5::QuietHdf5 quiet;
  std::size_t bytes = 64 << 10;
  for (const auto& [name, blob] : data.blobs) bytes += blob.size() + 1024;
  hdf5::FileImageWriter out(path, bytes, "checkpoint");
  out.string_attribute("format", kCheckpointFormat);
  out.attribute<int32_t>("version", kCheckpointVersion);
  out.string_attribute("odem_version", ODEM_VERSION);  // the odem that wrote it
  for (const auto& [name, value] : data.integers) out.attribute<int64_t>(name.c_str(), value);
  out.begin_group("state");
  for (const auto& [name, blob] : data.blobs) out.column(name.c_str(), blob);
  out.end_group();
  write_file_atomically(path, out.finish());
}

int32_t read_checkpoint_version(const std::string& path) {
  hdf5::QuietHdf5 quiet;
  hdf5::FileReader in(path, "checkpoint");
  return checked_version(in, path);
}

CheckpointData read_checkpoint_file(const std::string& path,
                                    const std::vector<std::string>& integer_names,
                                    const std::vector<std::string>& blob_names,
                                    const std::vector<std::string>& optional_blob_names) {
  hdf5::QuietHdf5 quiet;
  hdf5::FileReader in(path, "checkpoint");
  checked_version(in, path);
  CheckpointData data;
  for (const std::string& name : integer_names)
    data.integers[name] = in.attribute<int64_t>(name.c_str());
  in.open_group("state");
  for (const std::string& name : blob_names) in.bytes(name.c_str(), data.blobs[name]);
  for (const std::string& name : optional_blob_names)
    if (in.has_dataset(name.c_str())) in.bytes(name.c_str(), data.blobs[name]);
  return data;
}

}  // namespace odem
