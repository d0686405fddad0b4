// Killed while writing: `odem run` writing a snapshot every 250 steps, a checkpoint every 200 and
// a series row every 50 is ended by SIGKILL at 20 random moments (no handler runs, no checkpoint
// is written on the way out). After each kill every snapshot and the checkpoint left behind are
// complete (the atomic writes of host/common/atomic_file.h: a reader sees the old file or the new one,
// never part of one; a killed writer leaves at most a `*.tmp.<pid>` beside them), and
// `odem run --resume` from what is left ends with the same files as a run that was never
// interrupted: every snapshot bitwise, series.csv, timeseries.csv and snapshots.xdmf byte for byte.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "host/scene/case_file.h"
#include "host/common/errors.h"
#include "host/io/run_output.h"
#include "host/engine/simulation.h"
#include "host/io/snapshot.h"
#include "odem_process.h"
#include "physics_helpers.h"

namespace {

namespace fs = std::filesystem;
using namespace odem;

const std::string kCase = std::string(ODEM_SOURCE_DIR) + "/tests/data/cases/agreement.toml";
// 4000 steps of dt = 5e-7 s: snapshots every 250 steps, checkpoints every 200, rows every 50.
const std::vector<std::string> kSettings = {
    "--set", "simulation.steps=4000",      "--set", "output.snapshot_every=1.25e-4",
    "--set", "output.checkpoint_every=1e-4", "--set", "output.track=[0, 7]",
    "--set", "output.track_every=50"};
constexpr int kKills = 20;

std::vector<std::string> run_args(const std::string& dir, bool resume) {
  std::vector<std::string> args{"run", kCase, "--out", dir, "--quiet"};
  args.insert(args.end(), kSettings.begin(), kSettings.end());
  if (resume) args.push_back("--resume");
  return args;
}

std::string temp_dir(const std::string& tag) {
  const fs::path d =
      fs::temp_directory_path() / ("odem_kill_" + tag + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  return d.string();
}

std::string file_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The snapshots of a run directory by step (file names exactly as SnapshotSeries writes them).
std::map<long, std::string> snapshot_files(const std::string& dir) {
  std::map<long, std::string> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    long step = -1;
    if (std::sscanf(name.c_str(), "snapshot_%ld.h5", &step) == 1 &&
        name == SnapshotSeries::file_name(step))
      files[step] = e.path().string();
  }
  return files;
}

bool is_temporary(const std::string& name) { return name.find(".tmp.") != std::string::npos; }

struct Snapshot {
  ParticleState particles;
  BondState bonds;
};

Snapshot read_whole_snapshot(const std::string& path) {
  return {read_snapshot(path), read_snapshot_bonds(path)};
}

bool same_snapshot(const Snapshot& a, const Snapshot& b) {
  return test::bitwise_equal(a.particles, b.particles) && a.bonds.a == b.bonds.a &&
         a.bonds.broken_step == b.bonds.broken_step;
}

TEST(KillDuringWrite, OutputsStayCompleteAndResumeMatchesAnUninterruptedRun) {
  const std::string reference = temp_dir("reference"), log = temp_dir("log") + ".txt";
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(test::run_odem(run_args(reference, false), log).code, 0);
  const double run_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::map<long, Snapshot> expected;
  for (const auto& [step, path] : snapshot_files(reference))
    expected[step] = read_whole_snapshot(path);
  ASSERT_EQ(expected.size(), 17u);  // steps 0, 250, ..., 4000
  const SimulationConfig config = load_case_file(kCase, {"simulation.steps=4000"});

  std::mt19937 random(20240611u);
  std::uniform_real_distribution<double> moment(0.0, run_seconds);
  int killed = 0, with_checkpoint = 0, temporaries = 0;
  for (int k = 0; k < kKills; ++k) {
    SCOPED_TRACE("kill " + std::to_string(k));
    const std::string dir = temp_dir("run" + std::to_string(k));
    const pid_t pid = test::start_odem(run_args(dir, false));
    std::this_thread::sleep_for(std::chrono::duration<double>(moment(random)));
    kill(pid, SIGKILL);
    const int code = test::wait_exit_code(pid);
    ASSERT_TRUE(code == 128 + SIGKILL || code == 0) << "exit code " << code;
    killed += code != 0;

    // What the killed run left: complete files, each the uninterrupted run's, or temporaries.
    if (fs::exists(dir)) {
      for (const auto& e : fs::directory_iterator(dir)) {
        const std::string name = e.path().filename().string();
        // log.txt is a log, written line by line: a killed run's ends where it was killed.
        const bool known = name == "series.csv" || name == "timeseries.csv" ||
                           name == "snapshots.xdmf" || name == "checkpoint.h5" ||
                           name == "summary.json" || name.rfind("snapshot_", 0) == 0 ||
                           name == "log.txt";
        EXPECT_TRUE(known || is_temporary(name)) << "unexpected file " << name;
        temporaries += is_temporary(name);
      }
      for (const auto& [step, path] : snapshot_files(dir)) {
        ASSERT_TRUE(expected.count(step)) << path;
        Snapshot s;
        ASSERT_NO_THROW(s = read_whole_snapshot(path)) << path;
        EXPECT_TRUE(same_snapshot(s, expected[step])) << path << " differs";
      }
      if (fs::exists(dir + "/checkpoint.h5")) {
        ++with_checkpoint;
        Simulation sim(config);
        ASSERT_NO_THROW(sim.load_checkpoint(dir + "/checkpoint.h5"));
        EXPECT_EQ(sim.step() % 200, 0) << "checkpoint of step " << sim.step();
      }
    }

    const test::OdemResult resumed = test::run_odem(run_args(dir, true), log);
    ASSERT_EQ(resumed.code, 0) << resumed.output;
    const std::map<long, std::string> files = snapshot_files(dir);
    ASSERT_EQ(files.size(), expected.size());
    for (const auto& [step, path] : files) {
      ASSERT_TRUE(expected.count(step)) << path;
      EXPECT_TRUE(same_snapshot(read_whole_snapshot(path), expected[step])) << path << " differs";
    }
    for (const char* name : {"series.csv", "timeseries.csv", "snapshots.xdmf"})
      EXPECT_EQ(file_text(dir + "/" + name), file_text(reference + "/" + name)) << name;
    for (const auto& e : fs::directory_iterator(dir))  // the resumed run removed the temporaries
      EXPECT_FALSE(is_temporary(e.path().filename().string())) << e.path();
    fs::remove_all(dir);
  }
  std::printf("[ kill -9 ] %d of %d runs killed (one run: %.2f s), %d left a checkpoint, %d "
              "temporaries left behind\n",
              killed, kKills, run_seconds, with_checkpoint, temporaries);
  EXPECT_GE(killed, kKills / 4);  // most moments fell inside the runs, not after them
  fs::remove_all(reference);
}

}  // namespace
