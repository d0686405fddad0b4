// Run guards (host/simulation.cpp): a contact overlapping beyond simulation.max_overlap of the
// smaller radius stops the run with a RunError naming the step and both particles (or the wall),
// instead of carrying on with garbage; a sound collision is untouched.
#include <gtest/gtest.h>

#include <string>

#include "host/errors.h"
#include "host/simulation.h"
#include "physics_helpers.h"

namespace {

using namespace odem;
using namespace odem::test;

// Two sand grains (E = 1e8 Pa, r = 0.5 mm) approaching head-on, each at `speed`.
SimulationConfig head_on(double speed, double dt) {
  const double r = 0.5e-3;
  SimulationConfig c = empty_scene(dt, {-0.01, -0.01, -0.01}, {0.01, 0.01, 0.01});
  const int sand = add_material(c, {"sand", 1e8, 0.3, 2600});
  set_contact(c, sand, sand, {0.6, 0.5, 0.0});
  c.particles.add(sand, r, {-r - 1e-5, 0, 0}, {speed, 0, 0});
  c.particles.add(sand, r, {r + 1e-5, 0, 0}, {-speed, 0, 0});
  c.guard_every = 1;
  return c;
}

std::string run_until_error(const SimulationConfig& c, long steps) {
  Simulation sim(c);
  try {
    sim.advance(steps);
  } catch (const RunError& e) {
    return e.what();
  }
  return "";
}

TEST(Guards, ExcessiveOverlapStopsTheRunNamingBothParticles) {
  // 50 m/s each: Hertz's maximum overlap (15 m* v^2 / (16 E* sqrt(R*)))^(2/5) is 1.1 r, far
  // beyond the 0.5 r limit (and dt = 2e-6 s takes 0.4 r per step); the guard stops the run.
  const std::string message = run_until_error(head_on(50.0, 2e-6), 50);
  EXPECT_NE(message.find("particle 0 and particle 1"), std::string::npos) << message;
  EXPECT_NE(message.find("max_overlap"), std::string::npos) << message;
}

TEST(Guards, ASoundCollisionPassesTheGuard) {
  // 0.2 m/s with dt = 1e-7 s: Hertz's maximum overlap is ~1 % of the radius.
  SimulationConfig c = head_on(0.2, 1e-7);
  EXPECT_EQ(run_until_error(c, 4000), "");
}

TEST(Guards, ExcessiveWallOverlapNamesTheWall) {
  const double r = 0.5e-3;
  SimulationConfig c = empty_scene(2e-6, {-0.01, -0.01, -0.01}, {0.01, 0.01, 0.01});
  const int sand = add_material(c, {"sand", 1e8, 0.3, 2600});
  set_contact(c, sand, sand, {0.6, 0.5, 0.0});
  add_plane(c, {0, 0, 0}, {0, 0, 1}, sand);
  c.particles.add(sand, r, {0, 0, r + 1e-5}, {0, 0, -40.0});
  c.guard_every = 1;
  const std::string message = run_until_error(c, 50);
  EXPECT_NE(message.find("particle 0 and plane 0"), std::string::npos) << message;
}

}  // namespace
