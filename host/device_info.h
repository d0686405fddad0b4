// What the execution device is, in words, for `odem info` and summary.json.
#pragma once
#include <string>

namespace odem {

// The name and memory of offload device `device` ("NVIDIA H100 80GB HBM3, 79.1 GiB"), asked of
// the CUDA driver for the nvptx build (loaded at run time: the binary does not link libcuda);
// "x86_64 emulated device" for the host-device build; "" when unknown.
std::string offload_device_name(int device);

}  // namespace odem
