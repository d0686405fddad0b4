// dlopen() of a clang offload executable, so that it finds its offload plugin with no
// environment set (host/engine/offload_runtime.h says why it would not).
//
// The dynamic linker binds every library's dlopen calls to the executable's definition first (the
// symbol is exported, CMakeLists.txt), so libomptarget's request for its plugin by bare name
// comes here: load_offload_plugin() tries it as asked (LD_LIBRARY_PATH and the system path keep
// precedence), then beside the executable and in the compiler's runtime folder. Every other
// request goes on to the C library by a tail call, a jump ([[clang::musttail]]): glibc's dlopen
// takes the calling library from its return address, for that library's RUNPATH and namespace,
// and the jump leaves the original caller's there, so those requests are served exactly as
// without odem. (A plain call would make the executable the caller: libomp's own request for
// "libomp.so" would then find a second copy through the executable's RUNPATH.)
//
// This file does not include <dlfcn.h>: it declares dlopen noexcept, and the terminate scope a
// noexcept function implies keeps clang from compiling the tail call as a jump.
#if defined(ODEM_OFFLOAD_DEVICE) && defined(__clang__)
#include "host/engine/offload_runtime.h"

extern "C" void* dlopen(const char* file, int mode) {
  if (odem::is_offload_plugin_name(file)) return odem::load_offload_plugin(file, mode);
  [[clang::musttail]] return odem::c_library_dlopen()(file, mode);
}
#endif
