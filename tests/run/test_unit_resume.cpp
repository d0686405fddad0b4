// `odem run --resume` end to end: a run interrupted (by SIGTERM at an arbitrary moment, or by
// ending early after a periodic checkpoint) and resumed ends in the same final state, bit for
// bit, as a run that was never interrupted; series.csv holds each step once.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "host/engine/particle_state.h"
#include "host/io/snapshot.h"
#include "physics_helpers.h"
#include "tests/odem_process.h"

namespace {

namespace fs = std::filesystem;
const std::string kCase = std::string(ODEM_SOURCE_DIR) + "/tests/data/cases/agreement.toml";

// Starts `odem run` with the arguments; returns its pid.
pid_t start_odem(const std::vector<std::string>& args) {
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> argv{const_cast<char*>(ODEM_BINARY), const_cast<char*>("run"),
                            const_cast<char*>(kCase.c_str())};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(const_cast<char*>("--quiet"));
    argv.push_back(nullptr);
    execv(ODEM_BINARY, argv.data());
    _exit(127);
  }
  return pid;
}

int wait_exit_code(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

int run_odem(const std::vector<std::string>& args) { return wait_exit_code(start_odem(args)); }

std::string temp_dir(const std::string& tag) {
  const fs::path d = fs::temp_directory_path() / ("odem_resume_" + tag + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  return d.string();
}

odem::ParticleState final_state(const std::string& dir) {
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().rfind("snapshot_", 0) == 0) files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  return odem::read_snapshot(files.back());
}

std::vector<long> series_steps(const std::string& dir) {
  std::ifstream in(dir + "/series.csv");
  std::string line;
  std::getline(in, line);
  std::vector<long> steps;
  while (std::getline(in, line)) steps.push_back(std::stol(line));
  return steps;
}

class Resume : public ::testing::Test {
 protected:
  void SetUp() override {
    straight_ = temp_dir("straight");
    ASSERT_EQ(run_odem({"--out", straight_, "--set", "simulation.steps=20000"}), 0);
  }
  void TearDown() override { fs::remove_all(straight_); }
  std::string straight_;
};

TEST_F(Resume, AfterPeriodicCheckpointMatchesStraightRun) {
  const std::string dir = temp_dir("periodic");
  // Stops at step 12000 with the checkpoint of step 10000 (every 5e-3 s = 10000 steps).
  ASSERT_EQ(run_odem({"--out", dir, "--set", "simulation.steps=12000", "--set",
                      "output.checkpoint_every=5e-3"}),
            0);
  ASSERT_TRUE(fs::exists(dir + "/checkpoint.h5"));
  ASSERT_EQ(run_odem({"--out", dir, "--set", "simulation.steps=20000", "--resume"}), 0);
  EXPECT_TRUE(odem::test::bitwise_equal(final_state(straight_), final_state(dir)));
  EXPECT_EQ(series_steps(dir), series_steps(straight_));
  fs::remove_all(dir);
}

TEST_F(Resume, AfterSigtermMatchesStraightRun) {
  const std::string long_straight = temp_dir("long_straight");
  ASSERT_EQ(run_odem({"--out", long_straight, "--set", "simulation.steps=80000"}), 0);
  const std::string dir = temp_dir("signal");
  const pid_t pid = start_odem({"--out", dir, "--set", "simulation.steps=80000"});
  // odem catches the signal from the moment the output folder exists (host/run/run_driver.cpp); on
  // a loaded machine that may take a while, so wait for it, then let it step for a moment.
  for (int k = 0; k < 6000 && !fs::exists(dir); ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  kill(pid, SIGTERM);
  const int code = wait_exit_code(pid);
  if (code == 0) GTEST_SKIP() << "the run finished before the signal arrived";
  ASSERT_EQ(code, 130);
  ASSERT_TRUE(fs::exists(dir + "/checkpoint.h5"));
  ASSERT_EQ(run_odem({"--out", dir, "--set", "simulation.steps=80000", "--resume"}), 0);
  EXPECT_TRUE(odem::test::bitwise_equal(final_state(long_straight), final_state(dir)));
  EXPECT_EQ(series_steps(dir), series_steps(long_straight));
  fs::remove_all(dir);
  fs::remove_all(long_straight);
}

// Checkpoints of earlier formats, resumed with this odem, end in the state of the run that never
// stopped: a campaign interrupted before an upgrade continues after it. Each is the agreement
// case at `step`, written with output.checkpoint_every = every.
const std::string kCheckpoints = std::string(ODEM_SOURCE_DIR) + "/tests/data/checkpoints/";

// The stored checkpoints were written before issue 29 made LIGGGHTS' history update the default:
// they are resumed (and compared with straight runs) under the conventions they were made with,
// contact.history_update = "objective" (kernels/contact/tangential_history.h).
std::vector<std::string> run_args(long steps, const std::string& every, std::vector<std::string> args) {
  for (const std::string& a : {std::string("simulation.steps=") + std::to_string(steps),
                               "output.checkpoint_every=" + every,
                               std::string("contact.history_update=\"objective\"")})
    args.insert(args.end(), {"--set", a});
  return args;
}

// The stored checkpoint `file` resumed into the folder dir, run to `steps`.
void resume_stored_checkpoint(const std::string& file, long steps, const std::string& every,
                              const std::string& dir) {
  fs::create_directories(dir);
  fs::copy_file(kCheckpoints + file, dir + "/checkpoint.h5");
  ASSERT_EQ(run_odem(run_args(steps, every, {"--out", dir, "--resume"})), 0);
}

void expect_earlier_checkpoint_resumes(const std::string& file, long steps, const std::string& every) {
  const std::string straight = temp_dir("format_straight");
  ASSERT_EQ(run_odem(run_args(steps, every, {"--out", straight})), 0);
  const std::string dir = temp_dir("format_resumed");
  resume_stored_checkpoint(file, steps, every, dir);
  EXPECT_TRUE(odem::test::bitwise_equal(final_state(straight), final_state(dir)));
  fs::remove_all(dir);
  fs::remove_all(straight);
}

// Written by odem 0b1d893, before the guards' state joined the checkpoint (and before the wall
// list, the far region of the neighbour list and the contact pool): step 2000.
TEST_F(Resume, CheckpointOfTheEarlierFormatResumes) {
  expect_earlier_checkpoint_resumes("agreement_step2000_0b1d893.h5", 3000, "5e-4");
}

// Written by odem b224bdd, with a history for every neighbour slot (before the contact pool):
// step 60000, with 9 far slots in contact that become pool contacts. Resumed to step 62000, it
// ends where odem b584cb6 ended from it (its final snapshot is agreement_step62000_b584cb6_
// snapshot.h5), to round-off. Since 4cd5e90 a pair's owner is the particle of lower storage index
// rather than of lower id, so the forces are summed in another order: measured, 2e-15 of the
// grain radius in the positions and 5e-14 of the largest velocity and spin. (A straight run of
// this version no longer reaches that state: over 60000 steps the tumbling grains amplify
// round-off to grain sizes.) The far contacts' history dropped in the conversion gives 1e-3 in
// all three.
TEST_F(Resume, CheckpointWithAHistoryPerSlotResumes) {
  const std::string dir = temp_dir("slot_history");
  resume_stored_checkpoint("agreement_step60000_b224bdd.h5", 62000, "0.03", dir);
  const odem::ParticleState a = final_state(dir),
                            b = odem::read_snapshot(kCheckpoints + "agreement_step62000_b584cb6_snapshot.h5");
  ASSERT_EQ(a.id, b.id);
  using odem::test::max_difference, odem::test::max_magnitude;
  EXPECT_LT(max_difference(a.position, b.position, 0.6e-3), 1e-12);  // of the grain radius
  EXPECT_LT(max_difference(a.velocity, b.velocity, max_magnitude(b.velocity)), 1e-10);
  EXPECT_LT(max_difference(a.angular_velocity, b.angular_velocity,
                           max_magnitude(b.angular_velocity)), 1e-10);
  fs::remove_all(dir);
}

}  // namespace

namespace {

// A checkpoint carries the contact conventions it was written with ([contact] history_update,
// history_reset); a resume under others would change the physics at the resume step, so it is
// refused (exit code 2) with the key and the value that resume it: an earlier odem's checkpoint
// (before issue 29: the objective update) under the default, and this odem's under another reset.
TEST(ResumeConventions, UnderOtherContactConventionsIsRefused) {
  const std::string dir = temp_dir("conventions");
  fs::create_directories(dir);
  fs::copy_file(kCheckpoints + "agreement_step2000_0b1d893.h5", dir + "/checkpoint.h5");
  const std::string log = dir + "/log.txt";
  const std::vector<std::string> resume = {"run", kCase, "--out", dir, "--resume", "--quiet",
                                           "--set", "simulation.steps=2100"};
  odem::test::OdemResult r = odem::test::run_odem(resume, log);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("was written with contact.history_update = \"objective\" (odem before "
                          "it followed LIGGGHTS' conventions), the case has \"liggghts\""),
            std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--set 'contact.history_update=\"objective\"'"), std::string::npos);

  const std::string fresh = temp_dir("conventions_fresh");
  ASSERT_EQ(run_odem({"--out", fresh, "--set", "simulation.steps=200", "--set",
                      "output.checkpoint_every=5e-5"}), 0);
  ASSERT_TRUE(fs::exists(fresh + "/checkpoint.h5"));
  r = odem::test::run_odem({"run", kCase, "--out", fresh, "--resume", "--quiet", "--set",
                            "simulation.steps=300", "--set",
                            "contact.history_reset=\"at_rebuild\""}, log);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("was written with contact.history_reset = \"at_separation\", the case "
                          "has \"at_rebuild\""), std::string::npos) << r.output;
  EXPECT_EQ(run_odem({"--out", fresh, "--resume", "--set", "simulation.steps=300"}), 0);
  fs::remove_all(dir);
  fs::remove_all(fresh);
}

}  // namespace
