// `cmake --install` gives a relocatable odem (host/common/install_paths.h: nothing found through a
// compiled-in source path): installed into a prefix that is then moved, odem runs a small crater
// impact and draws its figures with the installed Python tools, and the installed campaign tool
// finds the installed odem. The build folder's own odem finds the copies the build made.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "tests/small_crater_case.h"
#include "tests/shell_command.h"

namespace {

namespace fs = std::filesystem;

int run(const std::string& command, std::string& output) {
  return odem::test::run_shell(command, output);
}

TEST(Install, AMovedInstallRunsACaseAndDrawsItsFigures) {
  const fs::path root = fs::temp_directory_path() / ("odem_install_" + std::to_string(getpid()));
  fs::remove_all(root);
  fs::create_directories(root);
  std::string out;
  ASSERT_EQ(run("cmake --install '" ODEM_BUILD_DIR "' --prefix '" + (root / "first").string() + "'",
                out), 0) << out;
  fs::rename(root / "first", root / "moved");  // nothing may point back at the first prefix
  const fs::path prefix = root / "moved", odem = prefix / "bin" / "odem";
  ASSERT_TRUE(fs::is_regular_file(prefix / "share/odem/python/crater_figures.py"));
  ASSERT_TRUE(fs::is_regular_file(prefix / "share/odem/cases/crater/demo.toml"));
  { std::ofstream(root / "case.toml") << odem::test::small_crater_case() << "figures = true\n"; }
  ASSERT_EQ(run("env -u ODEM_PYTHON_DIR '" + odem.string() + "' run '" + (root / "case.toml").string() +
                    "' --out '" + (root / "run").string() + "' --quiet", out), 0) << out;
  for (const char* figure : {"profiles.png", "top_view.png", "topography.png", "projectile.png"})
    EXPECT_GT(fs::file_size(root / "run" / figure), 1000u) << figure;

  // The installed campaign tool picks the installed odem.
  { std::ofstream(root / "campaign.toml") << "case = \"case.toml\"\nout = \"runs\"\n"
                                             "[[matrix]]\ntensile_strength = [1e32]\n"
                                             "drop_height = [0.05]\nspin_energy_ratio = [0.0]\n"; }
  ASSERT_EQ(run("/usr/bin/python3 '" + (prefix / "share/odem/python/crater_campaign.py").string() +
                    "' '" + (root / "campaign.toml").string() + "' --dry-run", out), 0) << out;
  EXPECT_NE(out.find(fs::weakly_canonical(odem).string()), std::string::npos) << out;
  fs::remove_all(root);
}

}  // namespace
