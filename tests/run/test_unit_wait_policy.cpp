// odem chooses passive waiting for its OpenMP threads where the user has not chosen
// (host/common/wait_policy.h: spinning threads beside another process ran the 50k bed 2.1x
// slower, perf/RESULTS.md): with OMP_WAIT_POLICY unset odem runs itself again with it set to
// passive, says so in `odem info` and summary.json, and leaves a policy the user set alone.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/odem_process.h"
#include "tests/scratch_dir.h"
#include "tests/small_case.h"

namespace {

namespace fs = std::filesystem;

std::string scratch(const std::string& tag) { return odem::test::scratch_dir("wait", tag); }

TEST(WaitPolicy, OdemInfoSaysWhichPolicyAndWhoChoseIt) {
  const std::string dir = scratch("info");
  odem::test::OdemResult r = odem::test::run_odem({"info"}, dir + "/log", {{"OMP_WAIT_POLICY", ""}});
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.output.find("OpenMP wait policy: passive (odem's default; OMP_WAIT_POLICY=active to "
                          "spin)"), std::string::npos) << r.output;
  r = odem::test::run_odem({"info"}, dir + "/log", {{"OMP_WAIT_POLICY", "active"}});
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.output.find("OpenMP wait policy: active (OMP_WAIT_POLICY)\n"), std::string::npos)
      << r.output;
  fs::remove_all(dir);
}

TEST(WaitPolicy, SummaryRecordsThePolicyOfTheRun) {
  const std::string dir = scratch("run");
  { std::ofstream(dir + "/case.toml") << odem::test::small_case(); }
  for (const auto& [env, policy, source] :
       {std::tuple<std::string, std::string, std::string>{"", "passive", "odem"},
        {"active", "active", "OMP_WAIT_POLICY"}}) {
    const odem::test::OdemResult r = odem::test::run_odem(
        {"run", dir + "/case.toml", "--out", dir + "/out", "--quiet", "--set",
         "simulation.steps=10"}, dir + "/log", {{"OMP_WAIT_POLICY", env}});
    ASSERT_EQ(r.code, 0) << r.output;
    std::ifstream in(dir + "/out/summary.json");
    const nlohmann::json s = nlohmann::json::parse(in);
    EXPECT_EQ(s["openmp_wait_policy"]["policy"], policy);
    EXPECT_EQ(s["openmp_wait_policy"]["source"], source);
  }
  fs::remove_all(dir);
}

}  // namespace
