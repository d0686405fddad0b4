// Running a shell command from a test (a Python tool, cmake --install): its exit status and what
// it printed on stdout and stderr.
#pragma once
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace odem::test {

// Runs `command` with stdout + stderr in `output`; returns its exit status (-1 if it did not exit).
inline int run_shell(const std::string& command, std::string& output) {
  const std::filesystem::path log =
      std::filesystem::temp_directory_path() / ("odem_test_shell_" + std::to_string(getpid()));
  const int status = std::system((command + " > '" + log.string() + "' 2>&1").c_str());
  std::ifstream f(log);
  std::stringstream s;
  s << f.rdbuf();
  output = s.str();
  std::filesystem::remove(log);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace odem::test
