// perf/liggghts/compare.py without LIGGGHTS (CI has none): the inputs it writes from one scene
// definition stay valid for this build's odem (every small scene, every normal and rolling model,
// run for a few steps) and say the same model to LIGGGHTS (its pair_style and wall/gran lines,
// its atom count), and it refuses to run without a LIGGGHTS executable. The comparison itself
// needs a LIGGGHTS binary (perf/liggghts/README.md; results in perf/RESULTS.md).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "tests/odem_process.h"
#include "tests/shell_command.h"

namespace {

namespace fs = std::filesystem;

const std::string kCompare =
    "/usr/bin/python3 " + std::string(ODEM_SOURCE_DIR) + "/perf/liggghts/compare.py";

int run(const std::string& command, std::string& output) {
  return odem::test::run_shell(command, output);
}

std::string read(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

struct Models {
  std::string normal, rolling;
};

class LiggghtsCompare : public ::testing::TestWithParam<Models> {};

TEST_P(LiggghtsCompare, InputsRunInOdemAndNameTheSameModelToLiggghts) {
  const Models m = GetParam();
  const fs::path work = fs::temp_directory_path() /
                        ("odem_liggghts_inputs_" + m.normal + "_" + m.rolling + "_" +
                         std::to_string(getpid()));
  fs::remove_all(work);
  std::string out;
  ASSERT_EQ(run(kCompare + " --inputs-only --scene pair_normal --scene pair_oblique_spin "
                "--scene plane_bounce --scene cylinder_slide --normal " + m.normal +
                    " --rolling " + m.rolling + " --work '" + work.string() + "'",
                out), 0) << out;
  const std::string suffix = m.normal == "hertz" ? "" : "_" + m.normal;
  const std::string rolling = m.rolling == "none" ? "" : " rolling_friction " + m.rolling;
  const std::string model = "model " + m.normal + " tangential history" + rolling;
  for (const char* scene : {"pair_normal", "pair_oblique_spin", "plane_bounce", "cylinder_slide"}) {
    const fs::path dir = work / (std::string(scene) + "_" + m.rolling + suffix);
    const std::string in = read(dir / "liggghts" / "in.liggghts");
    EXPECT_NE(in.find("pair_style gran " + model + "\n"), std::string::npos) << scene << "\n" << in;
    const std::string data = read(dir / "liggghts" / "data.liggghts");
    const int atoms = std::string(scene).rfind("pair", 0) == 0 ? 2 : 1;
    EXPECT_NE(data.find("\n" + std::to_string(atoms) + " atoms\n"), std::string::npos) << scene;
    if (std::string(scene) != "pair_normal" && std::string(scene) != "pair_oblique_spin")
      EXPECT_NE(in.find("wall/gran " + model + " primitive"), std::string::npos) << scene;
    const std::string case_file = (dir / "odem" / "case.toml").string();
    const std::string odem = std::string(odem::test::odem_binary()) + " run '" + case_file +
                             "' --quiet --set simulation.steps=20 --out '" +
                             (dir / "odem" / "out").string() + "'";
    EXPECT_EQ(run(odem, out), 0) << scene << ": " << out;
    EXPECT_NE(read(dir / "odem" / "case.toml").find("normal = \"" + m.normal + "\""),
              std::string::npos);
  }
  fs::remove_all(work);
}

INSTANTIATE_TEST_SUITE_P(Models, LiggghtsCompare,
                         ::testing::Values(Models{"hertz", "none"}, Models{"hertz", "epsd2"},
                                           Models{"hertz", "cdt"}, Models{"hooke", "epsd3"}),
                         [](const auto& info) { return info.param.normal + "_" + info.param.rolling; });

TEST(LiggghtsCompare, RefusesWithoutALiggghtsExecutable) {
  std::string out;
  EXPECT_NE(run("env -u LIGGGHTS_BIN " + kCompare + " --scene pair_normal", out), 0);
  EXPECT_NE(out.find("no LIGGGHTS executable"), std::string::npos) << out;
}

}  // namespace
