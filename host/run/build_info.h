// What `odem info` prints (and log.txt's header repeats): the build, the MPI library, the
// OpenMP runtime, the offload target and devices; under mpirun the layout of the ranks.
#pragma once
#include <string>

namespace odem {

// Build options, offload target and devices seen, MPI library: this process's view, one
// "key: value" a line. Local (no MPI communication): any rank may call it alone.
std::string build_info();

// The ranks of this job, gathered to rank 0 (collective: every rank must call it): on rank 0 of
// R > 1 ranks "mpi ranks: R on N node(s)" and a line a rank, in rank order, with its host name,
// node-local rank, OpenMP threads, the CPUs it may run on and the device it would use
// (default_device_for_node_rank, host/engine/device_info.h); "" on the other ranks and on one
// rank.
std::string rank_layout();

}  // namespace odem
