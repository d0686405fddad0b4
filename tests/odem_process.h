// Running the odem binary of this build (ODEM_BINARY) from a test: start it, wait for it, read
// what it printed on stderr.
#pragma once
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace odem::test {

// Starts `odem ARGS...` with stdout and stderr sent to `log` (appended); returns its pid.
inline pid_t start_odem(const std::vector<std::string>& args,
                        const std::string& log = "/dev/null") {
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (fd >= 0) {
      dup2(fd, STDOUT_FILENO);
      dup2(fd, STDERR_FILENO);
    }
    std::vector<char*> argv{const_cast<char*>(ODEM_BINARY)};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(ODEM_BINARY, argv.data());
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
inline OdemResult run_odem(const std::vector<std::string>& args, const std::string& log) {
  std::remove(log.c_str());
  const int code = wait_exit_code(start_odem(args, log));
  std::ifstream in(log);
  std::ostringstream text;
  text << in.rdbuf();
  std::remove(log.c_str());
  return {code, text.str()};
}

}  // namespace odem::test
