// The case-file blocks of the generators ([[random_grains]], [[agglomerate]]) with [bond]
// (host/scene/case_particles.cpp); the generators themselves: tests/test_unit_generators.cpp.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "host/common/errors.h"
#include "host/scene/agglomerate.h"
#include "host/scene/case_file.h"
#include "host/scene/grain_generator.h"
#include "kernels/core/particle_flags.h"
#include "reference_bed.h"

namespace odem {
namespace {


// A bed of random grains and a projectile, with [[particles]] given after them in the file (their
// ids still come first). Line numbers matter to the messages.
const std::string kCase = R"([simulation]
dt = 1e-7
steps = 10
[domain]
min = [-0.05, -0.05, -0.01]
max = [0.05, 0.05, 0.2]
[[material]]
name = "sand"
youngs_modulus = 1e8
poisson_ratio = 0.3
density = 2600.0
[[material]]
name = "projectile"
youngs_modulus = 2e10
poisson_ratio = 0.3
density = 15523.0
[[material]]
name = "steel"
youngs_modulus = 2e11
poisson_ratio = 0.3
density = 7865.0
[[pair]]
materials = ["sand", "sand"]
restitution = 0.6
friction = 0.52
[[pair]]
materials = ["sand", "projectile"]
restitution = 0.6
friction = 0.5
[[pair]]
materials = ["projectile", "projectile"]
restitution = 0.56
friction = 0.57
[[pair]]
materials = ["sand", "steel"]
restitution = 0.6
friction = 0.5
[[pair]]
materials = ["projectile", "steel"]
restitution = 0.6
friction = 1.0
[[wall]]
type = "plane"
material = "steel"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
[[wall]]
type = "cylinder"
material = "steel"
center = [0.0, 0.0]
radius = 0.01
[[agglomerate]]
material = "projectile"
grains = 100
grain_radius = 0.5e-3
diameter = 0.006
center = [0.0, 0.0, 0.05]
velocity = [0.0, 0.0, -1.4]
spin_axis = [0.0, 0.0, 2.0]
spin_energy_ratio = 0.5
bond_gap = 0.02
seed = 7
[[random_grains]]
material = "sand"
count = 300
diameter_mean = 1.0e-3
diameter_std = 0.2e-3
diameter_min = 0.6e-3
diameter_max = 1.4e-3
region = "cylinder"
center = [0.0, 0.0]
radius = 0.0095
z_min = 0.0
z_max = 0.03
velocity = [0.0, 0.0, -0.5]
seed = 1
[[particles]]
material = "sand"
radius = 0.001
position = [[0.0, 0.0, 0.1]]
[bond]
youngs_modulus = 2e10
poisson_ratio = 0.3
radius_ratio = 0.1
damping = 0.05
tensile_strength = 1e32
shear_strength = 1e7
tension_only = false
)";

// kCase with `from` (which must occur exactly once) replaced by `to`.
std::string with(const std::string& from, const std::string& to, std::string text = kCase) {
  const std::size_t at = text.find(from);
  if (at == std::string::npos || text.find(from, at + 1) != std::string::npos)
    throw std::logic_error("test setup: '" + from + "' must occur exactly once");
  return text.replace(at, from.size(), to);
}

SimulationConfig load(const std::string& text, const std::vector<std::string>& overrides = {}) {
  return load_case_string(text, "", "case.toml", overrides);
}

std::string error_of(const std::string& text, const std::vector<std::string>& overrides = {}) {
  try {
    load(text, overrides);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(GeneratorCase, ReadsBlocksInIdOrder) {
  const SimulationConfig c = load(kCase);
  ASSERT_EQ(c.particles.size(), 1u + 300u + 100u);
  // [[particles]] first, then [[random_grains]], then [[agglomerate]].
  EXPECT_DOUBLE_EQ(c.particles.position[0].z, 0.1);
  EXPECT_EQ(c.particles.flags[0], kFlagNone);
  RandomGrainsSpec bed = reference_bed_spec();
  bed.count = 300;
  bed.z_max = 0.03;
  const GeneratedGrains g = generate_random_grains(bed);
  for (std::size_t k = 0; k < 300; ++k) {
    ASSERT_EQ(c.particles.position[1 + k].z, g.position[k].z);
    ASSERT_EQ(c.particles.radius[1 + k], g.radius[k]);
    ASSERT_EQ(c.particles.velocity[1 + k].z, -0.5);
    ASSERT_EQ(c.particles.material[1 + k], 0);
    ASSERT_EQ(c.particles.flags[1 + k], kFlagNone);
  }
  for (std::size_t k = 301; k < 401; ++k) {
    ASSERT_EQ(c.particles.material[k], 1);
    ASSERT_EQ(c.particles.flags[k], kFlagProjectile);
    ASSERT_EQ(c.particles.radius[k], 0.5e-3);
  }
  ASSERT_EQ(c.agglomerates.size(), 1u);
  const AgglomerateReport& report = c.agglomerates[0];
  EXPECT_EQ(report.first_id, 301);
  EXPECT_EQ(report.grains, 100);
  EXPECT_EQ(report.components, 1);
  EXPECT_EQ(static_cast<int64_t>(c.bonds.size()), report.bonds);
  for (const BondSpec& b : c.bonds) {
    ASSERT_GE(b.a, 301);
    ASSERT_LT(b.a, b.b);
    ASSERT_LT(b.b, 401);
  }
  EXPECT_NEAR(report.rotational_energy, 0.5 * report.translational_energy,
              1e-12 * report.translational_energy);
  EXPECT_GT(report.angular_velocity.z, 0.0);  // axis [0, 0, 2] normalised
  EXPECT_EQ(c.particles.angular_velocity[350].z, report.angular_velocity.z);
  const BondModelSpec& m = c.bond_model;
  EXPECT_DOUBLE_EQ(m.youngs_modulus, 2e10);
  EXPECT_DOUBLE_EQ(m.poisson_ratio, 0.3);
  EXPECT_DOUBLE_EQ(m.radius_ratio, 0.1);
  EXPECT_DOUBLE_EQ(m.damping, 0.05);
  EXPECT_DOUBLE_EQ(m.tensile_strength, 1e32);
  EXPECT_DOUBLE_EQ(m.shear_strength, 1e7);
  EXPECT_FALSE(m.tension_only);
  EXPECT_NE(describe_agglomerate(report).find("100 grains (ids 301 to 400)"), std::string::npos);
}

TEST(GeneratorCase, DefaultsAndOverrides) {
  std::string text = with("damping = 0.05\n", "");
  text = with("tension_only = false\n", "", text);
  text = with("spin_axis = [0.0, 0.0, 2.0]\nspin_energy_ratio = 0.5\nbond_gap = 0.02\nseed = 7\n",
              "", text);
  text = with("velocity = [0.0, 0.0, -0.5]\nseed = 1\n", "", text);
  const SimulationConfig c = load(text);
  EXPECT_DOUBLE_EQ(c.bond_model.damping, 0.0);
  EXPECT_TRUE(c.bond_model.tension_only);
  EXPECT_EQ(c.agglomerates[0].rotational_energy, 0.0);
  EXPECT_EQ(c.particles.velocity[1].z, 0.0);
  // seed defaults to 1
  const SimulationConfig seeded = load(text, {"random_grains.0.seed=1", "agglomerate.0.seed=1"});
  EXPECT_EQ(seeded.particles.position[5].x, c.particles.position[5].x);
  EXPECT_EQ(seeded.particles.position[350].x, c.particles.position[350].x);
  const SimulationConfig other = load(text, {"agglomerate.0.seed=3", "random_grains.0.count=200"});
  EXPECT_EQ(other.particles.size(), 1u + 200u + 100u);
  EXPECT_NE(other.particles.position[250].x, c.particles.position[350].x);

  // A box region, monodisperse, and no [[particles]] at all.
  std::string box = with(
      "diameter_std = 0.2e-3\ndiameter_min = 0.6e-3\ndiameter_max = 1.4e-3\n"
      "region = \"cylinder\"\ncenter = [0.0, 0.0]\nradius = 0.0095\nz_min = 0.0\nz_max = 0.03\n",
      "region = \"box\"\nmin = [-0.005, -0.005, 0.0]\nmax = [0.005, 0.005, 0.02]\n");
  box = with("[[particles]]\nmaterial = \"sand\"\nradius = 0.001\nposition = [[0.0, 0.0, 0.1]]\n",
             "", box);
  const SimulationConfig b = load(box);
  ASSERT_EQ(b.particles.size(), 400u);
  EXPECT_EQ(b.particles.radius[0], 0.5e-3);
  EXPECT_EQ(b.agglomerates[0].first_id, 300);
}

struct BadCase {
  std::string what, text;
  std::vector<std::string> expected;  // substrings of the message
};
// Long: a data table, one entry per bad value (what, text, expected message parts); splitting it
// would only scatter the cases.
std::vector<BadCase> bad_cases() {
  const std::string projectile_far = "center = [0.0, 0.0, 0.05]";
  return {
      {"random_grains count", with("count = 300", "count = 0"),
       {"case.toml:65:1: random_grains[0].count = 0: must be >= 1"}},
      {"random_grains count not an integer", with("count = 300", "count = 3.5"),
       {"random_grains[0].count: expected an integer"}},
      {"diameter_max below min", with("diameter_max = 1.4e-3", "diameter_max = 0.5e-3"),
       {"random_grains[0].diameter_max = 0.0005: must be >= diameter_min = 0.0006"}},
      {"diameter_mean outside", with("diameter_mean = 1.0e-3", "diameter_mean = 2e-3"),
       {"random_grains[0].diameter_mean = 0.002: must be in [diameter_min, diameter_max] = "
        "[0.0006, 0.0014]"}},
      {"negative std", with("diameter_std = 0.2e-3", "diameter_std = -1e-4"),
       {"random_grains[0].diameter_std = -0.0001: must be >= 0"}},
      {"std without min", with("diameter_min = 0.6e-3\n", ""),
       {"random_grains[0]: missing required key 'diameter_min' (diameter_std > 0)"}},
      {"unknown region", with("region = \"cylinder\"", "region = \"sphere\""),
       {"random_grains[0].region = \"sphere\": unknown value (expected one of: 'cylinder', "
        "'box')"}},
      {"box key in cylinder region", with("z_max = 0.03", "z_max = 0.03\nmax = [0.0, 0.0, 0.0]"),
       {"random_grains[0].max = [0, 0, 0]: not used by a cylinder region"}},
      {"cylinder key in box region",
       with("region = \"cylinder\"\ncenter = [0.0, 0.0]\nradius = 0.0095\nz_min = 0.0\n"
            "z_max = 0.03\n",
            "region = \"box\"\nmin = [-0.005, -0.005, 0.0]\nmax = [0.005, 0.005, 0.02]\n"
            "z_min = 0.0\n"),
       {"random_grains[0].z_min = 0: not used by a box region"}},
      {"box max below min",
       with("region = \"cylinder\"\ncenter = [0.0, 0.0]\nradius = 0.0095\nz_min = 0.0\n"
            "z_max = 0.03\n",
            "region = \"box\"\nmin = [-0.005, -0.005, 0.0]\nmax = [0.005, -0.005, 0.02]\n"),
       {"random_grains[0].max = [0.005, -0.005, 0.02]: must be greater than min"}},
      {"z_min above z_max", with("z_min = 0.0\n", "z_min = 0.05\n"),
       {"random_grains[0].z_max = 0.03: z_min must be < z_max"}},
      {"region too small", with("count = 300", "count = 100000"),
       {"random_grains[0].count = 100000: the region holds only", "z_max >= "}},
      {"grains outside the domain", with("z_min = 0.0\n", "z_min = -0.02\n"),
       {"random_grains[0].region = \"cylinder\": particle", "is outside the domain"}},
      {"grains in the cylinder wall", with("radius = 0.0095", "radius = 0.012"),
       {"random_grains[0].region = \"cylinder\": particle", "overlaps wall 1 (cylinder)"}},
      {"negative seed", with("seed = 1", "seed = -1"), {"random_grains[0].seed = -1: must be >= 0"}},
      {"random_grains unknown key", with("seed = 1", "sed = 1"),
       {"random_grains[0].sed: unknown key; did you mean 'seed'?"}},
      {"random_grains unknown material", with("material = \"sand\"\ncount", "material = \"snad\"\ncount"),
       {"random_grains[0].material = \"snad\": unknown material; did you mean 'sand'?"}},

      {"agglomerate unknown key", with("spin_axis = [0.0, 0.0, 2.0]", "spin_axes = [0.0, 0.0, 2.0]"),
       {"case.toml:59:1: agglomerate[0].spin_axes: unknown key; did you mean 'spin_axis'?"}},
      {"agglomerate grains", with("grains = 100", "grains = 0"),
       {"agglomerate[0].grains = 0: must be >= 1"}},
      {"agglomerate grain_radius", with("grain_radius = 0.5e-3", "grain_radius = 0.0"),
       {"agglomerate[0].grain_radius = 0: must be > 0"}},
      {"agglomerate diameter", with("diameter = 0.006", "diameter = 0.0008"),
       {"agglomerate[0].diameter = 0.0008: must be > 2 grain_radius = 0.001"}},
      {"agglomerate too dense", with("grains = 100", "grains = 180"),
       {"agglomerate[0].grains = 180: packing fraction", "is above 0.58"}},
      {"zero spin axis", with("spin_axis = [0.0, 0.0, 2.0]", "spin_axis = [0.0, 0.0, 0.0]"),
       {"agglomerate[0].spin_axis = [0, 0, 0]: must not be the zero vector"}},
      {"negative spin ratio", with("spin_energy_ratio = 0.5", "spin_energy_ratio = -0.5"),
       {"agglomerate[0].spin_energy_ratio = -0.5: must be >= 0"}},
      {"spin without velocity", with("velocity = [0.0, 0.0, -1.4]\n", ""),
       {"agglomerate[0].spin_energy_ratio = 0.5: needs a nonzero velocity"}},
      {"bond_gap zero", with("bond_gap = 0.02", "bond_gap = 0.0"),
       {"agglomerate[0].bond_gap = 0: must be in (0, 1)"}},
      {"agglomerate overlaps a particle", with(projectile_far, "center = [0.0, 0.0, 0.098]"),
       {"agglomerate[0].center = [0, 0, 0.098]: grain", "overlaps particle 0 at (0, 0, 0.1)"}},
      {"agglomerate overlaps the bed", with(projectile_far, "center = [0.0, 0.0, 0.005]"),
       {"agglomerate[0].center = [0, 0, 0.005]: grain", "overlaps particle"}},
      {"agglomerate in a wall", with(projectile_far, "center = [0.0, 0.008, 0.05]"),
       {"agglomerate[0].center = [0, 0.008, 0.05]: particle", "overlaps wall 1 (cylinder)"}},
      {"agglomerate outside the domain", with(projectile_far, "center = [0.0, 0.0, 0.199]"),
       {"agglomerate[0].center = [0, 0, 0.199]: particle", "is outside the domain"}},

      {"no [bond]",
       with("[bond]\nyoungs_modulus = 2e10\npoisson_ratio = 0.3\nradius_ratio = 0.1\n"
            "damping = 0.05\ntensile_strength = 1e32\nshear_strength = 1e7\n"
            "tension_only = false\n",
            ""),
       {"case.toml: missing required table [bond] (the [[agglomerate]] blocks make bonds)"}},
      {"misspelt [bond]", with("[bond]", "[bonds]"), {"bonds: unknown table; did you mean 'bond'?"}},
      {"bond youngs_modulus", with("youngs_modulus = 2e10\npoisson_ratio = 0.3\nradius_ratio",
                                   "youngs_modulus = 0\npoisson_ratio = 0.3\nradius_ratio"),
       {"case.toml:82:1: bond.youngs_modulus = 0: must be > 0"}},
      {"bond poisson_ratio", with("poisson_ratio = 0.3\nradius_ratio", "poisson_ratio = 0.5\nradius_ratio"),
       {"bond.poisson_ratio = 0.5: must be in [0, 0.5)"}},
      {"bond radius_ratio", with("radius_ratio = 0.1", "radius_ratio = 0.0"),
       {"bond.radius_ratio = 0: must be in (0, 1]"}},
      {"bond radius_ratio above 1", with("radius_ratio = 0.1", "radius_ratio = 1.5"),
       {"bond.radius_ratio = 1.5: must be in (0, 1]"}},
      {"bond damping", with("damping = 0.05", "damping = -1"), {"bond.damping = -1: must be >= 0"}},
      {"bond tensile_strength", with("tensile_strength = 1e32", "tensile_strength = 0"),
       {"bond.tensile_strength = 0: must be > 0"}},
      {"bond infinite strength", with("tensile_strength = 1e32", "tensile_strength = inf"),
       {"bond.tensile_strength = inf: must be finite"}},
      {"bond missing shear_strength", with("shear_strength = 1e7\n", ""),
       {"bond: missing required key 'shear_strength'"}},
      {"bond tension_only not a boolean", with("tension_only = false", "tension_only = 0"),
       {"bond.tension_only: expected a boolean"}},
      {"bond unknown key", with("damping = 0.05", "dampng = 0.05"),
       {"bond.dampng: unknown key; did you mean 'damping'?"}},
  };
}

TEST(GeneratorCase, BadValuesNameFileLineAndKey) {
  const std::vector<BadCase> cases = bad_cases();
  for (const BadCase& bad : cases) {
    const std::string message = error_of(bad.text);
    EXPECT_FALSE(message.empty()) << bad.what << ": loaded without error";
    for (const std::string& part : bad.expected)
      EXPECT_NE(message.find(part), std::string::npos)
          << bad.what << ":\n  message:  " << message << "\n  expected: " << part;
  }
}

TEST(GeneratorCase, BondWithoutAgglomerateIsAnError) {
  std::string text = kCase;
  const std::size_t from = text.find("[[agglomerate]]");
  const std::size_t to = text.find("[[random_grains]]");
  text.erase(from, to - from);
  const std::string message = error_of(text);
  EXPECT_NE(message.find("bond: no [[agglomerate]] block makes bonds for it"), std::string::npos)
      << message;
}

}  // namespace
}  // namespace odem
