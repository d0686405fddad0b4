// Where the kernels run, in words, for `odem info`, the log and summary.json (host/engine/device.cpp).
#pragma once
#include <string>

namespace odem {

// The execution device and who chose it.
struct ExecutionPlace {
  bool on_host = true;    // the kernels run on the initial device, the host CPU
  int device = 0;         // its OpenMP device number
  int devices_seen = 0;   // omp_get_num_devices()
  std::string chosen_by;  // "default", "--device", "ODEM_DEVICE", "CPU build" or "code"
  std::string name;       // "x86_64 emulated device", "NVIDIA H100 80GB HBM3, 79.1 GiB",
                          // "host CPU, 2 OpenMP threads"
  std::string plugin;     // the offload plugin file loaded (offload builds), else ""
};

// Chooses the execution device: `choice` is "host" or a device number; `source` names where it
// came from for the record and for messages ("--device", "ODEM_DEVICE"). Throws InputError for
// a value that is not a device of this machine.
void choose_execution_device(const std::string& choice, const std::string& source);

// The execution device, chosen by default if nothing chose it before (ODEM_DEVICE, else device
// 0 of an offload build). Throws DeviceUnavailable when an offload build has no device and was
// not told to use the host.
ExecutionPlace execution_place();

// "device 0 of 4 (x86_64 emulated device)", "host (host CPU, 2 OpenMP threads)".
std::string describe(const ExecutionPlace& place);

// The name and memory of offload device `device` ("NVIDIA H100 80GB HBM3, 79.1 GiB"), asked of
// the CUDA driver for the nvptx build (loaded at run time: the binary does not link libcuda);
// "x86_64 emulated device" for the host-device build; "" when unknown.
std::string offload_device_name(int device);

// The device a rank with node-local rank `node_rank` runs its kernels on by default when several
// ranks share a node (issue 24: one device each, chosen by its node-local rank): in an offload
// build device node_rank modulo omp_get_num_devices(), -1 when it sees none; the host
// (omp_get_initial_device()) in the CPU build. A query for `odem info`: it chooses nothing, and
// --device and ODEM_DEVICE do not enter it.
int default_device_for_node_rank(int node_rank);

// An offload build must not fall back to the CPU silently: throws DeviceUnavailable when it has
// no device (and was not told to use the host) or when a region does not run on the device it
// was asked for; says so on stderr (unless quiet) when it was told to use the host.
void verify_execution_device(bool quiet);

// The offload part of `odem info`: the plugin looked for and loaded (offload builds), the
// devices seen and the execution device (or why there is none), one "key: value" a line.
std::string offload_report();

}  // namespace odem
