// A fresh, empty folder under the system's temporary folder for one test: <tmp>/odem_<prefix>_<tag>_<pid>.
#pragma once
#include <unistd.h>

#include <filesystem>
#include <string>

namespace odem::test {

inline std::string scratch_dir(const std::string& prefix, const std::string& tag) {
  const std::filesystem::path d = std::filesystem::temp_directory_path() /
                                  ("odem_" + prefix + "_" + tag + "_" + std::to_string(getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d.string();
}

}  // namespace odem::test
