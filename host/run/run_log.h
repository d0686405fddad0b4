// What a run tells while it runs, on stderr and in <output dir>/log.txt:
//   log.txt   the command line, odem's version and build (odem info), the device and the case
//             at the start (appended to when resuming), a progress line every output.log_every
//             seconds of wall time and at the end, and the final line (or why the run stopped);
//   stderr    on a terminal the one-line display rewritten in place every output.progress_every
//             seconds (as before); elsewhere (a batch job, nohup, CI) the same plain lines as
//             log.txt, every output.log_every seconds. --quiet: nothing on stderr, log.txt as
//             always.
// A progress line: step/total, simulated time, % done, particle-steps/s, ETA, kinetic energy,
// contacts, broken bonds.
#pragma once
#include <cstdio>
#include <memory>
#include <string>

namespace odem {

struct ProgressState {
  long step;
  double time;           // s
  double kinetic_energy; // J, translational + rotational
  long contacts;         // pair contacts
  long broken_bonds;
};

class RunLog {
 public:
  // Opens dir/log.txt (appending); first_step: the step this process starts from. An empty dir:
  // no log.txt (an MPI rank other than 0; with quiet, the log says nothing at all).
  RunLog(const std::string& dir, bool quiet, double terminal_every, double log_every,
         long first_step, long total_steps, std::size_t particles);

  void header(const std::string& text);  // to log.txt only
  void line(const std::string& text);    // to log.txt, and to stderr unless quiet

  // Whether a progress line is due at `step` (the last step always is); cheap, so that the
  // caller gathers ProgressState only then.
  bool due(long step) const;
  void progress(const ProgressState& s);

 private:
  std::string plain_line(const ProgressState& s, double now) const;
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file_;
  bool quiet_, terminal_;
  double terminal_every_, log_every_;
  long first_, total_;
  std::size_t particles_;
  double start_, last_terminal_, last_log_;
};

}  // namespace odem
