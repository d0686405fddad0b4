// Execution device selection and raw device memory (see kernels/device_array.h).
#include <dlfcn.h>
#include <omp.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>

#include "../kernels/device_array.h"
#include "device_info.h"

namespace odem {

namespace {
#if defined(ODEM_OFFLOAD_DEVICE)
int g_device = -1;  // chosen on first use: device 0 if present, else the host
#endif
}  // namespace

int execution_device() {
#if defined(ODEM_OFFLOAD_DEVICE)
  if (g_device < 0) select_execution_device(omp_get_num_devices() > 0 ? 0 : omp_get_initial_device());
  return g_device;
#else
  return omp_get_initial_device();
#endif
}

void select_execution_device(int device) {
#if defined(ODEM_OFFLOAD_DEVICE)
  g_device = device;
  omp_set_default_device(device);
#else
  (void)device;
#endif
}

bool execution_device_is_host() { return execution_device() == omp_get_initial_device(); }

void* device_allocate(std::size_t bytes) {
#if defined(ODEM_OFFLOAD_DEVICE)
  void* p = omp_target_alloc(bytes ? bytes : 1, execution_device());
#else
  void* p = std::aligned_alloc(64, (bytes + 63) / 64 * 64 + 64);
#endif
  if (!p) throw std::bad_alloc();
  return p;
}

void device_free(void* p) {
#if defined(ODEM_OFFLOAD_DEVICE)
  omp_target_free(p, execution_device());
#else
  std::free(p);
#endif
}

void copy_host_to_device(void* device_dst, const void* host_src, std::size_t bytes) {
#if defined(ODEM_OFFLOAD_DEVICE)
  omp_target_memcpy(device_dst, host_src, bytes, 0, 0, execution_device(),
                    omp_get_initial_device());
#else
  std::memcpy(device_dst, host_src, bytes);
#endif
}

void copy_device_to_host(void* host_dst, const void* device_src, std::size_t bytes) {
#if defined(ODEM_OFFLOAD_DEVICE)
  omp_target_memcpy(host_dst, device_src, bytes, 0, 0, omp_get_initial_device(),
                    execution_device());
#else
  std::memcpy(host_dst, device_src, bytes);
#endif
}

std::string offload_device_name(int device) {
#if defined(ODEM_OFFLOAD_NVPTX)
  // CUDA driver API: cuInit, cuDeviceGet, cuDeviceGetName, cuDeviceTotalMem_v2 (all return 0 on
  // success). libomptarget numbers its CUDA devices as the driver does.
  void* cuda = dlopen("libcuda.so.1", RTLD_LAZY | RTLD_LOCAL);
  if (!cuda) return "";
  using Init = int (*)(unsigned);
  using Get = int (*)(int*, int);
  using Name = int (*)(char*, int, int);
  using Memory = int (*)(std::size_t*, int);
  const auto init = reinterpret_cast<Init>(dlsym(cuda, "cuInit"));
  const auto get = reinterpret_cast<Get>(dlsym(cuda, "cuDeviceGet"));
  const auto name = reinterpret_cast<Name>(dlsym(cuda, "cuDeviceGetName"));
  const auto memory = reinterpret_cast<Memory>(dlsym(cuda, "cuDeviceTotalMem_v2"));
  char text[256] = "";
  int handle = 0;
  std::size_t bytes = 0;
  if (init && get && name && init(0) == 0 && get(&handle, device) == 0 &&
      name(text, sizeof text - 32, handle) == 0 && memory && memory(&bytes, handle) == 0)
    std::snprintf(text + std::strlen(text), 32, ", %.1f GiB", bytes / 1073741824.0);
  dlclose(cuda);
  return text;
#elif defined(ODEM_OFFLOAD_DEVICE)
  (void)device;
  return "x86_64 emulated device";
#else
  (void)device;
  return "";
#endif
}

}  // namespace odem
