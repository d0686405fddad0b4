// The executable's folder and the Python tools beside it (install_paths.h).
#include "host/common/install_paths.h"

#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <vector>

#include "host/common/errors.h"

namespace odem {

std::string executable_folder() {
  char path[4096];
  const ssize_t n = readlink("/proc/self/exe", path, sizeof path - 1);
  if (n <= 0) return "";
  path[n] = '\0';
  const char* slash = std::strrchr(path, '/');
  return slash ? std::string(path, static_cast<std::size_t>(slash - path)) : "";
}

std::string python_tool(const std::string& name) {
  std::vector<std::string> folders;
  if (const char* dir = std::getenv("ODEM_PYTHON_DIR"); dir && *dir) folders.push_back(dir);
  const std::string exe = executable_folder();
  folders.push_back(exe + "/../share/odem/python");  // installed: <prefix>/bin/odem
  folders.push_back(exe + "/share/odem/python");     // the build folder: <build>/odem
  std::string looked;
  for (const std::string& f : folders) {
    const std::filesystem::path p = std::filesystem::path(f) / name;
    if (std::filesystem::is_regular_file(p)) return std::filesystem::weakly_canonical(p).string();
    looked += (looked.empty() ? "" : ", ") + f;
  }
  throw OutputError(name + " not found (looked in " + looked +
                    "; install odem with cmake --install, or set ODEM_PYTHON_DIR)");
}

}  // namespace odem
