// `odem run`: one case from start to end with its outputs (snapshots + XDMF, timeseries.csv,
// summary.json) and a progress line on a terminal.
#pragma once
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "host/engine/config.h"

namespace odem {

struct RunOptions {
  bool quiet = false;   // no progress line, no warnings on stderr (log.txt is written still)
  bool resume = false;  // continue from <output dir>/checkpoint.h5 if it is there
  std::string command_line;  // as typed, for log.txt
};

// SIGINT / SIGTERM: the run finishes its step, writes a checkpoint and stops (exit code 130).
struct Interrupted : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct RunResult {
  std::string final_snapshot;  // path of the last snapshot written
  nlohmann::json summary;      // what summary.json holds
};

// Runs the case; throws InputError / RunError / OutputError (see errors.h).
RunResult run_case(const SimulationConfig& config, const RunOptions& options);

// The crater analysis of a finished run in config.output.dir again (`odem analyse`): the first
// and the last snapshot there, the case's [analysis] as given; replaces summary.json's "crater"
// section and the crater/ files (and the figures with analysis.figures). Throws InputError when
// the case has no crater analysis or the folder holds no finished run.
nlohmann::json analyse_run(const SimulationConfig& config, bool quiet);

}  // namespace odem
