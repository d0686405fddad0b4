// HDF5 snapshots of the particle state, with an XDMF index beside them for ParaView.
//
// File layout (one file per snapshot, written to a temporary name and renamed):
//   attributes on "/":  format = "odem-snapshot", version = 1, time (s), step
//   /particles/id                int64  [N]
//   /particles/position          double [N][3]
//   /particles/velocity          double [N][3]
//   /particles/angular_velocity  double [N][3]
//   /particles/force             double [N][3]
//   /particles/torque            double [N][3]
//   /particles/radius            double [N]
//   /particles/material          int32  [N]
//   /particles/flags             int32  [N]
#pragma once
#include <string>
#include <vector>

#include "particle_state.h"

namespace odem {

struct SnapshotInfo {
  std::string file;  // name relative to the run directory
  double time = 0.0;
  long step = 0;
  std::size_t particles = 0;
};

// Writes `state` to `path` atomically. Throws OutputError.
void write_snapshot(const std::string& path, const ParticleState& state, double time, long step);

// Reads a snapshot written by write_snapshot. Throws InputError naming the file and what is wrong.
ParticleState read_snapshot(const std::string& path, double* time = nullptr, long* step = nullptr);

// Writes the XDMF time series that points at the snapshot files (atomically).
void write_xdmf(const std::string& path, const std::vector<SnapshotInfo>& snapshots);

}  // namespace odem
