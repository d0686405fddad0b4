// The run's log (run_log.h).
#include "host/run/run_log.h"

#include <omp.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fmt/format.h>

#include "host/common/errors.h"

namespace odem {

RunLog::RunLog(const std::string& dir, bool quiet, double terminal_every, double log_every,
               long first_step, long total_steps, std::size_t particles)
    : file_(dir.empty() ? nullptr : std::fopen((dir + "/log.txt").c_str(), "a"), &std::fclose),
      quiet_(quiet), terminal_(isatty(STDERR_FILENO) != 0), terminal_every_(terminal_every),
      log_every_(log_every), first_(first_step), total_(total_steps), particles_(particles),
      start_(omp_get_wtime()), last_terminal_(start_), last_log_(start_) {
  if (!dir.empty() && !file_)
    throw OutputError("cannot write " + dir + "/log.txt: " + std::strerror(errno));
}

void RunLog::header(const std::string& text) {
  if (!file_) return;
  fmt::print(file_.get(), "{}", text);
  std::fflush(file_.get());
}

void RunLog::line(const std::string& text) {
  header(text + "\n");
  if (!quiet_) fmt::print(stderr, "{}\n", text);
}

bool RunLog::due(long step) const {
  const double now = omp_get_wtime();
  const bool terminal_due = !quiet_ && terminal_ && now - last_terminal_ >= terminal_every_;
  return step >= total_ || now - last_log_ >= log_every_ || terminal_due;
}

std::string RunLog::plain_line(const ProgressState& s, double now) const {
  const double elapsed = now - start_;
  const long made = s.step - first_;  // by this process (a resumed run started at first_)
  const double rate = elapsed > 0 ? made * static_cast<double>(particles_) / elapsed : 0.0;
  const double eta = made > 0 ? elapsed * (total_ - s.step) / made : 0.0;
  const double done = total_ > 0 ? 100.0 * s.step / total_ : 100.0;
  return fmt::format(
      "step {}/{}  t = {:.4e} s  {:5.1f} %  {:.3e} particle-steps/s  ETA {:.0f} s  KE {:.4e} J  "
      "contacts {}  broken bonds {}",
      s.step, total_, s.time, done, rate, eta, s.kinetic_energy, s.contacts, s.broken_bonds);
}

void RunLog::progress(const ProgressState& s) {
  const double now = omp_get_wtime();
  const std::string text = plain_line(s, now);
  const bool last = s.step >= total_;
  if (last || now - last_log_ >= log_every_) {
    last_log_ = now;
    header(text + "\n");
    if (!quiet_ && !terminal_) fmt::print(stderr, "{}\n", text);
  }
  if (!quiet_ && terminal_ && (last || now - last_terminal_ >= terminal_every_)) {
    last_terminal_ = now;
    fmt::print(stderr, "\r{}   {}", text, last ? "\n" : "");
  }
}

}  // namespace odem
