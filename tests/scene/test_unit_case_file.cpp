// The case-file reader (host/scene/case_file.cpp): values, defaults, particle ids and files,
// --set overrides, the example case, and the time-step check. Its messages for bad cases:
// tests/test_unit_case_file_errors.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "case_file_text.h"
#include "host/scene/case_file.h"
#include "host/common/errors.h"
#include "host/engine/materials.h"
#include "host/run/run_driver.h"
#include "host/io/snapshot.h"
#include "host/engine/timestep_check.h"

namespace odem {
namespace {

namespace fs = std::filesystem;


TEST(CaseFile, BaseCaseReadsAllValues) {
  const SimulationConfig c = load(kBase);
  EXPECT_EQ(c.case_name, "base");
  EXPECT_EQ(c.case_file, "case.toml");
  EXPECT_DOUBLE_EQ(c.dt, 1e-7);
  EXPECT_DOUBLE_EQ(c.end_time, 1e-3);
  EXPECT_EQ(c.steps, 0);
  EXPECT_EQ(c.total_steps(), 10000);
  EXPECT_DOUBLE_EQ(c.gravity.z, -9.81);
  EXPECT_DOUBLE_EQ(c.domain_min.x, -0.1);
  EXPECT_DOUBLE_EQ(c.domain_max.z, 0.2);
  EXPECT_EQ(c.rolling, RollingModel::epsd2);
  EXPECT_EQ(c.normal, NormalModel::hertz);  // the default
  EXPECT_DOUBLE_EQ(c.skin, 0.0);
  EXPECT_DOUBLE_EQ(c.contact_pool, 0.125);
  EXPECT_FALSE(c.strict);

  ASSERT_EQ(c.materials.size(), 2u);
  EXPECT_EQ(c.materials[1].name, "steel");
  EXPECT_DOUBLE_EQ(c.materials[0].youngs_modulus, 1e8);
  EXPECT_DOUBLE_EQ(c.materials[0].poisson_ratio, 0.3);
  EXPECT_DOUBLE_EQ(c.materials[1].density, 7800.0);
  EXPECT_EQ(c.material_index("steel"), 1);
  EXPECT_EQ(c.material_index("clay"), -1);

  ASSERT_EQ(c.pairs.size(), 2u);
  EXPECT_EQ(c.pairs[1].a, 0);
  EXPECT_EQ(c.pairs[1].b, 1);
  EXPECT_DOUBLE_EQ(c.pairs[0].restitution, 0.6);
  EXPECT_DOUBLE_EQ(c.pairs[0].friction, 0.52);
  EXPECT_DOUBLE_EQ(c.pairs[1].rolling_friction, 0.2);

  ASSERT_EQ(c.walls.size(), 2u);
  const Wall& plane = c.walls[0].wall;
  EXPECT_EQ(plane.type, kWallPlane);
  EXPECT_EQ(plane.material, 1);
  EXPECT_DOUBLE_EQ(plane.normal.z, 1.0);  // normalised from [0, 0, 2]
  const Wall& cylinder = c.walls[1].wall;
  EXPECT_EQ(c.walls[1].name, "wall 1 (cylinder)");
  EXPECT_EQ(cylinder.type, kWallCylinder);
  EXPECT_DOUBLE_EQ(cylinder.radius, 0.08);
  EXPECT_TRUE(std::isinf(cylinder.z_min) && cylinder.z_min < 0);
  EXPECT_DOUBLE_EQ(cylinder.z_max, 0.15);

  ASSERT_EQ(c.particles.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(c.particles.radius[i], 0.01);      // one radius for all
    EXPECT_DOUBLE_EQ(c.particles.velocity[i].z, -0.2);  // one velocity for all
    EXPECT_DOUBLE_EQ(c.particles.angular_velocity[i].x, 0.0);
    EXPECT_EQ(c.particles.material[i], 0);
  }
  EXPECT_DOUBLE_EQ(c.particles.position[1].x, 0.03);

  EXPECT_EQ(c.output.dir, "out");
  EXPECT_DOUBLE_EQ(c.output.snapshot_every, 1e-4);
  EXPECT_EQ(c.output.track, (std::vector<int64_t>{0, 2}));
  EXPECT_EQ(c.output.track_every, 10);
  EXPECT_DOUBLE_EQ(c.output.progress_every, 0.5);
}

// [contact] normal = "hooke" with its characteristic velocity (kernels/contact/normal_hooke.h).
TEST(CaseFile, HookeNormalModelAndCharacteristicVelocity) {
  const SimulationConfig c = load(with("rolling = \"epsd2\"",
                                       "normal = \"hooke\"\ncharacteristic_velocity = 2.5\n"
                                       "rolling = \"epsd2\""));
  EXPECT_EQ(c.normal, NormalModel::hooke);
  EXPECT_DOUBLE_EQ(c.characteristic_velocity, 2.5);
}

// [contact] rolling = "epsd3" with rolling_stiffness, [[pair]] rolling_viscous_damping
// (kernels/contact/rolling_epsd3.h).
TEST(CaseFile, Epsd3RollingStiffnessAndViscousDamping) {
  std::string text = with("rolling = \"epsd2\"", "rolling = \"epsd3\"\nrolling_stiffness = 2.25");
  text = with("rolling_friction = 0.3\n", "rolling_friction = 0.3\nrolling_viscous_damping = 0.4\n",
              text);
  text = with("rolling_friction = 0.2\n", "rolling_friction = 0.2\nrolling_viscous_damping = 0.0\n",
              text);
  const SimulationConfig c = load(text);
  EXPECT_EQ(c.rolling, RollingModel::epsd3);
  EXPECT_DOUBLE_EQ(c.rolling_stiffness, 2.25);
  EXPECT_DOUBLE_EQ(c.pairs[0].rolling_viscous_damping, 0.4);
  EXPECT_DOUBLE_EQ(c.pairs[1].rolling_viscous_damping, 0.0);
}

// [contact] history_update and history_reset (kernels/contact/tangential_history.h,
// kernels/neighbor/neighbor_view.h): LIGGGHTS' update and a reset at separation by default.
TEST(CaseFile, HistoryUpdateAndReset) {
  const SimulationConfig d = load(with("rolling = \"epsd2\"", "rolling = \"epsd2\""));
  EXPECT_EQ(d.history_update, HistoryUpdate::liggghts);
  EXPECT_EQ(d.history_reset, HistoryReset::at_separation);
  const SimulationConfig c = load(with("rolling = \"epsd2\"",
                                       "rolling = \"epsd2\"\nhistory_update = \"objective\"\n"
                                       "history_reset = \"at_rebuild\""));
  EXPECT_EQ(c.history_update, HistoryUpdate::objective);
  EXPECT_EQ(c.history_reset, HistoryReset::at_rebuild);
}

TEST(CaseFile, OptionalKeysTakeDefaults) {
  std::string text = with("name = \"base\"\n", "");
  text = with("[contact]\nrolling = \"epsd2\"\n", "", text);
  text = with("gravity = [0.0, 0.0, -9.81]\n", "", text);
  text = with("rolling_friction = 0.3\n", "", text);
  text = with("rolling_friction = 0.2\n", "", text);
  const SimulationConfig c = load_case_string(text, "", "runs/my_case.toml");
  EXPECT_EQ(c.case_name, "my_case");  // the file's stem
  EXPECT_EQ(c.rolling, RollingModel::none);
  EXPECT_DOUBLE_EQ(c.gravity.z, -9.81);
  EXPECT_DOUBLE_EQ(c.pairs[0].rolling_friction, 0.0);
}

TEST(CaseFile, ParticleIdsFollowBlockOrderAndPerParticleValues) {
  const std::string extra = R"([[particles]]
material = "steel"
radius = 0.005
position = [[0.0, 0.0, 0.1], [0.01, 0.0, 0.1]]
velocity = [1.0, 0.0, 0.0]
angular_velocity = [[0.0, 0.0, 1.0], [0.0, 0.0, 2.0]]
[[pair]]
materials = ["steel", "steel"]
restitution = 0.9
friction = 0.1
rolling_friction = 0.0
[output]
)";
  const SimulationConfig c = load(with("[output]\n", extra));
  ASSERT_EQ(c.particles.size(), 5u);
  EXPECT_EQ(c.particles.material[3], 1);
  EXPECT_DOUBLE_EQ(c.particles.radius[4], 0.005);
  EXPECT_DOUBLE_EQ(c.particles.position[4].x, 0.01);
  EXPECT_DOUBLE_EQ(c.particles.velocity[3].x, 1.0);  // bare vector: applies to all
  EXPECT_DOUBLE_EQ(c.particles.velocity[4].x, 1.0);
  EXPECT_DOUBLE_EQ(c.particles.angular_velocity[4].z, 2.0);
  EXPECT_DOUBLE_EQ(c.particles.velocity[0].z, -0.2);  // first block unchanged
}

TEST(CaseFile, ReplicateTilesTheBlock) {
  // Three grains of radius 0.01 at z = 0.05: the block spans z in [0.04, 0.06].
  const SimulationConfig c = load(with(kInlineVelocity, kInlineVelocity + "replicate = [1, 1, 2]\n"));
  ASSERT_EQ(c.particles.size(), 6u);
  EXPECT_DOUBLE_EQ(c.particles.position[3].z, 0.07);  // default spacing: the extent, 0.02 m
  EXPECT_DOUBLE_EQ(c.particles.position[5].y, 0.03);
  EXPECT_DOUBLE_EQ(c.particles.velocity[4].z, -0.2);
  const SimulationConfig spaced = load(with(
      kInlineVelocity, kInlineVelocity + "replicate = [1, 1, 2]\nreplicate_spacing = [1, 1, 0.05]\n"));
  ASSERT_EQ(spaced.particles.size(), 6u);
  EXPECT_DOUBLE_EQ(spaced.particles.position[5].z, 0.1);
  EXPECT_NE(error_of(with(kInlineVelocity, kInlineVelocity + "replicate = [2, 0, 1]\n"))
                .find("particles[0].replicate[1] = 0: must be >= 1"), std::string::npos);
  EXPECT_NE(error_of(with(kInlineVelocity, kInlineVelocity + "replicate_spacing = [1, 1, 1]\n"))
                .find("replicate_spacing = [1, 1, 1]: only together with 'replicate'"),
            std::string::npos);
  // The copies must fit the domain like any particle; the message names the copy's original.
  const std::string outside =
      error_of(with(kInlineVelocity, kInlineVelocity + "replicate = [1, 1, 10]\n"));
  EXPECT_NE(outside.find("particles[0].position[0] = [0, 0, 0.05]: particle 24 at (0, 0, 0.21)"), std::string::npos)
      << outside;
  EXPECT_NE(outside.find("is outside the domain"), std::string::npos) << outside;
}

TEST(CaseFile, StepsInsteadOfEndTime) {
  const SimulationConfig c = load(with("end_time = 1e-3", "steps = 250"));
  EXPECT_EQ(c.steps, 250);
  EXPECT_EQ(c.total_steps(), 250);
}

TEST(CaseFile, TotalStepsRoundsToCoverEndTime) {
  SimulationConfig c;
  c.dt = 3e-7;
  c.end_time = 1e-6;  // 3.33 steps -> 4
  EXPECT_EQ(c.total_steps(), 4);
  c.end_time = 3e-6;  // 10 steps within rounding error
  EXPECT_EQ(c.total_steps(), 10);
}


TEST(CaseFile, RelativePathsResolveAgainstTheCaseFolder) {
  const SimulationConfig c = load_case_file(kCasesDir + "/with_bed.toml");
  EXPECT_EQ(c.case_name, "with_bed");
  ASSERT_EQ(c.particles.size(), 4u);  // three from bed.txt, then the inline one
  EXPECT_DOUBLE_EQ(c.particles.position[1].x, 0.02);
  EXPECT_DOUBLE_EQ(c.particles.radius[2], 0.004);
  EXPECT_DOUBLE_EQ(c.particles.velocity[2].z, -0.1);  // the block's velocity, for all
  EXPECT_DOUBLE_EQ(c.particles.radius[3], 0.006);     // bare radius
  EXPECT_DOUBLE_EQ(c.particles.velocity[3].z, 0.0);
  EXPECT_EQ(c.steps, 100);
  EXPECT_EQ(fs::path(c.output.dir), (fs::path(kCasesDir) / "out/with_bed").lexically_normal());

  // The same text in memory resolves against the folder it is given.
  const std::string text = with(kInlineParticles, "file = \"bed.txt\"\n");
  const SimulationConfig s = load_case_string(text, kCasesDir, "case.toml");
  EXPECT_EQ(s.particles.size(), 3u);
  EXPECT_EQ(fs::path(s.output.dir), (fs::path(kCasesDir) / "out").lexically_normal());
}


TEST(CaseFile, SnapshotAsParticleFile) {
  const fs::path dir = fs::temp_directory_path() / "odem_test_case_file";
  fs::create_directories(dir);
  ParticleState s;
  s.resize(2);
  for (int i = 0; i < 2; ++i) {
    s.id[i] = i;
    s.position[i] = {0.01 * i, 0.0, 0.05};
    s.velocity[i] = {0.0, 0.0, -0.5 * i};
    s.angular_velocity[i] = {1.0, 0.0, 0.0};
    s.force[i] = s.torque[i] = {0, 0, 0};
    s.radius[i] = 0.004;
  }
  write_snapshot((dir / "settled.h5").string(), s, 0.1, 1000);
  const std::string block = "file = \"settled.h5\"\n";
  const std::string text =
      with(kInlineParticles + kInlineVelocity, block, with("track = [0, 2]", "track = [1]"));
  const SimulationConfig c = load_case_string(text, dir.string(), "case.toml");
  ASSERT_EQ(c.particles.size(), 2u);
  EXPECT_DOUBLE_EQ(c.particles.position[1].x, 0.01);
  EXPECT_DOUBLE_EQ(c.particles.velocity[1].z, -0.5);  // from the snapshot
  EXPECT_DOUBLE_EQ(c.particles.angular_velocity[0].x, 1.0);
  EXPECT_DOUBLE_EQ(c.particles.radius[0], 0.004);
  fs::remove_all(dir);
}

TEST(CaseFile, OverridesReplaceAndAddKeys) {
  const SimulationConfig c =
      load(kBase, {"simulation.dt=2e-7", "output.dir=\"x\"", "particles.0.velocity=[[0,0,-1]]",
                   "domain.max.2=0.3", "simulation.skin=1e-3", "simulation.contact_pool=0.5",
                   "name = \"renamed\""});
  EXPECT_DOUBLE_EQ(c.dt, 2e-7);
  EXPECT_EQ(c.output.dir, "x");
  EXPECT_DOUBLE_EQ(c.particles.velocity[2].z, -1.0);
  EXPECT_DOUBLE_EQ(c.domain_max.z, 0.3);
  EXPECT_DOUBLE_EQ(c.domain_max.y, 0.1);
  EXPECT_DOUBLE_EQ(c.skin, 1e-3);
  EXPECT_DOUBLE_EQ(c.contact_pool, 0.5);
  EXPECT_EQ(c.case_name, "renamed");
}

TEST(CaseFile, OverridingStepsDropsEndTimeAndBack) {
  const SimulationConfig by_steps = load(kBase, {"simulation.steps=10"});
  EXPECT_EQ(by_steps.steps, 10);
  EXPECT_DOUBLE_EQ(by_steps.end_time, 0.0);
  EXPECT_EQ(by_steps.total_steps(), 10);
  const SimulationConfig by_time =
      load(with("end_time = 1e-3", "steps = 5"), {"simulation.end_time=2e-6"});
  EXPECT_EQ(by_time.steps, 0);
  EXPECT_EQ(by_time.total_steps(), 20);
}


TEST(CaseFile, ExampleCaseIsValid) {
  const SimulationConfig c =
      load_case_file(std::string(ODEM_SOURCE_DIR) + "/cases/examples/two_spheres.toml");
  EXPECT_EQ(c.case_name, "two_spheres");
  EXPECT_EQ(c.particles.size(), 2u);
  EXPECT_TRUE(check_time_step(c).empty());
}

// One sand grain at rest without gravity: no impacts, so the Rayleigh time sets the limit.
TEST(TimeStepCheck, RayleighTimeByHand) {
  const SimulationConfig c =
      load(kBase, {"simulation.gravity=[0,0,0]", "particles.0.velocity=[[0,0,0]]"});
  // Li, Xu & Thornton, Powder Technol. 160 (2005) 219 (the LIGGGHTS form):
  //   T_R = pi R sqrt(rho / G) / (0.1631 nu + 0.8766),  G = E / (2 (1 + nu))
  const double G = 1e8 / (2.0 * 1.3);
  const double t_r = M_PI * 0.01 * std::sqrt(2600.0 / G) / (0.1631 * 0.3 + 0.8766);
  const TimeStepLimits limits = compute_time_step_limits(c);
  EXPECT_NEAR(limits.rayleigh_time, t_r, 1e-12 * t_r);
  EXPECT_NEAR(t_r, 2.791e-4, 1e-7);
  EXPECT_TRUE(std::isinf(limits.hertz_time));
  EXPECT_DOUBLE_EQ(limits.dt_max_recommended, 0.2 * t_r);
  EXPECT_NE(limits.limiting.find("Rayleigh time"), std::string::npos) << limits.limiting;
  EXPECT_TRUE(check_time_step(c).empty());

  const std::vector<std::string> warnings = check_time_step(load(kBase, {"simulation.dt=1e-4"}));
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("simulation.dt = 0.0001 s is above the recommended maximum"),
            std::string::npos)
      << warnings[0];
}

// Hertz contact time, Johnson (1985) ch. 11: t_H = 2.87 (m*^2 / (R* E*^2 v))^(1/5).
TEST(TimeStepCheck, HertzTimeOfTheFastestImpact) {
  const SimulationConfig c =
      load(kBase, {"simulation.gravity=[0,0,0]", "particles.0.velocity=[[0,0,-2]]"});
  const Material& sand = c.materials[0];
  const Material& steel = c.materials[1];
  const double m = sphere_mass(0.01, 2600.0), r = 0.01, v = 2.0;
  // Sand on sand: m* = m/2, R* = r/2, closing speed 2v.
  const double e_ss = 1.0 / (2.0 * (1.0 - 0.09) / 1e8);
  const double t_ss = 2.87 * std::pow((m / 2) * (m / 2) / ((r / 2) * e_ss * e_ss * 2 * v), 0.2);
  // Sand on a steel wall: m* = m, R* = r, speed v.
  const double e_sw = effective_youngs_modulus(sand, steel);
  const double t_sw = 2.87 * std::pow(m * m / (r * e_sw * e_sw * v), 0.2);
  const TimeStepLimits limits = compute_time_step_limits(c);
  EXPECT_NEAR(limits.hertz_time, std::min(t_ss, t_sw), 1e-9 * t_ss);
  EXPECT_DOUBLE_EQ(limits.dt_max_recommended, std::min(kRayleighFraction * limits.rayleigh_time,
                                                       kHertzFraction * limits.hertz_time));
}


// summary.json "time_step" holds the limits the check computed (cases/README.md): the sand
// grains at rest without gravity have no impacts (hertz_time null) and no bonds (bond_time null);
// "cpu_seconds" times the stepping.
TEST(TimeStepCheck, SummaryRecordsTheLimits) {
  SimulationConfig c = load(kBase, {"simulation.gravity=[0,0,0]", "particles.0.velocity=[[0,0,0]]",
                                    "simulation.end_time=1e-6", "output.snapshot_every=0"});
  c.output.dir = (fs::temp_directory_path() / "odem_test_time_step_summary").string();
  fs::remove_all(c.output.dir);
  RunOptions quiet;
  quiet.quiet = true;
  const nlohmann::json summary = run_case(c, quiet).summary;
  const nlohmann::json ts = summary.at("time_step");
  const TimeStepLimits limits = compute_time_step_limits(c);
  EXPECT_EQ(ts.at("dt").get<double>(), 1e-7);
  EXPECT_EQ(ts.at("rayleigh_time").get<double>(), limits.rayleigh_time);
  EXPECT_TRUE(ts.at("hertz_time").is_null());
  EXPECT_TRUE(ts.at("bond_time").is_null());
  EXPECT_EQ(ts.at("dt_max_recommended").get<double>(), kRayleighFraction * limits.rayleigh_time);
  EXPECT_EQ(ts.at("limiting").get<std::string>(), limits.limiting);
  EXPECT_DOUBLE_EQ(ts.at("dt_over_recommended").get<double>(), 1e-7 / limits.dt_max_recommended);
  // The stepping's CPU time: positive, and no more than its wall time on every thread.
  const double cpu = summary.at("cpu_seconds").get<double>();
  EXPECT_GT(cpu, 0.0);
  EXPECT_LE(cpu, summary.at("wall_seconds").get<double>() * summary.at("threads").get<int>() + 1e-3);
  fs::remove_all(c.output.dir);
}

}  // namespace
}  // namespace odem
