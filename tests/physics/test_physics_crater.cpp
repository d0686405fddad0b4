// A solid projectile makes a crater, and a deeper and wider one when it falls from higher up.
//
// tests/data/crater/impact.toml: a bonded projectile of 30 paper grains (D_p = 4.0 mm) whose bonds
// never break (sigma_p = 1e32 Pa) falls without spin on a bed of ~4500 grains of the paper's sand
// (poured, settled and cut flat by [prepare]). The paper (Carvalho, Lima & Franklin 2023, Fig. 5
// and its Table of crater sizes) finds for solid projectiles D_c > D_p at every height, a
// penetration depth delta > 0 that grows with h, and D_c growing with the impact energy (D_c ∝
// h^(1/4) for large beds). At this size we check the signs and the ordering, which any sound
// granular impact obeys (more energy, deeper and wider crater), not the exponent. The heights,
// 0.05 and 0.2 m, keep the projectile off the floor of this 6-mm bed (from 0.5 m it reaches the
// floor and bounces out of its crater).
// The final penetration depth is checked for its sign only, not for its ordering: the bed
// pushes the projectile back up after the impact (the rebound the paper mentions), by an amount
// that differs from one packing to the next. Measured (perf/RESULTS.md, session 11): on the
// bed poured with the summation order of the direct partner sums, the projectile from 0.2 m
// reached 2.3 mm below the surface and rose back to 0.25 mm, under a crater 5.1 mm deep (from
// 0.05 m: 1.96 mm); 748c9f3's binary, on that same bed, ends at 0.47 mm, and on the bed it
// pours itself at 3.3 mm. The ordering holds for the means of many impacts, not for one.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

namespace {

namespace fs = std::filesystem;

const std::string kCase = std::string(ODEM_SOURCE_DIR) + "/tests/data/crater/impact.toml";
constexpr double kProjectileDiameter = 0.0040;  // agglomerate.0.diameter of impact.toml (m)

struct Crater {
  double diameter, depth, penetration_depth, broken_bond_percent;
};

// Runs the impact from drop height h (V_p = sqrt(2 g h)) on the bed cached in `bed`, into `out`.
Crater impact(const fs::path& bed, const fs::path& out, double h) {
  const double speed = std::sqrt(2.0 * 9.81 * h);
  const std::string cmd = std::string(ODEM_BINARY) + " run " + kCase + " --quiet --out " +
                          out.string() + " --set 'prepare.bed_file=\"" + bed.string() + "\"'" +
                          " --set 'particles.0.file=\"" + bed.string() + "\"'" +
                          " --set 'agglomerate.0.velocity=[0.0, 0.0, " + std::to_string(-speed) +
                          "]'";
  const int status = std::system(cmd.c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << cmd;
  std::ifstream in(out / "summary.json");
  const nlohmann::json c = nlohmann::json::parse(in).at("crater");
  std::printf("[ crater ] h = %.2f m: D_c = %.2f mm (%s), depth %.2f mm, delta %.2f mm, %.1f %% broken\n",
              h, 1e3 * c.at("diameter").get<double>(), c.at("diameter_method").get<std::string>().c_str(),
              1e3 * c.at("depth").get<double>(), 1e3 * c.at("penetration_depth").get<double>(),
              c.at("broken_bond_percent").get<double>());
  EXPECT_TRUE(c.at("crater_found").get<bool>());
  return {c.at("diameter").get<double>(), c.at("depth").get<double>(),
          c.at("penetration_depth").get<double>(), c.at("broken_bond_percent").get<double>()};
}

TEST(CraterImpact, SolidProjectileMakesACraterGrowingWithDropHeight) {
  const fs::path dir = fs::temp_directory_path() / ("odem_crater_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path bed = dir / "bed.h5";
  const Crater low = impact(bed, dir / "h0.05", 0.05);
  const Crater high = impact(bed, dir / "h0.2", 0.2);
  for (const Crater& c : {low, high}) {
    EXPECT_GT(c.diameter, kProjectileDiameter);
    EXPECT_GT(c.penetration_depth, 0.0);
    EXPECT_GT(c.depth, 0.0);
    EXPECT_EQ(c.broken_bond_percent, 0.0);  // sigma_p = 1e32: a solid projectile
  }
  EXPECT_GT(high.depth, low.depth);
  EXPECT_GT(high.diameter, low.diameter);
  fs::remove_all(dir);
}

}  // namespace
