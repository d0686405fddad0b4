// The case-file reader (host/scene/case_file.cpp), particle files and the time-step check.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "host/scene/case_file.h"
#include "host/common/errors.h"
#include "host/engine/materials.h"
#include "host/run/run_driver.h"
#include "host/io/snapshot.h"
#include "host/engine/timestep_check.h"

namespace odem {
namespace {

namespace fs = std::filesystem;

const std::string kCasesDir = std::string(ODEM_SOURCE_DIR) + "/tests/data/cases";

// A valid case; the bad cases below each change one thing. Line numbers matter to the messages.
const std::string kBase = R"(name = "base"
[simulation]
dt = 1e-7
end_time = 1e-3
gravity = [0.0, 0.0, -9.81]
[domain]
min = [-0.1, -0.1, 0.0]
max = [0.1, 0.1, 0.2]
[contact]
rolling = "epsd2"
[[material]]
name = "sand"
youngs_modulus = 1e8
poisson_ratio = 0.3
density = 2600.0
[[material]]
name = "steel"
youngs_modulus = 2e11
poisson_ratio = 0.3
density = 7800.0
[[pair]]
materials = ["sand", "sand"]
restitution = 0.6
friction = 0.52
rolling_friction = 0.3
[[pair]]
materials = ["sand", "steel"]
restitution = 0.5
friction = 0.4
rolling_friction = 0.2
[[wall]]
type = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 2.0]
material = "steel"
[[wall]]
type = "cylinder"
center = [0.0, 0.0]
radius = 0.08
material = "steel"
z_max = 0.15
[[particles]]
material = "sand"
radius = [0.01]
position = [[0.0, 0.0, 0.05], [0.03, 0.0, 0.05], [0.0, 0.03, 0.05]]
velocity = [[0.0, 0.0, -0.2]]
[output]
dir = "out"
snapshot_every = 1e-4
track = [0, 2]
track_every = 10
progress_every = 0.5
)";

// The lines of kBase that give the particles inline, and their velocity.
const std::string kInlineParticles =
    "radius = [0.01]\n"
    "position = [[0.0, 0.0, 0.05], [0.03, 0.0, 0.05], [0.0, 0.03, 0.05]]\n";
const std::string kInlineVelocity = "velocity = [[0.0, 0.0, -0.2]]\n";

// kBase with `from` (which must occur exactly once) replaced by `to`.
std::string with(const std::string& from, const std::string& to, std::string text = kBase) {
  const std::size_t at = text.find(from);
  if (at == std::string::npos || text.find(from, at + 1) != std::string::npos)
    throw std::logic_error("test setup: '" + from + "' must occur exactly once");
  return text.replace(at, from.size(), to);
}

SimulationConfig load(const std::string& text, const std::vector<std::string>& overrides = {}) {
  return load_case_string(text, "", "case.toml", overrides);
}

// The InputError message of loading `text`, or "" if it loads.
std::string error_of(const std::string& text, const std::vector<std::string>& overrides = {},
                     const std::string& base_dir = "") {
  try {
    load_case_string(text, base_dir, "case.toml", overrides);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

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

struct BadCase {
  const char* what;
  std::string text;
  std::vector<std::string> expected;  // substrings of the message
};

std::vector<BadCase> bad_cases() {
  const std::string missing_file =
      with(kInlineParticles + kInlineVelocity, "file = \"nope.txt\"\n");
  return {
      {"syntax error", with("dt = 1e-7", "dt = "), {"case.toml:3:", "TOML syntax error"}},
      {"duplicate key", with("dt = 1e-7", "dt = 1e-7\ndt = 2e-7"), {"case.toml:4:", "syntax"}},
      {"misspelt key",
       with("dt = 1e-7", "dtt = 1e-7"),
       {"case.toml:3:1: simulation.dtt: unknown key; did you mean 'dt'?"}},
      {"misspelt table",
       with("[output]", "[outptu]"),
       {"outptu: unknown table; did you mean 'output'?"}},
      {"first unknown key in file order",
       with("dt = 1e-7", "zeta = 1\nalpha = 2\ndt = 1e-7"),
       {"case.toml:3:1: simulation.zeta: unknown key"}},
      {"unknown key without near match",
       with("density = 2600.0", "density = 2600.0\ncolour = 3"),
       {"case.toml:16:1: material[0].colour: unknown key (allowed here: 'name'"}},
      {"misspelt top-level array",
       with("[[wall]]\ntype = \"plane\"", "[[walls]]\ntype = \"plane\""),
       {"walls: unknown table; did you mean 'wall'?"}},
      {"number given as string",
       with("dt = 1e-7", "dt = \"1e-7\""),
       {"case.toml:3:1: simulation.dt: expected a number, got a string"}},
      {"vector too short",
       with("gravity = [0.0, 0.0, -9.81]", "gravity = [0.0, -9.81]"),
       {"case.toml:5:1: simulation.gravity = [0, -9.81]: expected an array of 3 numbers, got 2"}},
      {"steps not an integer",
       with("end_time = 1e-3", "steps = 1e4"),
       {"simulation.steps: expected an integer, got a floating-point number"}},
      {"end_time and steps",
       with("end_time = 1e-3", "end_time = 1e-3\nsteps = 10"),
       {"case.toml:5:1: simulation.steps = 10: give either end_time or steps, not both"}},
      {"neither end_time nor steps",
       with("end_time = 1e-3\n", ""),
       {"simulation: missing 'end_time' or 'steps'"}},
      {"missing dt",
       with("dt = 1e-7\n", ""),
       {"case.toml:2:", "simulation: missing required key 'dt'"}},
      {"dt <= 0", with("dt = 1e-7", "dt = -1e-7"), {"simulation.dt = -1e-7: must be > 0"}},
      {"end_time <= 0",
       with("end_time = 1e-3", "end_time = 0.0"),
       {"simulation.end_time = 0: must be > 0"}},
      {"steps <= 0", with("end_time = 1e-3", "steps = 0"), {"simulation.steps = 0: must be >= 1"}},
      {"negative skin",
       with("dt = 1e-7", "dt = 1e-7\nskin = -1e-3"),
       {"simulation.skin = -0.001: must be >= 0"}},
      {"negative contact pool",
       with("dt = 1e-7", "dt = 1e-7\ncontact_pool = -0.5"),
       {"simulation.contact_pool = -0.5: must be >= 0"}},
      {"infinite dt", with("dt = 1e-7", "dt = inf"), {"simulation.dt = inf: must be finite"}},
      {"strict not a boolean",
       with("dt = 1e-7", "dt = 1e-7\nstrict = \"yes\""),
       {"simulation.strict: expected a boolean"}},
      {"domain max below min",
       with("max = [0.1, 0.1, 0.2]", "max = [0.1, -0.2, 0.2]"),
       {"case.toml:8:1: domain.max = [0.1, -0.2, 0.2]: must be greater than domain.min"}},
      {"missing domain",
       with("[domain]\nmin = [-0.1, -0.1, 0.0]\nmax = [0.1, 0.1, 0.2]\n", ""),
       {"missing required table [domain]"}},
      {"unknown rolling model",
       with("rolling = \"epsd2\"", "rolling = \"epds2\""),
       {"case.toml:10:1: contact.rolling = \"epds2\": unknown value; did you mean 'epsd2'?"}},
      {"unknown normal model",
       with("rolling = \"epsd2\"", "normal = \"hook\"\nrolling = \"epsd2\""),
       {"case.toml:10:1: contact.normal = \"hook\": unknown value; did you mean 'hooke'?"}},
      {"normal model far from every choice",
       with("rolling = \"epsd2\"", "normal = \"linear\"\nrolling = \"epsd2\""),
       {"contact.normal = \"linear\": unknown value (expected one of: 'hertz', 'hooke')"}},
      {"hooke without its characteristic velocity",
       with("rolling = \"epsd2\"", "normal = \"hooke\"\nrolling = \"epsd2\""),
       {"contact: missing required key 'characteristic_velocity' (contact.normal is \"hooke\")"}},
      {"hooke's characteristic velocity below LIGGGHTS' 1e-2 m/s",
       with("rolling = \"epsd2\"",
            "normal = \"hooke\"\ncharacteristic_velocity = 0.001\nrolling = \"epsd2\""),
       {"contact.characteristic_velocity = 0.001: must be >= 0.01"}},
      {"characteristic velocity with hertz",
       with("rolling = \"epsd2\"", "characteristic_velocity = 1.0\nrolling = \"epsd2\""),
       {"contact.characteristic_velocity = 1: applies only to contact.normal = \"hooke\""}},
      {"epsd3 without its rolling stiffness",
       with("rolling = \"epsd2\"", "rolling = \"epsd3\""),
       {"contact: missing required key 'rolling_stiffness' (contact.rolling is \"epsd3\")"}},
      {"epsd3's rolling stiffness below LIGGGHTS' 1",
       with("rolling = \"epsd2\"", "rolling = \"epsd3\"\nrolling_stiffness = 0.5"),
       {"contact.rolling_stiffness = 0.5: must be >= 1"}},
      {"rolling stiffness with epsd2",
       with("rolling = \"epsd2\"", "rolling = \"epsd2\"\nrolling_stiffness = 2.0"),
       {"contact.rolling_stiffness = 2: applies only to contact.rolling = \"epsd3\""}},
      {"epsd3 without the pair's rolling viscous damping",
       with("rolling = \"epsd2\"", "rolling = \"epsd3\"\nrolling_stiffness = 2.0"),
       {"pair[0]: missing required key 'rolling_viscous_damping' (contact.rolling is \"epsd3\")"}},
      {"rolling viscous damping with epsd2",
       with("rolling_friction = 0.3\n", "rolling_friction = 0.3\nrolling_viscous_damping = 0.1\n"),
       {"pair[0].rolling_viscous_damping = 0.1: applies only to contact.rolling = \"epsd3\""}},
      {"Young's modulus <= 0",
       with("youngs_modulus = 1e8", "youngs_modulus = 0"),
       {"case.toml:13:1: material[0].youngs_modulus = 0: must be > 0"}},
      {"Poisson ratio 0.5",
       with("poisson_ratio = 0.3\ndensity = 2600.0", "poisson_ratio = 0.5\ndensity = 2600.0"),
       {"case.toml:14:1: material[0].poisson_ratio = 0.5: must be in [0, 0.5)"}},
      {"negative Poisson ratio",
       with("poisson_ratio = 0.3\ndensity = 7800.0", "poisson_ratio = -0.1\ndensity = 7800.0"),
       {"case.toml:19:1: material[1].poisson_ratio = -0.1: must be in [0, 0.5)"}},
      {"density <= 0",
       with("density = 7800.0", "density = -1.0"),
       {"case.toml:20:1: material[1].density = -1: must be > 0"}},
      {"missing material key",
       with("density = 7800.0\n", ""),
       {"case.toml:16:1: material[1]: missing required key 'density'"}},
      {"duplicate material",
       with("name = \"steel\"", "name = \"sand\""),
       {"case.toml:17:1: material[1].name = \"sand\": duplicate material name"}},
      {"section as an array of tables",
       with("[simulation]", "[[simulation]]"),
       {"case.toml:2:", "simulation: expected a table, got an array"}},
      {"pair names an unknown material",
       with("[\"sand\", \"steel\"]", "[\"sand\", \"steal\"]"),
       {"case.toml:27:",
        "pair[1].materials[1] = \"steal\": unknown material; did you mean 'steel'?"}},
      {"pair with one material",
       with("[\"sand\", \"steel\"]", "[\"sand\"]"),
       {"pair[1].materials = [\"sand\"]: expected an array of 2 material names, got 1"}},
      {"duplicate pair",
       with("[\"sand\", \"steel\"]", "[\"sand\", \"sand\"]"),
       {"case.toml:27:1: pair[1].materials", "duplicate pair (already given by pair[0])"}},
      {"missing pair",
       with("[[pair]]\nmaterials = [\"sand\", \"steel\"]\n"
            "restitution = 0.5\nfriction = 0.4\nrolling_friction = 0.2\n",
            ""),
       {"case.toml: missing [[pair]] with materials = [\"sand\", \"steel\"]", "walls"}},
      {"restitution 0",
       with("restitution = 0.6", "restitution = 0.0"),
       {"case.toml:23:1: pair[0].restitution = 0: must be in (0, 1]"}},
      {"restitution above 1",
       with("restitution = 0.6", "restitution = 1.5"),
       {"must be in (0, 1]"}},
      {"negative friction",
       with("friction = 0.52", "friction = -0.1"),
       {"pair[0].friction = -0.1: must be >= 0"}},
      {"negative rolling friction",
       with("rolling_friction = 0.3", "rolling_friction = -0.3"),
       {"pair[0].rolling_friction = -0.3: must be >= 0"}},
      {"rolling friction needed by the rolling model",
       with("rolling_friction = 0.3\n", ""),
       {"case.toml:21:1: pair[0]: missing required key 'rolling_friction'", "contact.rolling"}},
      {"zero wall normal",
       with("normal = [0.0, 0.0, 2.0]", "normal = [0.0, 0.0, 0.0]"),
       {"case.toml:34:1: wall[0].normal = [0, 0, 0]: must not be the zero vector"}},
      {"unknown wall type",
       with("type = \"plane\"", "type = \"sphere\""),
       {"wall[0].type = \"sphere\": unknown value", "'plane', 'cylinder'"}},
      {"plane wall with a radius",
       with("material = \"steel\"\n[[wall]]", "material = \"steel\"\nradius = 1.0\n[[wall]]"),
       {"wall[0].radius = 1: not used by a plane wall"}},
      {"cylinder radius <= 0",
       with("radius = 0.08", "radius = 0.0"),
       {"case.toml:39:1: wall[1].radius = 0: must be > 0"}},
      {"cylinder z_min >= z_max",
       with("z_max = 0.15", "z_max = 0.15\nz_min = 0.15"),
       {"wall[1].z_max = 0.15: z_min must be < z_max"}},
      {"cylinder center needs 2 numbers",
       with("center = [0.0, 0.0]", "center = [0.0, 0.0, 0.0]"),
       {"wall[1].center", "expected an array of 2 numbers, got 3"}},
      {"wall of an unknown material",
       with("z_max = 0.15", "z_max = 0.15\nmaterial = \"x\"",
            with("radius = 0.08\nmaterial = \"steel\"", "radius = 0.08")),
       {"wall[1].material = \"x\": unknown material (defined materials: 'sand', 'steel')"}},
      {"negative particle radius",
       with("radius = [0.01]", "radius = [-0.01]"),
       {"case.toml:44:11: particles[0].radius[0] = -0.01: must be > 0"}},
      {"radius count mismatch",
       with("radius = [0.01]", "radius = [0.01, 0.02]"),
       {"particles[0].radius = [0.01, 0.02]: has 2 entries; expected 3 (one per particle) or 1"}},
      {"velocity count mismatch",
       with("velocity = [[0.0, 0.0, -0.2]]", "velocity = [[0.0, 0.0, -0.2], [0.0, 0.0, 0.0]]"),
       {"particles[0].velocity", "has 2 entries; expected 3"}},
      {"position of 2 numbers",
       with("[[0.0, 0.0, 0.05], [0.03,", "[[0.0, 0.05], [0.03,"),
       {"particles[0].position[0] = [0, 0.05]: expected an array of 3 numbers, got 2"}},
      {"unknown particle material",
       with("material = \"sand\"\nradius", "material = \"snad\"\nradius"),
       {"particles[0].material = \"snad\": unknown material; did you mean 'sand'?"}},
      {"particle outside the domain",
       with("[0.03, 0.0, 0.05]", "[0.03, 0.0, 0.5]"),
       {"case.toml:45:", "particles[0].position[1]",
        "particle 1 at (0.03, 0, 0.5) is outside the domain"}},
      {"particle overlaps the floor",
       with("[0.0, 0.03, 0.05]", "[0.0, 0.03, 0.005]"),
       {"particle 2 at (0, 0.03, 0.005) with radius 0.01 overlaps wall 0 (plane)"}},
      {"particle overlaps the cylinder",
       with("[0.03, 0.0, 0.05]", "[0.075, 0.0, 0.05]"),
       {"particle 1 at (0.075, 0, 0.05) with radius 0.01 overlaps wall 1 (cylinder)"}},
      {"missing particle file",
       missing_file,
       {"case.toml:44:1: particles[0].file = \"nope.txt\": file not found: " + kCasesDir +
        "/nope.txt"}},
      {"file together with positions",
       with("radius = [0.01]", "file = \"bed.txt\"\nradius = [0.01]"),
       {"particles[0].position", "not allowed together with 'file'"}},
      {"no positions",
       with("position = [[0.0, 0.0, 0.05], [0.03, 0.0, 0.05], [0.0, 0.03, 0.05]]\n", ""),
       {"particles[0]: missing required key 'position' (or give 'file')"}},
      {"track id that does not exist",
       with("track = [0, 2]", "track = [0, 3]"),
       {"case.toml:50:",
        "output.track[1] = 3: no particle with this id (the case has 3 particles"}},
      {"negative track id",
       with("track = [0, 2]", "track = [-1]"),
       {"output.track[0] = -1: must be >= 0"}},
      {"track_every < 1",
       with("track_every = 10", "track_every = 0"),
       {"output.track_every = 0: must be >= 1"}},
      {"negative snapshot_every",
       with("snapshot_every = 1e-4", "snapshot_every = -1e-4"),
       {"output.snapshot_every = -0.0001: must be >= 0"}},
      {"empty output dir",
       with("dir = \"out\"", "dir = \"\""),
       {"output.dir = \"\": must not be empty"}},
      {"no particles",
       with("[[particles]]\nmaterial = \"sand\"\n" + kInlineParticles + kInlineVelocity, "",
            with("track = [0, 2]", "track = []")),
       {"case.toml: at least one [[particles]] block is required"}},
  };
}

TEST(CaseFile, BadCasesNameFileLineAndKey) {
  const std::vector<BadCase> cases = bad_cases();
  ASSERT_GE(cases.size(), 30u);
  for (const BadCase& bad : cases) {
    const std::string message = error_of(bad.text, {}, kCasesDir);
    EXPECT_FALSE(message.empty()) << bad.what << ": loaded without error";
    for (const std::string& part : bad.expected)
      EXPECT_NE(message.find(part), std::string::npos)
          << bad.what << ":\n  message:  " << message << "\n  expected: " << part;
  }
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

TEST(CaseFile, MalformedParticleFileLineIsNamed) {
  const std::string text = with(kInlineParticles, "file = \"bad_bed.txt\"\n");
  const std::string message = error_of(text, {}, kCasesDir);
  EXPECT_NE(message.find("particles[0].file = \"bad_bed.txt\""), std::string::npos) << message;
  EXPECT_NE(message.find(kCasesDir + "/bad_bed.txt:4: expected 4 numbers 'x y z radius', got 3"),
            std::string::npos)
      << message;
}

TEST(CaseFile, MissingCaseFile) {
  try {
    load_case_file(kCasesDir + "/no_such_case.toml");
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_case.toml"), std::string::npos);
  }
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

TEST(CaseFile, BadOverrides) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"simulation.foo.bar=1", "--set simulation.foo.bar=1: 'simulation.foo' does not exist"},
      {"particles.5.velocity=[[0,0,1]]", "'particles.5' does not exist"},
      {"domain.min.7=1", "'domain.min.7' does not exist"},
      {"simulation.dt=abc", "--set simulation.dt=abc: malformed value 'abc'"},
      {"output.dir=x", "strings need quotes"},
      {"simulation.dt", "--set simulation.dt: expected key.path=value"},
      {"simulation..dt=1", "malformed key path"},
      {"simulation.dt=-1", "--set simulation.dt=-1: simulation.dt = -1: must be > 0"},
      {"simulation.dtt=1",
       "--set simulation.dtt=1: simulation.dtt: unknown key; did you mean 'dt'?"},
      {"particles.0.velocity=[[0,0]]", "particles[0].velocity[0] = [0, 0]: expected an array of 3"},
  };
  for (const auto& [assignment, expected] : cases) {
    const std::string message = error_of(kBase, {assignment});
    EXPECT_NE(message.find(expected), std::string::npos)
        << assignment << ":\n  message:  " << message << "\n  expected: " << expected;
  }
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

// The packing region of the crater analysis must lie inside the prepared bed: refused before the
// bed is prepared (no bed is poured here: the demo's cut is at 7 mm).
TEST(CaseFile, PackingRegionAboveTheCutIsRefusedBeforePreparation) {
  const std::string demo = std::string(ODEM_SOURCE_DIR) + "/cases/crater/demo.toml";
  std::string message;
  try {
    load_case_file(demo, {"analysis.bottom_height=0.007", "prepare.bed_file=\"no_such_bed.h5\""});
  } catch (const InputError& e) {
    message = e.what();
  }
  EXPECT_NE(message.find("analysis.bottom_height = 0.007: must be below the bed's surface, "
                         "prepare.cut_height = 0.007 m"),
            std::string::npos)
      << message;
  EXPECT_FALSE(fs::exists(std::string(ODEM_SOURCE_DIR) + "/cases/crater/no_such_bed.h5"));
}
}  // namespace
}  // namespace odem
