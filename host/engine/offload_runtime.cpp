// The offload runtime's plugin: found without help from the environment, and explained when no
// device is there (see offload_runtime.h for why).
//
// The plugin search itself: load_offload_plugin(), which host/engine/offload_dlopen.cpp calls for the
// runtime's requests; GCC's libgomp finds its plugin on the system path and needs none of it.
#include "host/engine/offload_runtime.h"

#include <dlfcn.h>
#include <link.h>
#include <strings.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <mutex>
#include <sstream>

#include "host/common/install_paths.h"

namespace odem {

namespace {

#if defined(ODEM_OFFLOAD_DEVICE)
constexpr const char* kPluginPrefix = ODEM_OFFLOAD_PLUGIN_PREFIX;
#endif

#if !defined(ODEM_OFFLOAD_DEVICE) || defined(__clang__)
// The requests load_offload_plugin() saw (none in the CPU build).
std::mutex& lookups_mutex() {
  static std::mutex m;
  return m;
}

std::vector<PluginLookup>& lookups() {
  static std::vector<PluginLookup> l;
  return l;
}
#endif

#if defined(ODEM_OFFLOAD_DEVICE)
// The file a handle from dlopen was loaded from.
std::string loaded_file(void* handle) {
  struct link_map* map = nullptr;
  if (dlinfo(handle, RTLD_DI_LINKMAP, &map) == 0 && map && map->l_name) return map->l_name;
  return "";
}
#endif

}  // namespace

#if defined(ODEM_OFFLOAD_DEVICE) && defined(__clang__)
bool is_offload_plugin_name(const char* file) noexcept {
  return file && !std::strchr(file, '/') &&
         std::strncmp(file, kPluginPrefix, std::strlen(kPluginPrefix)) == 0;
}
#endif

std::vector<std::string> offload_plugin_folders() {
  std::vector<std::string> folders;
#if defined(ODEM_OFFLOAD_DEVICE) && defined(__clang__)
  const std::string exe = executable_folder();
  if (!exe.empty()) folders.push_back(exe + "/../lib");
  folders.push_back(ODEM_OFFLOAD_RUNTIME_DIR);
#endif
  return folders;
}

std::vector<PluginLookup> offload_plugin_lookups() {
#if defined(ODEM_OFFLOAD_DEVICE) && !defined(__clang__)
  // GCC: libgomp loads its plugin itself; asked here whether it is loaded, or can be.
  PluginLookup l;
  l.name = kPluginPrefix + std::string(".so.1");
  void* handle = dlopen(l.name.c_str(), RTLD_LAZY | RTLD_NOLOAD);
  if (!handle) handle = dlopen(l.name.c_str(), RTLD_LAZY | RTLD_LOCAL);
  if (handle) {
    l.found_at = loaded_file(handle);
    dlclose(handle);
  } else {
    const char* e = dlerror();
    l.error = e ? e : "not found";
  }
  return {l};
#else
  const std::lock_guard<std::mutex> lock(lookups_mutex());
  return lookups();
#endif
}

std::string offload_plugin_description() {
#if defined(ODEM_OFFLOAD_NVPTX) && defined(__clang__)
  return "libomptarget.rtl.cuda[.nextgen].so (clang-16's CUDA plugin, which loads the NVIDIA "
         "driver's libcuda.so.1)";
#elif defined(ODEM_OFFLOAD_NVPTX)
  return "libgomp-plugin-nvptx.so.1 (GCC's nvptx plugin, which loads the NVIDIA driver's "
         "libcuda.so.1)";
#elif defined(ODEM_OFFLOAD_DEVICE)
  return "libomptarget.rtl.x86_64[.nextgen].so (clang-16's emulated x86_64 device)";
#else
  return "";
#endif
}

std::string no_device_diagnosis() {
#if defined(ODEM_OFFLOAD_DEVICE)
  std::ostringstream s;
  s << "this is an offload build (ODEM_OFFLOAD=" << ODEM_OFFLOAD_NAME << ") and the OpenMP "
    << "offload runtime found no device.\n";
  const char* policy = std::getenv("OMP_TARGET_OFFLOAD");
  if (policy && strcasecmp(policy, "DISABLED") == 0)
    s << "  cause: OMP_TARGET_OFFLOAD=DISABLED turns offloading off\n";
  s << "  plugin needed: " << offload_plugin_description() << "\n";
  const std::vector<PluginLookup> seen = offload_plugin_lookups();
  bool loaded = false;
  for (const PluginLookup& l : seen) {
    if (!l.found_at.empty()) {
      loaded = true;
      s << "  loaded: " << l.found_at << "\n";
    } else {
      s << "  not found: " << l.name << " (" << l.error << ")\n";
    }
  }
  if (seen.empty()) {
    s << "  the runtime asked for no plugin of this kind (offloading disabled, or another "
         "runtime library than the one this build links)\n";
  } else {
    s << "  looked in: LD_LIBRARY_PATH, the system library path";
    for (const std::string& f : offload_plugin_folders()) s << ", " << f;
    s << "\n";
  }
#if defined(ODEM_OFFLOAD_NVPTX)
  if (loaded || seen.empty()) {
    void* cuda = dlopen("libcuda.so.1", RTLD_LAZY | RTLD_LOCAL);
    if (!cuda) {
      const char* e = dlerror();
      s << "  the NVIDIA driver library libcuda.so.1 cannot be loaded (" << (e ? e : "?")
        << "): no driver on this machine\n";
    } else {
      s << "  the NVIDIA driver (" << loaded_file(cuda) << ") is there but shows no GPU: "
        << "check nvidia-smi and CUDA_VISIBLE_DEVICES\n";
      dlclose(cuda);
    }
  }
#endif
  if (!loaded && !seen.empty())
    s << "  fix: install the offload runtime (Debian: libomp-16-dev for clang-16, "
         "gcc-12-offload-nvptx for GCC) or put the folder that holds the plugin on "
         "LD_LIBRARY_PATH\n";
  s << "  to run the kernels on the host CPU on purpose: --device host, or ODEM_DEVICE=host in "
       "the environment (batch jobs)";
  return s.str();
#else
  return "";
#endif
}

}  // namespace odem

#if defined(ODEM_OFFLOAD_DEVICE) && defined(__clang__)
namespace odem {

// A plain pointer, no guarded static (two threads storing the same value is harmless).
CLibraryDlopen c_library_dlopen() noexcept {
  static CLibraryDlopen next = nullptr;
  if (!next) next = reinterpret_cast<CLibraryDlopen>(dlsym(RTLD_NEXT, "dlopen"));
  return next;
}

void* load_offload_plugin(const char* file, int mode) noexcept {
  const CLibraryDlopen next = c_library_dlopen();
  PluginLookup lookup;
  lookup.name = file;
  void* handle = next(file, mode);
  if (!handle) {
    const char* first_error = dlerror();
    const std::string asked_error = first_error ? first_error : "not found";
    for (const std::string& folder : offload_plugin_folders()) {
      handle = next((folder + "/" + file).c_str(), mode);
      if (handle) break;
    }
    if (!handle) {
      lookup.error = asked_error;
      (void)dlerror();
      next(file, mode);  // the caller reads dlerror(): the message of the request as made
    }
  }
  if (handle) lookup.found_at = loaded_file(handle);
  if (!(mode & RTLD_NOLOAD)) {
    const std::lock_guard<std::mutex> lock(lookups_mutex());
    lookups().push_back(lookup);
  }
  return handle;
}

}  // namespace odem
#endif
