// How idle OpenMP threads wait at a barrier. libgomp (GCC) spins up to 300000 times before it
// sleeps when OMP_WAIT_POLICY is unset; beside another process the spinning thread takes the core
// its partner needs, and a 2-thread run of the 50k bed ran 2.2-2.9x slower than with passive
// waiting (perf/RESULTS.md, "Threads beside a competing process"), while passive waiting costs
// 2 % on an idle machine. The runtime reads the variable when the program loads,
// so odem sets it and runs itself again, once, where the user has not chosen.
#pragma once
#include <string>

namespace odem {

// Where OMP_WAIT_POLICY is unset: sets it to "passive" and re-executes the program (argv as
// given); returns only if it was set already or the re-execution failed (then it is unset again
// and the runtime's default applies).
void choose_passive_waiting(char** argv);

struct WaitPolicy {
  std::string policy;  // "passive", "active", or "runtime default"
  std::string source;  // "odem" (set by choose_passive_waiting), "OMP_WAIT_POLICY" or "none"
};

// The policy in effect, for odem info and summary.json.
WaitPolicy openmp_wait_policy();

// "OpenMP wait policy: passive (odem's default; ...)\n", odem info's line.
std::string wait_policy_line();

}  // namespace odem
