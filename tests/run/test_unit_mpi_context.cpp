// The MPI context (host/common/mpi_context.h) as one process sees it, in every build (ODEM_MPI
// ON and OFF): one rank without mpirun, the library named in one line, init and finalize safe to
// repeat; the one-rank path of the commands unchanged: the rank guard lets one rank through,
// `odem info` has one mpi line and no rank layout, summary.json records the library and 1 rank.
// The tests on several ranks run through mpirun: tests/run/mpi_ranks.sh (ctest -L mpi).
#include <gtest/gtest.h>

#include <cstdlib>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "host/common/mpi_context.h"
#include "host/run/build_info.h"
#include "host/run/rank_guard.h"
#include "tests/odem_process.h"
#include "tests/scratch_dir.h"
#include "tests/small_case.h"

namespace {

namespace fs = std::filesystem;

std::string scratch(const std::string& tag) { return odem::test::scratch_dir("mpi", tag); }

TEST(MpiContext, WithoutInitIsOneRank) {
  const odem::MpiContext& m = odem::mpi();
  EXPECT_FALSE(m.running());
  EXPECT_EQ(m.rank(), 0);
  EXPECT_EQ(m.size(), 1);
  EXPECT_EQ(m.node_rank(), 0);
  EXPECT_EQ(m.node_size(), 1);
  EXPECT_TRUE(m.is_root());
  EXPECT_EQ(odem::rank_layout(), "");
  EXPECT_NO_THROW(odem::check_rank_count("odem run"));
}

TEST(MpiContext, LibraryVersionIsOneLine) {
  const std::string v = odem::MpiContext::library_version();
  EXPECT_FALSE(v.empty());
  EXPECT_EQ(v.find('\n'), std::string::npos) << v;
  EXPECT_NE(v.back(), ' ');
#if ODEM_HAVE_MPI
  EXPECT_EQ(v.rfind("none", 0), std::string::npos) << v;
#else
  EXPECT_EQ(v, "none (built with ODEM_MPI=OFF)");
#endif
}

// Without a launcher MPI does not start (no singleton MPI_Init and its orted for a plain run);
// with ODEM_MPI_INIT=always it starts as a singleton: one rank; a second init and finalize do
// nothing.
TEST(MpiContext, InitAndFinalizeOnOneProcess) {
  int argc = 1;
  char name[] = "odem";
  char* args[] = {name, nullptr};
  char** argv = args;
  odem::MpiContext& m = odem::mpi();
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE", "ODEM_MPI_INIT"})
    unsetenv(v);
  EXPECT_FALSE(odem::MpiContext::launched_by_mpi());
#if ODEM_HAVE_MPI
  m.init(&argc, &argv);
  EXPECT_FALSE(m.running());
  EXPECT_EQ(m.size(), 1);
#endif
  setenv("ODEM_MPI_INIT", "always", 1);
  EXPECT_TRUE(odem::MpiContext::launched_by_mpi());
  m.init(&argc, &argv);
  m.init(&argc, &argv);
  EXPECT_TRUE(m.running());
  EXPECT_EQ(m.size(), 1);
  EXPECT_EQ(m.rank(), 0);
  EXPECT_EQ(m.node_size(), 1);
  EXPECT_EQ(m.node_rank(), 0);
  EXPECT_EQ(odem::rank_layout(), "");
  m.finalize();
  EXPECT_FALSE(m.running());
  m.finalize();
}

TEST(MpiContext, OdemInfoNamesTheLibraryOnceAndNoRanks) {
  const std::string dir = scratch("info");
  const odem::test::OdemResult r = odem::test::run_odem({"info"}, dir + "/log");
  EXPECT_EQ(r.code, 0) << r.output;
  const std::string line = "\nmpi: " + odem::MpiContext::library_version() + "\n";
  const std::size_t at = r.output.find(line);
  EXPECT_NE(at, std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("\nmpi: ", at + 1), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("mpi ranks:"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("\nrank 0:"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

TEST(MpiContext, SummaryRecordsTheLibraryAndOneRank) {
  const std::string dir = scratch("run");
  { std::ofstream(dir + "/case.toml") << odem::test::small_case(); }
  const odem::test::OdemResult r = odem::test::run_odem(
      {"run", dir + "/case.toml", "--out", dir + "/out", "--quiet", "--set", "simulation.steps=10"},
      dir + "/log");
  ASSERT_EQ(r.code, 0) << r.output;
  std::ifstream in(dir + "/out/summary.json");
  const nlohmann::json s = nlohmann::json::parse(in);
  EXPECT_EQ(s["mpi_library"], odem::MpiContext::library_version());
  EXPECT_EQ(s["mpi_ranks"], 1);
  fs::remove_all(dir);
}

}  // namespace
