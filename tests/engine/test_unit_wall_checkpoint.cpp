// Long runs survive hard kills (issue 28):
// - a run writes checkpoint.h5 every output.checkpoint_wall_interval seconds of wall-clock time
//   (default 1800 s), with no key set for it; killed with SIGKILL after its first such
//   checkpoint (no handler runs), `odem run --resume` continues from it and ends bitwise where a
//   run that was never interrupted ends (final snapshot, series.csv byte for byte);
// - the resumed run's summary.json counts only the steps its own process made in
//   particle_steps_per_second, and all segments' steps and time in "all_segments";
// - `--resume` without a checkpoint says so, and what it does: it starts from step 0.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "host/scene/case_file.h"
#include "host/io/run_output.h"
#include "host/io/snapshot.h"
#include "odem_process.h"
#include "physics_helpers.h"

namespace {

namespace fs = std::filesystem;
using namespace odem;

const std::string kCase = std::string(ODEM_SOURCE_DIR) + "/tests/data/cases/agreement.toml";
// A few seconds of stepping on one thread, on the CPU and on the emulated device.
const std::string kSteps = "simulation.steps=24000";

std::string temp_dir(const std::string& tag) {
  const fs::path d = fs::temp_directory_path() / ("odem_wallckpt_" + tag + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  return d.string();
}

std::vector<std::string> run_args(const std::string& dir, std::vector<std::string> extra) {
  std::vector<std::string> args{"run", kCase, "--out", dir, "--set", kSteps};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

std::string file_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

nlohmann::json summary_of(const std::string& dir) {
  std::ifstream in(dir + "/summary.json");
  return nlohmann::json::parse(in);
}

ParticleState final_state(const std::string& dir) {
  const nlohmann::json s = summary_of(dir);
  return read_snapshot(dir + "/" + SnapshotSeries::file_name(s.at("steps").get<long>()));
}

TEST(WallClockCheckpoint, IsOnByDefault) {
  const SimulationConfig c = load_case_file(kCase, {});
  EXPECT_EQ(c.output.checkpoint_wall_interval, 1800.0);
  const SimulationConfig off = load_case_file(kCase, {"output.checkpoint_wall_interval=0"});
  EXPECT_EQ(off.output.checkpoint_wall_interval, 0.0);
}

TEST(WallClockCheckpoint, KillNineAfterTheFirstOneResumesBitwise) {
  const std::string straight = temp_dir("straight"), dir = temp_dir("killed");
  const std::string log = temp_dir("log") + ".txt";
  ASSERT_EQ(test::run_odem(run_args(straight, {"--quiet"}), log).code, 0);
  const double run_seconds = summary_of(straight).at("wall_seconds").get<double>();

  // Checkpoints every fifth of the run's length; killed as soon as the first one is there.
  const std::string interval = std::to_string(std::max(0.05, run_seconds / 5));
  const pid_t pid = test::start_odem(
      run_args(dir, {"--quiet", "--set", "output.checkpoint_wall_interval=" + interval}));
  const auto start = std::chrono::steady_clock::now();
  while (!fs::exists(dir + "/checkpoint.h5") &&
         std::chrono::steady_clock::now() - start < std::chrono::seconds(120))
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  kill(pid, SIGKILL);
  const int code = test::wait_exit_code(pid);
  ASSERT_TRUE(fs::exists(dir + "/checkpoint.h5")) << "no wall-clock checkpoint was written";
  if (code == 0) GTEST_SKIP() << "the run finished before the kill arrived";
  ASSERT_EQ(code, 128 + SIGKILL);
  EXPECT_FALSE(fs::exists(dir + "/summary.json"));

  const test::OdemResult resumed = test::run_odem(run_args(dir, {"--resume"}), log);
  ASSERT_EQ(resumed.code, 0) << resumed.output;
  EXPECT_NE(resumed.output.find("odem: resuming from"), std::string::npos) << resumed.output;
  EXPECT_TRUE(test::bitwise_equal(final_state(straight), final_state(dir)));
  EXPECT_EQ(file_text(dir + "/series.csv"), file_text(straight + "/series.csv"));

  // The resumed process's rate counts its own steps; all_segments counts all of them.
  const nlohmann::json s = summary_of(dir);
  const long total = s.at("steps").get<long>(), from = s.at("resumed_from_step").get<long>();
  EXPECT_GT(from, 0);
  EXPECT_LT(from, total);
  EXPECT_EQ(s.at("steps_this_process").get<long>(), total - from);
  const double particles = s.at("counts").at("particles").get<double>();
  EXPECT_DOUBLE_EQ(s.at("particle_steps_per_second").get<double>(),
                   particles * (total - from) / s.at("wall_seconds").get<double>());
  const nlohmann::json& all = s.at("all_segments");
  EXPECT_EQ(all.at("segments"), 2);
  EXPECT_EQ(all.at("steps").get<long>(), total);
  EXPECT_GT(all.at("wall_seconds").get<double>(), s.at("wall_seconds").get<double>());
  EXPECT_DOUBLE_EQ(all.at("particle_steps_per_second").get<double>(),
                   particles * total / all.at("wall_seconds").get<double>());
  // An uninterrupted run is one segment.
  EXPECT_EQ(summary_of(straight).at("all_segments").at("segments"), 1);
  EXPECT_TRUE(summary_of(straight).at("resumed_from_step").is_null());
  fs::remove_all(dir);
  fs::remove_all(straight);
}

TEST(WallClockCheckpoint, ResumeWithoutACheckpointSaysItStartsFromStepZero) {
  const std::string dir = temp_dir("fresh");
  const test::OdemResult r = test::run_odem(
      {"run", kCase, "--out", dir, "--set", "simulation.steps=100", "--resume"}, dir + ".log");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("odem: --resume: no checkpoint (" + dir + "/checkpoint.h5): the run "
                          "starts from step 0"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(summary_of(dir).at("steps_this_process"), 100);
  fs::remove_all(dir);
}

}  // namespace
