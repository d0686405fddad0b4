// Limits of the case reader found by fuzzing it (tests/fuzz/fuzz_case_file.cpp): values that are
// in range one by one but that the engine or a generator cannot take, each refused with a message
// naming the key (InputError, exit code 2) instead of undefined behaviour or a hang:
//   - a step count beyond 2^53 (end_time / dt = inf was cast to long);
//   - a [[random_grains]] region too wide or too high for its lattice (the generator lays out
//     whole layers: a 1e300 m radius was cast to long, a 0.2 m box of 1 nm grains never ended);
//   - a [[random_grains]] diameter_std far wider than its truncation (rejection sampling never
//     ended);
//   - an [[agglomerate]] so sparse that its grains hardly touch (100 grains of 1 mm in 1 m took
//     minutes in the rattler pass) and a case of more particles than the kernels' int index.
#include <gtest/gtest.h>

#include <string>

#include "host/scene/case_file.h"
#include "host/common/errors.h"

namespace {

using namespace odem;

const std::string kBase = R"(
[simulation]
dt = 1e-6
steps = 10
[domain]
min = [-0.1, -0.1, 0.0]
max = [0.1, 0.1, 0.2]
[[material]]
name = "glass"
youngs_modulus = 6.3e10
poisson_ratio = 0.24
density = 2500.0
[[pair]]
materials = ["glass", "glass"]
restitution = 0.9
friction = 0.3
)";

const std::string kGrains = R"(
[[random_grains]]
material = "glass"
count = 10
diameter_mean = 1e-3
region = "box"
min = [-0.01, -0.01, 0.0]
max = [0.01, 0.01, 0.01]
)";

const std::string kAgglomerate = R"(
[[agglomerate]]
material = "glass"
grains = 20
grain_radius = 1e-3
diameter = 0.008
center = [0.0, 0.0, 0.1]
[bond]
youngs_modulus = 2e10
poisson_ratio = 0.3
radius_ratio = 0.1
tensile_strength = 1e7
shear_strength = 1e7
)";

std::string error_of(const std::string& text, const std::vector<std::string>& overrides) {
  try {
    load_case_string(text, "", "case.toml", overrides);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

void expect_error(const std::string& text, const std::vector<std::string>& overrides,
                  const std::string& part) {
  const std::string e = error_of(text, overrides);
  EXPECT_NE(e.find(part), std::string::npos) << "expected '" << part << "' in '" << e << "'";
}

TEST(CaseLimits, TheBaseCasesLoad) {
  EXPECT_EQ(error_of(kBase + kGrains, {}), "");
  EXPECT_EQ(error_of(kBase + kAgglomerate, {}), "");
  EXPECT_EQ(error_of(kBase + kGrains, {"simulation.steps=9007199254740992"}), "");  // 2^53
}

TEST(CaseLimits, StepCountAtMost2To53) {
  expect_error(kBase + kGrains, {"simulation.steps=9007199254740993"},
               "simulation.steps = 9007199254740993: must be at most 2^53");
  expect_error(kBase + kGrains, {"simulation.dt=1e-300", "simulation.end_time=1e300"},
               "simulation.end_time = 1e300: is inf steps of dt = 1e-300; at most 2^53");
}

TEST(CaseLimits, RandomGrainsRegionWithinTheLattice) {
  expect_error(kBase + kGrains, {"random_grains.0.diameter_mean=1e-9"},
               "random_grains[0].region = \"box\": the region is 19047619 lattice sites (1.05 "
               "diameter_max) wide; at most 2000");
  expect_error(kBase + kGrains, {"random_grains.0.min=[-0.01, -0.01, -1e308]",
                                 "random_grains.0.max=[0.01, 0.01, 1e308]"},
               "the region is inf lattice layers (1.05 diameter_max) high; at most 1000000000");
  const std::string cylinder = kBase + R"(
[[random_grains]]
material = "glass"
count = 10
diameter_mean = 1e-6
region = "cylinder"
center = [0.0, 0.0]
radius = 1e300
z_min = 0.0
z_max = 0.1
)";
  expect_error(cylinder, {},
               "random_grains[0].region = \"cylinder\": the region is 1.9047619047619");
}

// The truncated Gaussian is drawn by rejection: a std of 2e22 m in [0.6, 1.4] mm never ended.
TEST(CaseLimits, DiameterStdAtMostTenTimesTheTruncation) {
  const std::vector<std::string> truncated = {"random_grains.0.diameter_min=0.6e-3",
                                              "random_grains.0.diameter_max=1.4e-3"};
  std::vector<std::string> wide = truncated, degenerate = {"random_grains.0.diameter_std=1e-4"};
  wide.push_back("random_grains.0.diameter_std=2e22");
  EXPECT_EQ(error_of(kBase + kGrains, {truncated[0], truncated[1],
                                       "random_grains.0.diameter_std=5e-3"}), "");
  expect_error(kBase + kGrains, wide,
               "random_grains[0].diameter_std = 2e22: must be at most 10 (diameter_max - "
               "diameter_min) = 0.008");
  expect_error(kBase + kGrains + "diameter_min = 1e-3\ndiameter_max = 1e-3\n", degenerate,
               "random_grains[0].diameter_std = 0.0001: must be at most 10 (diameter_max - "
               "diameter_min) = 0");
}

TEST(CaseLimits, AgglomeratePackingFractionAtLeastOneTenth) {
  expect_error(kBase + kAgglomerate, {"agglomerate.0.diameter=1.0"},
               "agglomerate[0].grains = 20: packing fraction grains * grain_radius^3 / "
               "(diameter/2)^3 = 1.6e-7 is below 0.1");
  expect_error(kBase + kAgglomerate, {"agglomerate.0.diameter=1e300"}, "is below 0.1");
}

TEST(CaseLimits, ParticleCountWithinTheKernelsIndex) {
  expect_error(kBase + kGrains, {"random_grains.0.count=2147483648"},
               "random_grains[0].count = 2147483648: more than 2147483647 particles in all");
  expect_error(kBase + kAgglomerate, {"agglomerate.0.grains=9223372036854775807"},
               "agglomerate[0].grains = 9223372036854775807: more than 2147483647 particles");
}

}  // namespace
