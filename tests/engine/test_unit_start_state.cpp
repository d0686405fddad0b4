// The start checks of host/engine/start_state.h: a start state that would make the first step
// non-finite, or that places particles inside each other, is an input error (exit code 2) with
// its own message naming the particles, before anything reaches the device.
// - find_start_overlaps (a hash grid, O(N)) finds exactly the overlapping pairs that the
//   all-pairs search finds, with the largest overlap and the count beyond the limit;
// - coincident particles (no contact direction: the normal d/|d| is 0/0) and particles
//   overlapping beyond simulation.max_start_overlap stop `odem run` with exit code 2 naming both
//   ids, and the key lets a deliberately squeezed packing start;
// - non-finite values, a radius that is not positive, a material that does not exist, a time step
//   or material constant out of range (Hertz stiffness sqrt(R*) E*, mass 4/3 pi r^3 rho): each
//   its own message from the engine's constructor.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "host/common/errors.h"
#include "host/engine/simulation.h"
#include "host/engine/start_state.h"
#include "odem_process.h"
#include "physics_helpers.h"

namespace {

namespace fs = std::filesystem;
using namespace odem;

// All pairs, the O(N^2) reference.
StartOverlaps all_pairs(const ParticleSpec& p, double limit) {
  StartOverlaps found;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double d = norm(p.position[j] - p.position[i]), contact = p.radius[i] + p.radius[j];
      if (d >= contact) continue;
      const double ratio = (contact - d) / std::min(p.radius[i], p.radius[j]);
      if (!found.largest || ratio > found.largest->ratio)
        found.largest = StartOverlap{static_cast<int64_t>(i), static_cast<int64_t>(j), d, ratio};
      found.beyond_limit += ratio > limit;
    }
  return found;
}

TEST(StartState, GridSearchFindsTheOverlapsTheAllPairsSearchFinds) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 5; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    ParticleSpec p;
    // 3000 polydisperse grains (r 0.2-1 mm) in a 30-mm box, negative coordinates included: the
    // dense cell numbering. From trial 3 on, every other grain 1 m away along x and y: a sparse
    // scene, the hash of occupied cells.
    for (int k = 0; k < 3000; ++k) {
      const double far = trial >= 3 && k % 2 ? 1.0 : 0.0;
      p.add(0, 0.2e-3 + 0.8e-3 * u(rng),
            {0.03 * u(rng) - 0.01 + far, 0.03 * u(rng) - 0.02 + far, 0.03 * u(rng)});
    }
    const StartOverlaps grid = find_start_overlaps(p, 0.05), reference = all_pairs(p, 0.05);
    ASSERT_TRUE(reference.largest.has_value());
    ASSERT_TRUE(grid.largest.has_value());
    EXPECT_EQ(grid.largest->a, reference.largest->a);
    EXPECT_EQ(grid.largest->b, reference.largest->b);
    EXPECT_EQ(grid.largest->ratio, reference.largest->ratio);
    EXPECT_EQ(grid.beyond_limit, reference.beyond_limit);
    EXPECT_GT(grid.beyond_limit, 10);
    EXPECT_FALSE(grid.coincident.has_value());
  }
}

TEST(StartState, CoincidentParticlesAreFoundByTheirLowestIds) {
  ParticleSpec p;
  for (int k = 0; k < 10; ++k) p.add(0, 1e-3, {3e-3 * k, 0, 0});
  p.add(0, 1e-3, {9e-3, 0, 0});  // id 10 on id 3
  p.add(0, 1e-3, {3e-3, 0, 0});  // id 11 on id 1
  const StartOverlaps o = find_start_overlaps(p, 0.05);
  ASSERT_TRUE(o.coincident.has_value());
  EXPECT_EQ(o.coincident->a, 1);
  EXPECT_EQ(o.coincident->b, 11);
  EXPECT_EQ(o.beyond_limit, 2);
}

// ---- through `odem run` ------------------------------------------------------------------------

const std::string kCase = std::string(ODEM_SOURCE_DIR) + "/cases/examples/two_spheres.toml";

test::OdemResult run_two_spheres(const std::string& positions, std::vector<std::string> extra = {}) {
  const std::string dir =
      (fs::temp_directory_path() / ("odem_start_" + std::to_string(getpid()))).string();
  std::vector<std::string> args{"run", kCase, "--out", dir, "--quiet", "--set",
                                "simulation.steps=10", "--set", "particles.0.position=" + positions};
  args.insert(args.end(), extra.begin(), extra.end());
  test::OdemResult r = test::run_odem(args, dir + ".log");
  fs::remove_all(dir);
  return r;
}

TEST(StartState, CoincidentParticlesStopTheRunWithExitCode2NamingBoth) {
  const test::OdemResult r = run_two_spheres("[[0.001, 0.0, 0.02], [0.001, 0.0, 0.02]]");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("particles 0 and 1 are both at (0.001, 0, 0.02) m"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("coincident"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("dt is too large"), std::string::npos) << r.output;
}

TEST(StartState, ParticlesInsideEachOtherStopTheRunUnlessTheKeyAllowsIt) {
  // Radii 5 mm, centres 6 mm apart: an overlap of 4 mm, 80 % of the radius.
  const std::string inside = "[[-0.003, 0.0, 0.02], [0.003, 0.0, 0.02]]";
  const test::OdemResult r = run_two_spheres(inside);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("particles 0 and 1 overlap by 80 % of the smaller radius"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("simulation.max_start_overlap = 0.05"), std::string::npos) << r.output;
  // A small overlap, as a settled bed has, starts: 1e-3 of the radius.
  EXPECT_EQ(run_two_spheres("[[-0.0049975, 0.0, 0.02], [0.0049975, 0.0, 0.02]]").code, 0);
  // The key lets a deliberately squeezed start go on (the run guard watches from there).
  const test::OdemResult allowed =
      run_two_spheres(inside, {"--set", "simulation.max_start_overlap=0.9", "--set",
                               "simulation.max_overlap=1e9", "--set", "simulation.max_energy_growth=0"});
  EXPECT_EQ(allowed.code, 0) << allowed.output;
}

TEST(StartState, AParticleInsideAWallNamesTheKey) {
  // Radius 5 mm, centre 4 mm above the floor: 20 % of the radius inside it.
  const test::OdemResult r = run_two_spheres("[[-0.0055, 0.0, 0.004], [0.0055, 0.0, 0.02]]");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("particle 0 at"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("simulation.max_start_overlap"), std::string::npos) << r.output;
}

// ---- states built in code ----------------------------------------------------------------------

SimulationConfig two_grains() {
  SimulationConfig c = test::empty_scene(1e-7, {-0.01, -0.01, -0.01}, {0.01, 0.01, 0.01});
  const int m = test::add_material(c, test::glass());
  test::set_contact(c, m, m, {0.9, 0.3, 0.0});
  c.particles.add(m, 1e-3, {-2e-3, 0, 0});
  c.particles.add(m, 1e-3, {2e-3, 0, 0});
  return c;
}

std::string start_error(const SimulationConfig& c) {
  try {
    Simulation sim(c);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(StartState, EveryStateThatMakesTheFirstStepNonFiniteHasItsOwnMessage) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(start_error(two_grains()), "");
  const std::vector<std::pair<std::string, SimulationConfig>> cases = [&] {
    std::vector<std::pair<std::string, SimulationConfig>> v;
    SimulationConfig c = two_grains();
    c.particles.position[1].y = nan;
    v.push_back({"particle 1: position (0.002, nan, 0)", c});
    c = two_grains();
    c.particles.velocity[0].z = inf;
    v.push_back({"particle 0: position (-0.002, 0, 0), velocity (0, 0, inf)", c});
    c = two_grains();
    c.particles.angular_velocity[1].x = -inf;
    v.push_back({"angular velocity (-inf, 0, 0): every value must be finite", c});
    c = two_grains();
    c.particles.radius[1] = 0.0;
    v.push_back({"particle 1: radius 0", c});
    c = two_grains();
    c.particles.radius[0] = inf;
    v.push_back({"particle 0: radius inf", c});
    c = two_grains();
    c.particles.material[1] = 3;
    v.push_back({"particle 1: material index 3 does not exist", c});
    c = two_grains();
    c.dt = 0.0;
    v.push_back({"simulation.dt = 0.000000: must be positive and finite", c});
    c = two_grains();
    c.materials[0].density = 0.0;
    v.push_back({"material 0 ('glass'): density 0.000000: must be positive and finite", c});
    c = two_grains();
    c.materials[0].youngs_modulus = -1.0;
    v.push_back({"material 0 ('glass'): Young's modulus -1.000000", c});
    c = two_grains();
    c.materials[0].poisson_ratio = 0.5;
    v.push_back({"material 0 ('glass'): Poisson's ratio 0.500000: must be in [0, 0.5)", c});
    c = two_grains();
    c.particles.position[1] = c.particles.position[0];
    v.push_back({"particles 0 and 1 are both at (-0.002, 0, 0) m", c});
    return v;
  }();
  for (const auto& [expected, config] : cases) {
    const std::string message = start_error(config);
    EXPECT_NE(message.find(expected), std::string::npos) << "expected: " << expected << "\ngot: " << message;
  }
}

}  // namespace
