// The odem command line (CLI11; `odem --help`, `odem run --help`, `odem analyse --help`):
//   odem run CASE.toml [--out DIR] [--set key.path=value]... [--strict] [--device host|N] [--quiet]
//            [--resume]
//   odem analyse CASE.toml [--out DIR] [--set key.path=value]... [--quiet]
//   odem info
//   odem --version
// Options take their value as the next word or after '=' (--out DIR, --out=DIR).
// Exit codes: 0 ok, 1 internal error, 2 bad input (a bad command line too), 3 a run guard stopped
// the run, 4 output failed, 5 an offload build found no device (--device host or ODEM_DEVICE=host
// runs on the CPU on purpose), 130 interrupted (SIGINT/SIGTERM; a checkpoint was written, continue
// with --resume).
// Where OMP_WAIT_POLICY is unset, odem sets it to passive and runs itself again first
// (host/common/wait_policy.h); OMP_WAIT_POLICY=active keeps the threads spinning.
// Under mpirun (an ODEM_MPI build) every rank runs main: MPI is initialised after that
// re-execution and finalized on every way out (host/common/mpi_context.h). `odem info` prints the
// rank layout from rank 0; `odem run` shares the case between the ranks (host/run/run_driver.h:
// rank 0 writes), `odem analyse` runs on rank 0. Errors every rank meets alike (the command
// line, the case, a guard, a signal) are printed by rank 0 only; an odem built without MPI
// refuses to run under a launcher's several ranks (host/run/rank_guard.h).

#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>
#include <vector>

#include "host/common/errors.h"
#include "host/common/mpi_context.h"
#include "host/common/wait_policy.h"
#include "host/engine/device_info.h"
#include "host/engine/simulation.h"
#include "host/run/bed_preparation.h"
#include "host/run/build_info.h"
#include "host/run/rank_guard.h"
#include "host/run/run_driver.h"
#include "host/scene/case_file.h"

namespace {

const char* kExitCodes =
    "Exit codes: 0 done, 1 internal error, 2 bad input (also more MPI ranks than the domain's\n"
    "cells allow, or an odem built without MPI on several ranks), 3 a run guard stopped the\n"
    "run, 4 output failed, 5 an offload build found no device,\n"
    "130 interrupted (a checkpoint was written; continue with --resume). Case keys:\n"
    "cases/README.md.";

// What `odem run` and `odem analyse` share: the case, --out and --set.
struct CaseArguments {
  std::string case_path, out_dir, device;
  std::vector<std::string> overrides;
  bool strict = false, quiet = false, resume = false;
};

void add_case_options(CLI::App& app, CaseArguments& a) {
  app.add_option("case", a.case_path, "the case file (TOML, cases/README.md)")
      ->required()
      ->option_text("CASE.toml");
  app.add_option("--out", a.out_dir,
                 "output folder (replaces output.dir; relative to the current folder)")
      ->option_text("DIR");
  app.add_option("--set", a.overrides,
                 "override a case key, e.g. --set simulation.steps=1000 or --set "
                 "'output.dir=\"runs/a\"' (the value is TOML; repeatable)")
      ->option_text("KEY=VALUE")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->expected(1);
  app.add_flag("--quiet", a.quiet, "nothing on stderr but errors (log.txt is written still)");
}

// Every rank reads the case: an error in it is the same on every rank (rank 0 says it).
odem::SimulationConfig load_case(const CaseArguments& a) {
  try {
    odem::SimulationConfig config =
        odem::load_case_file(a.case_path, a.overrides, odem::prepare_bed);
    if (!a.out_dir.empty()) config.output.dir = a.out_dir;
    return config;
  } catch (const odem::CollectiveInputError&) {
    throw;
  } catch (const odem::InputError& e) {
    throw odem::CollectiveInputError(e.what());
  }
}

int run_command(const CaseArguments& a, const std::string& command_line) {
  odem::check_rank_count("odem run");
  if (!a.device.empty()) odem::choose_execution_device(a.device, "--device");
  odem::verify_execution_device(a.quiet);
  odem::SimulationConfig config = load_case(a);
  odem::check_same_inputs(config, command_line.substr(command_line.find(' ') + 1));
  if (a.strict) config.strict = true;
  odem::RunOptions options;
  options.quiet = a.quiet;
  options.resume = a.resume;
  options.command_line = command_line;
  odem::run_case(config, options);
  return 0;
}

// `odem analyse`: the crater analysis (and figures) of a finished run folder again, with the
// case's [analysis] as it is now (e.g. after changing analysis.bottom_height).
int analyse_command(const CaseArguments& a) {
  odem::check_rank_count("odem analyse");
  const odem::SimulationConfig config = load_case(a);
  if (odem::mpi().is_root()) odem::analyse_run(config, a.quiet);  // a few files: one rank
  odem::mpi().barrier();
  return 0;
}

// The command line as typed, for log.txt.
std::string joined(int argc, char** argv) {
  std::string s;
  for (int k = 0; k < argc; ++k) s += (k ? " " : "") + std::string(argv[k]);
  return s;
}

// Parses the command line and runs the command; CLI11's help and version end here with 0, its
// parse errors with odem's exit code for bad input, 2.
int dispatch(int argc, char** argv) {
  CLI::App app{"odem: a discrete element method solver (OpenMP offload to GPUs, multicore CPU)",
               "odem"};
  app.footer(kExitCodes);
  app.set_version_flag("--version", std::string("odem ") + ODEM_VERSION);
  app.require_subcommand(1);
  CaseArguments a;
  CLI::App* run = app.add_subcommand("run", "run a case: snapshots, series, summary.json, log.txt");
  add_case_options(*run, a);
  run->add_flag("--strict", a.strict, "time-step warnings are errors (exit code 2)");
  run->add_flag("--resume", a.resume,
                "continue from DIR/checkpoint.h5 if it is there (else start from step 0)");
  run->add_option("--device", a.device,
                  "offload builds: 'host' runs the kernels on the CPU, N on device N "
                  "(also ODEM_DEVICE)")
      ->option_text("host|N");
  CLI::App* analyse = app.add_subcommand(
      "analyse", "the crater analysis (and figures) of a finished run folder again");
  add_case_options(*analyse, a);
  CLI::App* info = app.add_subcommand("info", "build options, offload target, devices seen");
  const std::string first = argc > 1 ? argv[1] : "";
  if (!first.empty() && first[0] != '-' && first != "run" && first != "analyse" && first != "info")
    throw odem::CollectiveInputError(std::string("unknown command '") + argv[1] +
                           "' (odem run, odem analyse, odem info; odem --help)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (!odem::mpi().is_root()) return e.get_exit_code() == 0 ? 0 : 2;  // rank 0 says it
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    const std::string where = run->parsed() ? "odem run" : analyse->parsed() ? "odem analyse" : "odem";
    std::fprintf(stderr, "odem: error: %s (%s --help lists the options)\n", e.what(), where.c_str());
    return 2;
  }
  if (info->parsed()) {
    const std::string layout = odem::rank_layout();  // every rank takes part
    if (odem::mpi().is_root()) std::fputs((odem::build_info() + layout).c_str(), stdout);
    return 0;
  }
  if (run->parsed()) return run_command(a, joined(argc, argv));
  return analyse_command(a);
}

// An error that ends this rank: "odem: KIND: message" on stderr, and its exit code. On several
// ranks the message names the rank, and abort_all ends every rank with the code, since the others
// may be waiting for this one in a collective call (host/common/mpi_context.h); on one rank main
// returns the code and MPI is finalized.
int fail(int code, const char* kind, const char* what) {
  odem::MpiContext& m = odem::mpi();
  const std::string rank =
      m.size() > 1 ? "rank " + std::to_string(m.rank()) + " of " + std::to_string(m.size()) + ": "
                   : "";
  std::fprintf(stderr, "odem: %s%s%s\n", rank.c_str(), kind, what);
  if (m.size() > 1) m.abort_all(code);
  return code;
}

// An error that every rank meets at the same point (a guard, a signal: decided over all ranks):
// rank 0 prints it, every rank returns the code and MPI is finalized.
int fail_together(int code, const char* kind, const char* what) {
  if (odem::mpi().is_root()) std::fprintf(stderr, "odem: %s%s\n", kind, what);
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  odem::choose_passive_waiting(argv);  // may run odem again with OMP_WAIT_POLICY=passive
  const odem::MpiSession mpi_session(argc, argv);  // finalizes MPI on every return below
  try {
    return dispatch(argc, argv);
  } catch (const odem::CollectiveInputError& e) {  // every rank alike: rank 0 says it
    if (odem::MpiContext::launcher_rank() > 0) return 2;  // a process of an MPI-less odem
    return fail_together(2, "error: ", e.what());
  } catch (const odem::InputError& e) {
    return fail(2, "error: ", e.what());
  } catch (const odem::GuardError& e) {
    return fail_together(3, "run stopped: ", e.what());
  } catch (const odem::RunError& e) {
    return fail(3, "run stopped: ", e.what());
  } catch (const odem::Interrupted& e) {
    return fail_together(130, "", e.what());
  } catch (const odem::DeviceUnavailable& e) {
    return fail(5, "", e.what());
  } catch (const odem::OutputError& e) {
    return fail(4, "output error: ", e.what());
  } catch (const std::exception& e) {
    return fail(1, "internal error: ", e.what());
  }
}
