// `cmake --install` gives a relocatable odem (host/common/install_paths.h: nothing found through a
// compiled-in source path): installed into a prefix that is then moved, odem runs a small crater
// impact and draws its figures with the installed Python tools, and the installed campaign tool
// finds the installed odem. The build folder's own odem finds the copies the build made.
// The installed CMake package (CMakeLists.txt, "The package"), moved too, builds and runs a
// project of its own with find_package(odem). A build with ODEM_NATIVE=OFF (the asan preset) uses
// no instruction beyond its ODEM_ARCH.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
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

// A value of the build's CMakeCache.txt ("NAME:TYPE=value"), empty if it is not there.
std::string cache_value(const std::string& name) {
  std::ifstream cache(ODEM_BUILD_DIR "/CMakeCache.txt");
  for (std::string line; std::getline(cache, line);)
    if (line.rfind(name + ":", 0) == 0) return line.substr(line.find('=') + 1);
  return "";
}

// An empty folder of this test in the temporary folder.
fs::path fresh_root(const std::string& tag) {
  const fs::path root =
      fs::temp_directory_path() / ("odem_" + tag + "_" + std::to_string(getpid()));
  fs::remove_all(root);
  fs::create_directories(root);
  return root;
}

std::string text_of(const fs::path& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// The project outside odem's tree: it reads a case file as `odem run` does (host/cli/main.cpp)
// and advances it the given number of steps.
const char* kConsumerCMake = R"(cmake_minimum_required(VERSION 3.20)
project(odem_consumer LANGUAGES CXX)
find_package(odem )" ODEM_VERSION R"( REQUIRED)
add_executable(app app.cpp)
target_link_libraries(app PRIVATE odem::odem)
)";
const char* kConsumerSource = R"(#include <cstdio>
#include <cstdlib>

#include "host/engine/simulation.h"
#include "host/run/bed_preparation.h"
#include "host/scene/case_file.h"

int main(int argc, char** argv) {
  if (argc != 3) return 2;
  const odem::SimulationConfig config = odem::load_case_file(argv[1], {}, odem::prepare_bed);
  odem::Simulation simulation(config);
  simulation.advance(std::atol(argv[2]));
  std::printf("steps %ld kinetic_energy %.9e\n", simulation.step(),
              simulation.kinetic_energy().total_kinetic());
}
)";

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

TEST(Install, AMovedPackageBuildsAndRunsAProjectOfItsOwn) {
  if (cache_value("ODEM_OFFLOAD") != "none")
    GTEST_SKIP() << "only the CPU build installs the package (CMakeLists.txt says why)";
  const fs::path root = fresh_root("package");
  std::string out;
  ASSERT_EQ(run("cmake --install '" ODEM_BUILD_DIR "' --prefix '" + (root / "first").string() + "'",
                out), 0) << out;
  fs::rename(root / "first", root / "moved");
  const fs::path prefix = root / "moved";
  const fs::path package = prefix / cache_value("CMAKE_INSTALL_LIBDIR") / "cmake" / "odem";
  ASSERT_TRUE(fs::is_regular_file(prefix / "include/odem/host/engine/simulation.h"));
  ASSERT_TRUE(fs::is_regular_file(prefix / "include/odem/kernels/core/parallel.h"));
  // Relocatable: no file of the package names the source, the build or the first prefix.
  for (const auto& entry : fs::directory_iterator(package)) {
    const std::string text = text_of(entry.path());
    for (const std::string& path : {std::string(ODEM_SOURCE_DIR), std::string(ODEM_BUILD_DIR),
                                   (root / "first").string()})
      EXPECT_EQ(text.find(path), std::string::npos) << entry.path() << " names " << path;
  }

  const fs::path app = root / "app";
  fs::create_directories(app);
  { std::ofstream(app / "CMakeLists.txt") << kConsumerCMake; }
  { std::ofstream(app / "app.cpp") << kConsumerSource; }
  { std::ofstream(root / "case.toml") << odem::test::small_crater_case(); }
  // The compiler and generator of the odem build: the package carries its compiler's options.
  ASSERT_EQ(run("cmake -S '" + app.string() + "' -B '" + (app / "build").string() + "' -G '" +
                    cache_value("CMAKE_GENERATOR") + "' -DCMAKE_CXX_COMPILER='" +
                    cache_value("CMAKE_CXX_COMPILER") + "' -DCMAKE_BUILD_TYPE=" +
                    cache_value("CMAKE_BUILD_TYPE") + " -DCMAKE_PREFIX_PATH='" + prefix.string() +
                    "'", out), 0) << out;
  ASSERT_EQ(run("cmake --build '" + (app / "build").string() + "'", out), 0) << out;
  ASSERT_EQ(run("'" + (app / "build" / "app").string() + "' '" + (root / "case.toml").string() +
                    "' 300", out), 0) << out;
  std::istringstream line(out);
  std::string steps_word, energy_word;
  long steps = 0;
  double energy = 0.0;
  line >> steps_word >> steps >> energy_word >> energy;
  EXPECT_EQ(steps_word + " " + energy_word, "steps kinetic_energy") << out;
  EXPECT_EQ(steps, 300) << out;
  EXPECT_TRUE(std::isfinite(energy) && energy > 0.0) << out;  // the projectile falls at 1 m/s
  fs::remove_all(root);
}

// With ODEM_NATIVE=OFF at ODEM_ARCH x86-64 or x86-64-v2, odem has no VEX or EVEX instruction (AVX
// and later: v-prefixed mnemonics on xmm, ymm, zmm registers), which -march=native gives on every
// CPU with AVX. tests/run_all.sh's asan build is such a build.
TEST(Install, APortableBuildUsesNoInstructionBeyondItsArch) {
  const std::string arch = cache_value("ODEM_ARCH"), native = cache_value("ODEM_NATIVE");
  const bool native_off = native == "OFF" || native == "0" || native == "FALSE" || native == "NO";
  if (!native_off || cache_value("ODEM_OFFLOAD") != "none" ||
      (arch != "x86-64" && arch != "x86-64-v2"))
    GTEST_SKIP() << "not a portable CPU build at the x86-64 or x86-64-v2 level";
  std::string out;
  ASSERT_EQ(run("objdump -d --no-show-raw-insn '" ODEM_BINARY "' > /dev/null", out), 0) << out;
  ASSERT_EQ(run("objdump -d --no-show-raw-insn '" ODEM_BINARY "' | "
                "grep -E '^ *[0-9a-f]+:\\s+v[a-z0-9]+\\s.*%[xyz]mm' | head -n 5", out), 0);
  EXPECT_EQ(out, "") << "odem, built for " << arch << ", has AVX instructions";
}

}  // namespace
