// Where the kernels run, checked rather than assumed (issue 28).
// - An offload build's tests run under OMP_TARGET_OFFLOAD=MANDATORY (tests/CMakeLists.txt), so a
//   target region that cannot reach the device stops its test instead of running on the host.
// - Kernel regions of every loop form of kernels/core/parallel.h (ODEM_FOR, ODEM_FOR_REDUCE,
//   ODEM_SERIAL) report omp_is_initial_device() == 0 in an offload build: the test fails if one
//   ran on the initial device (the CPU build runs them on the host, and says so).
// - `odem run` says where its kernels ran in summary.json ("execution"); an offload build with
//   no device stops with exit code 5 and a message naming the plugin and the fix, unless told
//   --device host or ODEM_DEVICE=host, which it then reports.
#include <gtest/gtest.h>
#include <omp.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "host/engine/device_info.h"
#include "kernels/core/device_array.h"
#include "kernels/core/parallel.h"
#include "odem_process.h"
#include "small_case.h"

namespace {

namespace fs = std::filesystem;
using odem::DeviceArray;

#if defined(ODEM_OFFLOAD_DEVICE)
constexpr bool kOffloadBuild = true;
#else
constexpr bool kOffloadBuild = false;
#endif

// 1 where the regions should run on the initial device (the CPU build), else 0.
constexpr int kExpectedInitial = kOffloadBuild ? 0 : 1;

TEST(ExecutionDevice, OffloadBuildTestsRunWithOffloadMandatory) {
  if (!kOffloadBuild) GTEST_SKIP() << "the CPU build has no offload device";
  const char* policy = std::getenv("OMP_TARGET_OFFLOAD");
  ASSERT_NE(policy, nullptr) << "tests/CMakeLists.txt sets OMP_TARGET_OFFLOAD for offload builds";
  EXPECT_STREQ(policy, "MANDATORY");
}

TEST(ExecutionDevice, TheEngineUsesTheOffloadDevice) {
  const odem::ExecutionPlace place = odem::execution_place();
  EXPECT_EQ(place.on_host, !kOffloadBuild) << odem::describe(place);
  if (kOffloadBuild) {
    EXPECT_GT(place.devices_seen, 0);
    EXPECT_EQ(place.device, 0);
    EXPECT_EQ(place.chosen_by, "default");
    EXPECT_FALSE(place.plugin.empty()) << "no plugin file recorded";
  } else {
    EXPECT_EQ(place.chosen_by, "CPU build");
  }
}

// Each loop form writes or sums omp_is_initial_device() where it runs.
TEST(ExecutionDevice, KernelRegionsOfEveryLoopFormRunOnTheExecutionDevice) {
  constexpr long n = 4096;
  DeviceArray<int32_t> where(n);
  int32_t* w = where.data();
  ODEM_FOR(w)
  for (long i = 0; i < n; ++i) w[i] = omp_is_initial_device();
  std::vector<int32_t> host(n, -1);
  where.download(host.data(), n);
  long on_initial = 0;
  for (int32_t v : host) on_initial += v;
  EXPECT_EQ(on_initial, kExpectedInitial * n) << "ODEM_FOR iterations on the initial device";

  long reduced = 0;
  ODEM_FOR_REDUCE(+ : reduced, w)
  for (long i = 0; i < n; ++i) reduced += omp_is_initial_device() + 0 * w[i];
  EXPECT_EQ(reduced, kExpectedInitial * n) << "ODEM_FOR_REDUCE iterations on the initial device";

  DeviceArray<int32_t> serial(1);
  int32_t* s = serial.data();
  odem::write_to_device(s, int32_t{-1});
  ODEM_SERIAL(s)
  { s[0] = omp_is_initial_device(); }
  EXPECT_EQ(odem::read_from_device(s), kExpectedInitial) << "ODEM_SERIAL on the initial device";
}

// ---- the command line ------------------------------------------------------------------------

std::string temp_dir(const std::string& tag) {
  const fs::path d = fs::temp_directory_path() / ("odem_device_" + tag + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  return d.string();
}

// The small case of small_case.h, written by the test (it needs no source tree, so that
// perf/gpu_check.sh runs it from its bundle).
const std::string& example_case() {
  static const std::string path = [] {
    const std::string p = temp_dir("case") + ".toml";
    std::ofstream(p) << odem::test::small_case();
    return p;
  }();
  return path;
}

struct ExampleRun {
  odem::test::OdemResult result;
  nlohmann::json summary;  // null when the run wrote none
};

// 20 steps of the small case with extra arguments and environment.
ExampleRun run_example(const std::string& tag, std::vector<std::string> extra,
                const odem::test::Environment& env) {
  const std::string dir = temp_dir(tag);
  std::vector<std::string> args{"run", example_case(), "--out", dir, "--set", "simulation.steps=20"};
  args.insert(args.end(), extra.begin(), extra.end());
  ExampleRun r{odem::test::run_odem(args, dir + ".log", env), nullptr};
  std::ifstream in(dir + "/summary.json");
  if (in) r.summary = nlohmann::json::parse(in);
  fs::remove_all(dir);
  return r;
}

TEST(ExecutionDevice, SummarySaysWhereTheKernelsRan) {
  const ExampleRun r = run_example("default", {"--quiet"}, {{"ODEM_DEVICE", ""}});
  ASSERT_EQ(r.result.code, 0) << r.result.output;
  const nlohmann::json& e = r.summary.at("execution");
  EXPECT_EQ(e.at("where"), kOffloadBuild ? "device" : "host") << e.dump();
  EXPECT_EQ(e.at("chosen_by"), kOffloadBuild ? "default" : "CPU build") << e.dump();
  if (kOffloadBuild) {
    EXPECT_EQ(e.at("device"), 0);
    EXPECT_GT(e.at("devices_seen").get<int>(), 0);
    EXPECT_TRUE(e.at("plugin").is_string()) << e.dump();
  }
}

TEST(ExecutionDevice, AnOffloadBuildWithoutADeviceStopsWithExitCode5) {
  if (!kOffloadBuild) GTEST_SKIP() << "the CPU build needs no device";
  // OMP_TARGET_OFFLOAD=DISABLED: the runtime loads no plugin and shows no device.
  const odem::test::Environment no_device{{"OMP_TARGET_OFFLOAD", "DISABLED"}, {"ODEM_DEVICE", ""}};
  const ExampleRun r = run_example("none", {}, no_device);
  EXPECT_EQ(r.result.code, 5) << r.result.output;
  for (const char* words : {"no offload device", "OMP_TARGET_OFFLOAD=DISABLED", "plugin needed",
                            "--device host", "ODEM_DEVICE=host"})
    EXPECT_NE(r.result.output.find(words), std::string::npos) << words << "\n" << r.result.output;
  EXPECT_TRUE(r.summary.is_null()) << "a run without its device wrote a summary";
}

TEST(ExecutionDevice, DeviceHostRunsTheCpuPathOnPurposeAndSaysSo) {
  if (!kOffloadBuild) GTEST_SKIP() << "the CPU build always runs on the host";
  const odem::test::Environment no_device{{"OMP_TARGET_OFFLOAD", "DISABLED"}, {"ODEM_DEVICE", ""}};
  const ExampleRun flag = run_example("flag", {"--device", "host"}, no_device);
  ASSERT_EQ(flag.result.code, 0) << flag.result.output;
  EXPECT_NE(flag.result.output.find("kernels run on the host CPU, not on an offload device "
                                    "(--device host)"),
            std::string::npos)
      << flag.result.output;
  EXPECT_EQ(flag.summary.at("execution").at("where"), "host");
  EXPECT_EQ(flag.summary.at("execution").at("chosen_by"), "--device");

  const ExampleRun env = run_example("env", {}, {{"OMP_TARGET_OFFLOAD", "DISABLED"}, {"ODEM_DEVICE", "host"}});
  ASSERT_EQ(env.result.code, 0) << env.result.output;
  EXPECT_NE(env.result.output.find("(ODEM_DEVICE=host)"), std::string::npos) << env.result.output;
  EXPECT_EQ(env.summary.at("execution").at("where"), "host");
  EXPECT_EQ(env.summary.at("execution").at("chosen_by"), "ODEM_DEVICE");
}

TEST(ExecutionDevice, ADeviceThatIsNotThereIsBadInput) {
  const ExampleRun r = run_example("missing", {"--device", "99"}, {{"ODEM_DEVICE", ""}});
  EXPECT_EQ(r.result.code, 2) << r.result.output;
  EXPECT_NE(r.result.output.find("--device 99"), std::string::npos) << r.result.output;
  const ExampleRun e = run_example("missing_env", {}, {{"ODEM_DEVICE", "nine"}});
  EXPECT_EQ(e.result.code, 2) << e.result.output;
  EXPECT_NE(e.result.output.find("ODEM_DEVICE 'nine'"), std::string::npos) << e.result.output;
}

TEST(ExecutionDevice, InfoListsTheDevice) {
  const odem::test::OdemResult r = odem::test::run_odem({"info"}, temp_dir("info") + ".log");
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string expected =
      kOffloadBuild ? "execution device: device 0 of " : "execution device: host (";
  EXPECT_NE(r.output.find(expected), std::string::npos) << r.output;
  if (kOffloadBuild) {
    EXPECT_NE(r.output.find("offload plugin loaded: /"), std::string::npos) << r.output;
  }
}

}  // namespace
