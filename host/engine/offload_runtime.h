// The OpenMP offload runtime around odem's kernels: which plugin an offload build needs, where it
// was found, and why no device is there when none is (host/engine/offload_runtime.cpp).
//
// Why this exists: clang-16's libomptarget loads its device plugin (libomptarget.rtl.x86_64.so,
// libomptarget.rtl.cuda.so, each also as *.nextgen.so) by bare name through libLLVM's
// dlopen, so the search uses libLLVM's own RUNPATH ($ORIGIN/../lib of /lib/x86_64-linux-gnu),
// then LD_LIBRARY_PATH and the system path: never the executable's RUNPATH or RPATH, and Debian
// keeps the plugins in /usr/lib/llvm-16/lib. LLVM 16 documents LD_LIBRARY_PATH as the way;
// odem's offload executables instead look there themselves (offload_runtime.cpp), so that they
// run on their device with no environment set.
#pragma once
#include <string>
#include <vector>

namespace odem {

// One time the runtime asked for a plugin of this build's kind.
struct PluginLookup {
  std::string name;      // as the runtime asked for it ("libomptarget.rtl.x86_64.nextgen.so")
  std::string found_at;  // the file that was loaded; empty when none was
  std::string error;     // why not, when not (the dynamic loader's message)
};

// The plugin this build's kernels need, in words ("libomptarget.rtl.x86_64[.nextgen].so, the
// emulated x86_64 device"); empty for the CPU build.
std::string offload_plugin_description();

// The folders a clang offload build searches after the dynamic loader's own search:
// <executable's folder>/../lib (a bundle or an installed prefix), then the folder of the
// compiler's offload runtime. Empty for GCC (libgomp searches the system path only) and the CPU
// build.
std::vector<std::string> offload_plugin_folders();

// Every request the runtime made for this build's plugin so far, in order.
std::vector<PluginLookup> offload_plugin_lookups();

// For host/engine/offload_dlopen.cpp (clang offload builds): whether `file` is a bare name of this
// build's plugin ("libomptarget.rtl.x86_64.nextgen.so"); the plugin loaded as asked or else from
// offload_plugin_folders(), with the lookup recorded; the C library's own dlopen.
bool is_offload_plugin_name(const char* file) noexcept;
void* load_offload_plugin(const char* file, int mode) noexcept;
using CLibraryDlopen = void* (*)(const char*, int);
CLibraryDlopen c_library_dlopen() noexcept;

// Why an offload build sees no device, several lines: what was looked for, where, what was
// found, and the fix. Empty for the CPU build.
std::string no_device_diagnosis();

}  // namespace odem
