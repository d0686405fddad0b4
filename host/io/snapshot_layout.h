// What the two snapshot writers share (snapshot.cpp: one process's file image;
// snapshot_shared.cpp: one file written by every MPI rank).
#pragma once
#include "host/common/hdf5_file.h"

namespace odem {

// The attributes on "/" (snapshot.h): format, version, odem_version, time, step.
void write_snapshot_attributes(hdf5::FileWriter& out, double time, long step);

}  // namespace odem
