// ParaView opens odem's output (issue 26): a small bonded impact with 6 snapshots is read by
// ParaView's own XDMF reader (pvbatch under xvfb-run, tests/paraview/open_snapshots.py), which
// finds every particle, the arrays and the 6 time steps, and renders the last one as spheres of
// the grains' radii coloured by speed into a PNG. Skipped with a message where ParaView
// (Debian paraview, python3-paraview) or xvfb-run (xvfb, xauth, libgl1-mesa-dri) is missing;
// tests/setup.sh installs them.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "tests/odem_process.h"
#include "tests/shell_command.h"
#include "tests/small_crater_case.h"

namespace {

namespace fs = std::filesystem;

TEST(ParaView, OpensTheSnapshotsAndRendersTheBed) {
  std::string out;
  if (odem::test::run_shell("command -v pvbatch && command -v xvfb-run", out) != 0)
    GTEST_SKIP() << "ParaView's pvbatch or xvfb-run is not installed (bash tests/setup.sh)";
  const fs::path dir = fs::temp_directory_path() / ("odem_paraview_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  { std::ofstream(dir / "case.toml") << odem::test::small_crater_case(); }
  const odem::test::OdemResult r = odem::test::run_odem(
      {"run", (dir / "case.toml").string(), "--out", (dir / "run").string(), "--quiet", "--set",
       "output.snapshot_every=0.001"}, (dir / "log").string());
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string script = std::string(ODEM_SOURCE_DIR) + "/tests/paraview/open_snapshots.py";
  const std::string render = "timeout 300 xvfb-run -a -s '-screen 0 1024x768x24' pvbatch '" +
                             script + "' '" + (dir / "run").string() + "' '" +
                             (dir / "bed.png").string() + "'";
  // An X server that xvfb-run started but pvbatch could not reach (seen once on a loaded CI
  // machine: "bad X server connection") is the environment's, not the output's: tried 3 times.
  int code = 0;
  for (int attempt = 0; attempt < 3; ++attempt) {
    code = odem::test::run_shell(render, out);
    if (code == 0 || out.find("bad X server connection") == std::string::npos) break;
  }
  ASSERT_EQ(code, 0) << out;
  EXPECT_NE(out.find("points 72\n"), std::string::npos) << out;  // 60 grains + 12 in the projectile
  EXPECT_NE(out.find("arrays angular_velocity,flags,force,id,material,radius,torque,velocity\n"),
            std::string::npos) << out;
  EXPECT_NE(out.find("times 0,0.001,0.002,0.003,0.004,0.005\n"), std::string::npos) << out;
  EXPECT_NE(out.find("png 800 600\n"), std::string::npos) << out;
  EXPECT_GT(fs::file_size(dir / "bed.png"), 10000u) << "an empty view is a few kB";
  fs::remove_all(dir);
}

}  // namespace
