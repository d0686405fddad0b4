// Running the odem binary of this build (ODEM_BINARY) from a test: start it, wait for it, read
// what it printed on stderr.
#pragma once
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace odem::test {

// The odem binary the tests run: this build's (ODEM_BINARY), or $ODEM_TEST_BINARY where set
// (perf/gpu_check.sh runs the tests from a bundle, away from the build folder).
inline const char* odem_binary() {
  const char* override_path = std::getenv("ODEM_TEST_BINARY");
  return override_path && *override_path ? override_path : ODEM_BINARY;
}

// Environment changes for a child: NAME=VALUE pairs; an empty VALUE removes NAME.
using Environment = std::vector<std::pair<std::string, std::string>>;

// Starts `odem ARGS...` with stdout and stderr sent to `log` (appended) and the environment
// changed by `env`; returns its pid.
inline pid_t start_odem(const std::vector<std::string>& args,
                        const std::string& log = "/dev/null", const Environment& env = {}) {
  const pid_t pid = fork();
  if (pid == 0) {
    for (const auto& [name, value] : env) {
      if (value.empty()) unsetenv(name.c_str());
      else setenv(name.c_str(), value.c_str(), 1);
    }
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (fd >= 0) {
      dup2(fd, STDOUT_FILENO);
      dup2(fd, STDERR_FILENO);
    }
    std::vector<char*> argv{const_cast<char*>(odem_binary())};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(odem_binary(), argv.data());
    _exit(127);
  }
  return pid;
}

// The exit code, or 128 + the signal that ended it.
inline int wait_exit_code(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

struct OdemResult {
  int code;
  std::string output;  // stdout and stderr
};

// Runs `odem ARGS...` to its end; `log` is a scratch file for its output.
inline OdemResult run_odem(const std::vector<std::string>& args, const std::string& log,
                           const Environment& env = {}) {
  std::remove(log.c_str());
  const int code = wait_exit_code(start_odem(args, log, env));
  std::ifstream in(log);
  std::ostringstream text;
  text << in.rdbuf();
  std::remove(log.c_str());
  return {code, text.str()};
}

}  // namespace odem::test
