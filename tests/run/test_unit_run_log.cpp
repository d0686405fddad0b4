// The run's log (host/run/run_log.h): a batch run (stderr not a terminal, as here) prints plain
// progress lines every output.log_every seconds, and log.txt holds the command, the version and
// build, the case, the same lines and the final line; --quiet keeps stderr silent but not
// log.txt; a resumed run appends to it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "tests/odem_process.h"
#include "tests/small_case.h"

namespace {

namespace fs = std::filesystem;

struct Folder {
  std::string dir;
  explicit Folder(const std::string& tag)
      : dir((fs::temp_directory_path() / ("odem_log_" + tag + "_" + std::to_string(getpid())))
                .string()) {
    fs::remove_all(dir);
    fs::create_directories(dir);
    std::ofstream(dir + "/case.toml") << odem::test::small_case();
  }
  ~Folder() { fs::remove_all(dir); }
  std::string log() const {
    std::ifstream in(dir + "/out/log.txt");
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
};

long count(const std::string& text, const std::string& what) {
  long n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

odem::test::OdemResult run(const Folder& f, std::vector<std::string> extra) {
  std::vector<std::string> args = {"run", f.dir + "/case.toml", "--out", f.dir + "/out", "--set",
                                   "output.log_every=1e-6"};
  args.insert(args.end(), extra.begin(), extra.end());
  return odem::test::run_odem(args, f.dir + "/stderr.txt");
}

TEST(RunLog, BatchRunPrintsPlainLinesAndKeepsLogTxt) {
  const Folder f("batch");
  const odem::test::OdemResult r = run(f, {});
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_GE(count(r.output, "\nstep "), 3) << r.output;  // the small case: 4 chunks of 100 steps
  EXPECT_EQ(count(r.output, "\r"), 0) << "no terminal display in a batch job";
  EXPECT_NE(r.output.find("step 400/400  t = 4.0000e-04 s  100.0 %"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("KE "), std::string::npos);
  EXPECT_NE(r.output.find("contacts "), std::string::npos);
  const std::string log = f.log();
  EXPECT_NE(log.find("command: "), std::string::npos) << log;
  EXPECT_NE(log.find(" run " + f.dir + "/case.toml --out " + f.dir + "/out"), std::string::npos);
  EXPECT_NE(log.find("odem " ODEM_VERSION "\n"), std::string::npos) << log;
  EXPECT_NE(log.find("OpenMP wait policy: "), std::string::npos);
  EXPECT_NE(log.find("case: " + f.dir + "/case.toml (2 particles, 400 steps of 1e-06 s)"),
            std::string::npos) << log;
  EXPECT_NE(log.find("step 400/400"), std::string::npos);
  EXPECT_NE(log.find("odem: 400 steps of 2 particles"), std::string::npos) << log;
}

TEST(RunLog, QuietKeepsStderrSilentAndLogTxtFull) {
  const Folder f("quiet");
  const odem::test::OdemResult r = run(f, {"--quiet"});
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(r.output.find("step "), std::string::npos) << r.output;
  EXPECT_NE(f.log().find("step 400/400"), std::string::npos) << f.log();
  EXPECT_NE(f.log().find("odem: 400 steps of 2 particles"), std::string::npos);
}

TEST(RunLog, AResumedRunAppends) {
  const Folder f("resume");
  ASSERT_EQ(run(f, {"--quiet", "--set", "simulation.steps=200"}).code, 0);
  ASSERT_EQ(run(f, {"--quiet", "--resume"}).code, 0);
  const std::string log = f.log();
  EXPECT_EQ(count(log, "=== "), 2) << log;
  EXPECT_NE(log.find(": resumed at step 100\n"), std::string::npos) << log;  // the last checkpoint
  EXPECT_NE(log.find("step 200/200"), std::string::npos);
  EXPECT_NE(log.find("step 400/400"), std::string::npos);
}

}  // namespace
