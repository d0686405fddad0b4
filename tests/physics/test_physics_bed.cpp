// Bed preparation (host/run/bed_preparation.h): 800 polydisperse sand grains with the paper's
// parameters (Carvalho, Lima & Franklin 2023, Tables I-II) poured into a steel cylinder, settled
// and cut flat. References: the paper's bed packing fraction 0.554; random packings of frictional
// polydisperse spheres lie between random loose (~0.55) and random close packing (~0.64), and a
// narrow container lowers the bulk value (wall layers) — the issue asks for [0.54, 0.62]. The
// residual kinetic energy bound: the reference 50k-grain bed of ../shared/beds (LIGGGHTS) was
// taken as settled at 6.3e-7 J, 1.3e-11 J per grain; we ask for < 1e-10 J per grain.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "host/run/bed_preparation.h"
#include "host/io/snapshot.h"

namespace {

namespace fs = std::filesystem;

TEST(BedPreparation, PouredBedSettlesToARandomPacking) {
  const fs::path dir = fs::temp_directory_path() / ("odem_bed_" + std::to_string(getpid()));
  fs::create_directories(dir);
  odem::PrepareSpec spec;
  spec.bed_case = std::string(ODEM_SOURCE_DIR) + "/tests/data/crater/bed.toml";
  spec.bed_file = (dir / "bed.h5").string();
  spec.cut_height = 0.005;
  odem::prepare_bed(spec);

  const odem::ParticleState bed = odem::read_snapshot(spec.bed_file);
  std::ifstream in(spec.bed_file + ".json");
  const nlohmann::json report = nlohmann::json::parse(in);
  const double packing = report.at("packing_fraction").get<double>();
  const double kinetic = report.at("kinetic_energy_at_end_of_settling").get<double>();
  const std::size_t grains = report.at("grains").get<std::size_t>();
  std::printf("[ bed ] %zu grains, packing %.4f, coordination %.2f, KE %.3g J, roughness %.3g m\n",
              grains, packing, report.at("coordination_number").get<double>(), kinetic,
              report.at("surface_roughness").get<double>());
  EXPECT_EQ(bed.size(), grains);
  EXPECT_GT(report.at("removed_above_cut").get<std::size_t>(), 0u);
  EXPECT_GE(packing, 0.54);
  EXPECT_LE(packing, 0.62);
  EXPECT_LT(kinetic, 1e-10 * 800);
  for (std::size_t i = 0; i < bed.size(); ++i) {
    EXPECT_LE(bed.position[i].z, spec.cut_height);
    EXPECT_EQ(bed.velocity[i].x, 0.0);
  }
  // The surface is flat to within a grain radius after the cut.
  EXPECT_LT(report.at("surface_roughness").get<double>(), 0.5e-3);
  EXPECT_NEAR(report.at("surface_z").get<double>(), spec.cut_height, 1.4e-3);
  fs::remove_all(dir);
}

}  // namespace
