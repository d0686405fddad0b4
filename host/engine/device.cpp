// Execution device selection and raw device memory (see kernels/core/device_array.h and
// host/engine/device_info.h).
#include <dlfcn.h>
#include <omp.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>
#include <sstream>
#include <string>

#include "kernels/core/device_array.h"
#include "host/engine/device_info.h"
#include "host/common/errors.h"
#include "host/engine/offload_runtime.h"

namespace odem {

namespace {

int g_device = -1;            // the execution device; -1 until chosen
std::string g_chosen_by;      // who chose it (ExecutionPlace::chosen_by)

// The device a choice names ("host" or an OpenMP device number), for `source`.
int parse_device_choice(const std::string& choice, const std::string& source) {
  if (choice == "host") return omp_get_initial_device();
  char* end = nullptr;
  const long d = std::strtol(choice.c_str(), &end, 10);
  if (choice.empty() || *end != '\0' || d < 0)
    throw InputError(source + " '" + choice + "': expected 'host' or a device number");
#if defined(ODEM_OFFLOAD_DEVICE)
  const int seen = omp_get_num_devices();
  if (d >= seen)
    throw InputError(source + " " + choice + ": this machine shows " + std::to_string(seen) +
                     " offload device(s); use 'host' for the CPU path" +
                     (seen == 0 ? "\n" + no_device_diagnosis() : std::string()));
  return static_cast<int>(d);
#else
  throw InputError(source + " " + choice + ": this is the CPU build (ODEM_OFFLOAD=none); only "
                   "'host' is possible");
#endif
}

// The default: ODEM_DEVICE when set; in an offload build device 0, and no device is an error
// (never a silent run on the CPU); the CPU build runs on the host.
void choose_default_device() {
  const char* env = std::getenv("ODEM_DEVICE");
  if (env && *env) {
    choose_execution_device(env, "ODEM_DEVICE");
    return;
  }
#if defined(ODEM_OFFLOAD_DEVICE)
  if (omp_get_num_devices() == 0) throw DeviceUnavailable("no offload device: " + no_device_diagnosis());
  select_execution_device(0);
  g_chosen_by = "default";
#else
  select_execution_device(omp_get_initial_device());
  g_chosen_by = "CPU build";
#endif
}

}  // namespace

void choose_execution_device(const std::string& choice, const std::string& source) {
  select_execution_device(parse_device_choice(choice, source));
  g_chosen_by = source;
}

int execution_device() {
  if (g_device < 0) choose_default_device();
  return g_device;
}

void select_execution_device(int device) {
  g_device = device;
  g_chosen_by = "code";
#if defined(ODEM_OFFLOAD_DEVICE)
  omp_set_default_device(device);
#endif
}

bool execution_device_is_host() { return execution_device() == omp_get_initial_device(); }

ExecutionPlace execution_place() {
  ExecutionPlace p;
  p.device = execution_device();
  p.on_host = p.device == omp_get_initial_device();
  p.devices_seen = omp_get_num_devices();
  p.chosen_by = g_chosen_by;
  p.name = p.on_host ? "host CPU, " + std::to_string(omp_get_max_threads()) + " OpenMP threads"
                     : offload_device_name(p.device);
#if defined(ODEM_OFFLOAD_DEVICE)
  for (const PluginLookup& l : offload_plugin_lookups())
    if (!l.found_at.empty()) p.plugin = l.found_at;
#endif
  return p;
}

std::string describe(const ExecutionPlace& p) {
  std::ostringstream s;
  if (p.on_host) {
    s << "host (" << p.name << ")";
#if defined(ODEM_OFFLOAD_DEVICE)
    s << ", chosen by " << p.chosen_by << ": this offload build runs its kernels on the CPU";
#endif
  } else {
    s << "device " << p.device << " of " << p.devices_seen;
    if (!p.name.empty()) s << " (" << p.name << ")";
  }
  return s.str();
}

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

void verify_execution_device(bool quiet) {
  const ExecutionPlace place = execution_place();
#if defined(ODEM_OFFLOAD_DEVICE)
  if (place.on_host) {
    if (!quiet)
      std::fprintf(stderr, "odem: kernels run on the host CPU, not on an offload device (%s)\n",
                   place.chosen_by == "ODEM_DEVICE" ? "ODEM_DEVICE=host" : "--device host");
    return;
  }
  int on_host = 1;
#pragma omp target map(from : on_host) device(place.device)
  on_host = omp_is_initial_device();
  if (on_host)
    throw DeviceUnavailable("offload device " + std::to_string(place.device) +
                                  " is listed but a target region ran on the host");
#else
  (void)place;
  (void)quiet;
#endif
}

int default_device_for_node_rank(int node_rank) {
#if defined(ODEM_OFFLOAD_DEVICE)
  const int seen = omp_get_num_devices();
  return seen > 0 ? node_rank % seen : -1;
#else
  (void)node_rank;
  return omp_get_initial_device();
#endif
}

std::string offload_report() {
  std::ostringstream s;
#if defined(ODEM_OFFLOAD_DEVICE)
  s << "offload plugin: " << offload_plugin_description() << "\n";
  for (const PluginLookup& l : offload_plugin_lookups())
    if (!l.found_at.empty()) s << "offload plugin loaded: " << l.found_at << "\n";
#endif
  s << "offload devices seen: " << omp_get_num_devices() << "\n";
  try {
    const std::string where = describe(execution_place());
    s << "execution device: " << where << "\n";
  } catch (const DeviceUnavailable& e) {
    s << "execution device: none: odem run stops with exit code 5 unless told --device host or "
         "ODEM_DEVICE=host\n"
      << e.what() << "\n";
  }
  return s.str();
}

}  // namespace odem
