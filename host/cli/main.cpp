// The odem command line:
//   odem run CASE.toml [--out DIR] [--set key.path=value]... [--strict] [--device host|N] [--quiet]
//            [--resume]
//   odem analyse CASE.toml [--out DIR] [--set key.path=value]... [--quiet]
//   odem info
// Exit codes: 0 ok, 1 internal error, 2 bad input, 3 a run guard stopped the run, 4 output failed,
// 5 an offload build found no device (--device host or ODEM_DEVICE=host runs on the CPU on purpose),
// 130 interrupted (SIGINT/SIGTERM; a checkpoint was written, continue with --resume).
// Where OMP_WAIT_POLICY is unset, odem sets it to passive and runs itself again first
// (host/common/wait_policy.h); OMP_WAIT_POLICY=active keeps the threads spinning.

#include <cstdio>
#include <cstring>
#include <set>
#include <string>
#include <vector>

#include "host/scene/case_file.h"
#include "host/engine/device_info.h"
#include "host/common/errors.h"
#include "host/common/wait_policy.h"
#include "host/run/bed_preparation.h"
#include "host/run/run_driver.h"

namespace {

const char* kUsage =
    "usage: odem run CASE.toml [--out DIR] [--set key.path=value]... [--strict]\n"
    "                          [--device host|N] [--quiet] [--resume]\n"
    "       odem analyse CASE.toml [--out DIR] [--set key.path=value]... [--quiet]\n"
    "       odem info\n"
    "       odem --help | --version\n";

// The words after `odem <command> CASE.toml`: --out DIR, --set key=value (repeatable), --device X
// where `device` is allowed, and the flags listed; anything else is an error naming it.
struct CaseArguments {
  std::string case_path, out_dir, device;
  std::vector<std::string> overrides;
  std::set<std::string> flags;
};

CaseArguments parse_case_arguments(int argc, char** argv, const std::set<std::string>& flags,
                                   bool device) {
  const std::string command = argv[1];
  if (argc < 3) throw odem::InputError("'odem " + command + "' needs a case file\n" + kUsage);
  CaseArguments a;
  a.case_path = argv[2];
  for (int k = 3; k < argc; ++k) {
    const std::string w = argv[k];
    auto value = [&]() {
      if (k + 1 >= argc) throw odem::InputError(w + " needs a value");
      return std::string(argv[++k]);
    };
    if (w == "--out") a.out_dir = value();
    else if (w == "--set") a.overrides.push_back(value());
    else if (w == "--device" && device) a.device = value();
    else if (flags.count(w)) a.flags.insert(w);
    else throw odem::InputError("unknown option '" + w + "' for odem " + command + "\n" + kUsage);
  }
  return a;
}

odem::SimulationConfig load_case(const CaseArguments& a) {
  odem::SimulationConfig config = odem::load_case_file(a.case_path, a.overrides, odem::prepare_bed);
  if (!a.out_dir.empty()) config.output.dir = a.out_dir;
  return config;
}

int run_command(int argc, char** argv) {
  const CaseArguments a = parse_case_arguments(argc, argv, {"--strict", "--quiet", "--resume"}, true);
  if (!a.device.empty()) odem::choose_execution_device(a.device, "--device");
  odem::verify_execution_device(a.flags.count("--quiet") > 0);
  odem::SimulationConfig config = load_case(a);
  if (a.flags.count("--strict")) config.strict = true;
  odem::RunOptions options;
  options.quiet = a.flags.count("--quiet") > 0;
  options.resume = a.flags.count("--resume") > 0;
  for (int k = 0; k < argc; ++k) options.command_line += (k ? " " : "") + std::string(argv[k]);
  odem::run_case(config, options);
  return 0;
}

// `odem analyse`: the crater analysis (and figures) of a finished run folder again, with the
// case's [analysis] as it is now (e.g. after changing analysis.bottom_height).
int analyse_command(int argc, char** argv) {
  const CaseArguments a = parse_case_arguments(argc, argv, {"--quiet"}, false);
  odem::analyse_run(load_case(a), a.flags.count("--quiet") > 0);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  odem::choose_passive_waiting(argv);  // may run odem again with OMP_WAIT_POLICY=passive
  try {
    if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
      std::fputs(kUsage, argc < 2 ? stderr : stdout);
      return argc < 2 ? 2 : 0;
    }
    const std::string cmd = argv[1];
    if (cmd == "--version") {
      std::printf("odem %s\n", ODEM_VERSION);
      return 0;
    }
    if (cmd == "info") {
      std::fputs(odem::build_info().c_str(), stdout);
      return 0;
    }
    if (cmd == "run") return run_command(argc, argv);
    if (cmd == "analyse") return analyse_command(argc, argv);
    throw odem::InputError("unknown command '" + cmd + "'\n" + kUsage);
  } catch (const odem::InputError& e) {
    std::fprintf(stderr, "odem: error: %s\n", e.what());
    return 2;
  } catch (const odem::RunError& e) {
    std::fprintf(stderr, "odem: run stopped: %s\n", e.what());
    return 3;
  } catch (const odem::Interrupted& e) {
    std::fprintf(stderr, "odem: %s\n", e.what());
    return 130;
  } catch (const odem::DeviceUnavailable& e) {
    std::fprintf(stderr, "odem: %s\n", e.what());
    return 5;
  } catch (const odem::OutputError& e) {
    std::fprintf(stderr, "odem: output error: %s\n", e.what());
    return 4;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "odem: internal error: %s\n", e.what());
    return 1;
  }
}
