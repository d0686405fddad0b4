// The files a run writes into its output directory:
//   timeseries.csv     one row per tracked particle every output.track_every steps
//   summary.json       written at the end (atomically)
//   snapshot_<step>.h5 particle snapshots (snapshot.h), with snapshots.xdmf indexing them
#pragma once
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "particle_state.h"
#include "snapshot.h"

namespace odem {

// Appends rows to <dir>/timeseries.csv. This is the only output that is not replaced atomically:
// it grows during the run and is flushed after every append, so a crash can leave at most the
// rows of one append incomplete (resuming a run is to truncate it to the checkpoint's step).
class TimeseriesWriter {
 public:
  static constexpr const char* kHeader =
      "step,t,id,x,y,z,vx,vy,vz,wx,wy,wz,fx,fy,fz,tx,ty,tz";

  // Creates `dir` if needed and starts the file (truncated) with the header. Throws OutputError.
  explicit TimeseriesWriter(const std::string& dir);

  // One row per particle of `tracked` (position, velocity, angular velocity, force, torque), every
  // number with 17 significant digits so that it reads back bitwise. Throws OutputError.
  void append(long step, double t, const ParticleState& tracked);

  // Pushes buffered rows to the operating system. Throws OutputError.
  void flush();

  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file_;
};

// Writes `summary` to `path` atomically, pretty-printed with an indent of 2. Throws OutputError.
void write_summary(const std::string& path, const nlohmann::json& summary);

// The snapshots of one run: <dir>/snapshot_<step, 9 digits>.h5, and <dir>/snapshots.xdmf
// rewritten (atomically) after each one so that ParaView can open the series at any time.
class SnapshotSeries {
 public:
  explicit SnapshotSeries(std::string dir);  // creates `dir` if needed; throws OutputError

  // Writes the snapshot of `step` and the index. Writing the same step again replaces its entry.
  const SnapshotInfo& write(const ParticleState& state, double time, long step);

  static std::string file_name(long step);  // "snapshot_000000042.h5"
  const std::string& dir() const { return dir_; }
  const std::vector<SnapshotInfo>& snapshots() const { return snapshots_; }

 private:
  std::string dir_;
  std::vector<SnapshotInfo> snapshots_;
};

}  // namespace odem
