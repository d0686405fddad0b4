// OMP_WAIT_POLICY chosen for the user where unset (wait_policy.h).
#include "host/common/wait_policy.h"

#include <unistd.h>

#include <cstdlib>
#include <string>

namespace odem {

namespace {
constexpr const char* kSetByOdem = "ODEM_WAIT_POLICY_SET";  // marks the re-executed process
}

void choose_passive_waiting(char** argv) {
  if (std::getenv("OMP_WAIT_POLICY")) return;
  setenv("OMP_WAIT_POLICY", "passive", 1);
  setenv(kSetByOdem, "passive", 1);
  execv("/proc/self/exe", argv);
  unsetenv("OMP_WAIT_POLICY");  // no re-execution: the runtime keeps the default it loaded with
  unsetenv(kSetByOdem);
}

WaitPolicy openmp_wait_policy() {
  const char* policy = std::getenv("OMP_WAIT_POLICY");
  if (!policy || !*policy) return {"runtime default", "none"};
  const char* by_odem = std::getenv(kSetByOdem);  // what odem set, if it did
  return {policy, by_odem && std::string(by_odem) == policy ? "odem" : "OMP_WAIT_POLICY"};
}

std::string wait_policy_line() {
  const WaitPolicy w = openmp_wait_policy();
  const std::string why = w.source == "odem" ? " (odem's default; OMP_WAIT_POLICY=active to spin)"
                          : w.source == "OMP_WAIT_POLICY" ? " (OMP_WAIT_POLICY)" : "";
  return "OpenMP wait policy: " + w.policy + why + "\n";
}

}  // namespace odem
