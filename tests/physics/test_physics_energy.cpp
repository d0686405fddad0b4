// Energy conservation and time reversibility of an elastic, frictionless granular gas.
//
// Reference: with e = 1 (no dashpots), mu = 0 and mu_r = 0, the Hertz contact force is the
// gradient of the potential U = 8/15 E* sqrt(R*) d^(5/2) per contact (particle pairs and walls),
// so the total energy  sum 1/2 m v^2 + 1/2 I w^2 + sum U (+ sum m g z with gravity)  is a
// constant of the motion. Velocity Verlet is symplectic: its energy error stays bounded at
// O(dt^2) per contact instead of drifting (Hairer, Lubich & Wanner, Geometric Numerical
// Integration, ch. IX), apart from the kinks of the force law at contact onset (the potential is
// C^2 but not C^3 at d = 0), whose small errors add up like a random walk. It is also time
// reversible: stepping back from (x, -v) retraces the trajectory, up to round-off amplified by the
// chaos of the collisions (the CabanaMD / LAMMPS reversibility check).
//
// This file's values: 200 spheres, radii uniform in 1..2 mm, E = 1e8 Pa, nu = 0.3,
// rho = 2500 kg/m^3, in a closed box of six planes (30 mm side, wall material the same), random
// velocities |v| <= 0.5 m/s and spins |w| <= 100 rad/s. The shortest contact (two 1 mm spheres at
// 1 m/s) lasts ~1.1e-4 s; dt = 1e-6 s puts >= 100 steps in each. 1e5 steps = 0.1 s, ~15 collisions
// per sphere. Run on one host thread (budget: < 30 s on one core; the time is printed).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "physics_helpers.h"

namespace odem::test {
namespace {

constexpr double kBox = 0.03, kDt = 1e-6;

SimulationConfig elastic_gas(Vec3 gravity) {
  const Vec3 lo{0, 0, 0}, hi{kBox, kBox, kBox};
  const double margin = 0.005;
  SimulationConfig c = empty_scene(kDt, lo - Vec3{margin, margin, margin},
                                   hi + Vec3{margin, margin, margin}, gravity);
  const int mat = add_material(c, {"soft", 1.0e8, 0.3, 2500.0});
  set_contact(c, mat, mat, ContactLaw{1.0, 0.0, 0.0});
  add_box_walls(c, lo, hi, mat);
  add_random_gas(c.particles, mat, 200, 0.001, 0.002, lo, hi, 0.5, 100.0, 12345u);
  return c;
}

double total_energy(const Simulation& sim) {
  return sim.kinetic_energy().total_kinetic() + elastic_energy(sim.download(), sim.config()) +
         sim.gravitational_energy();
}

// Total energy sampled every 1000 steps over 1e5 steps; the largest relative deviation from the
// initial value must stay below 1e-4.
void check_energy_conservation(Vec3 gravity, const char* name) {
  const ScopedThreads one_thread(1);  // timed on one core, as specified
  Simulation sim(elastic_gas(gravity));
  const Stopwatch w;
  const double e0 = total_energy(sim);
  double worst = 0.0, elastic_max = 0.0;
  for (int k = 0; k < 100; ++k) {
    sim.advance(1000);
    const double e = total_energy(sim);
    worst = std::max(worst, std::fabs(e - e0) / e0);
    elastic_max = std::max(elastic_max, elastic_energy(sim.download(), sim.config()));
  }
  std::printf(
      "[ energy %-10s] 1e5 steps, %zu spheres: max |E - E0| / E0 = %.3e; largest sampled "
      "elastic energy %.3e J of E0 = %.3e J; %ld rebuilds; %.2f s wall\n",
      name, sim.config().particles.size(), worst, elastic_max, e0, sim.counters().rebuilds,
      w.seconds());
  EXPECT_LT(worst, 1e-4);
  EXPECT_GT(elastic_max, 0.0);  // contacts were sampled: the elastic term was exercised
}

TEST(Energy, ElasticFrictionlessGasConservesEnergy) {
  check_energy_conservation({0, 0, 0}, "no gravity");
}

TEST(Energy, ElasticFrictionlessGasConservesEnergyWithGravity) {
  check_energy_conservation({0, 0, -9.81}, "gravity");
}

// Time reversal: k steps forward, then a new run from the reached positions with all velocities
// and spins negated, k steps: the positions return to the initial ones within 1e-9 of the box
// size (round-off is 1e-16 relative per step; the collisions amplify it, see the printed value).
TEST(Energy, ElasticFrictionlessGasIsTimeReversible) {
  const ScopedThreads one_thread(1);
  const long k = 20000;
  const SimulationConfig forward = elastic_gas({0, 0, -9.81});
  Simulation a(forward);
  a.advance(k);
  const ParticleState mid = a.download();
  SimulationConfig backward = forward;
  for (std::size_t i = 0; i < mid.size(); ++i) {
    backward.particles.position[i] = mid.position[i];
    backward.particles.velocity[i] = -mid.velocity[i];
    backward.particles.angular_velocity[i] = -mid.angular_velocity[i];
  }
  Simulation b(backward);
  b.advance(k);
  const ParticleState end = b.download();
  const double dx = max_difference(end.position, forward.particles.position, kBox);
  const double moved = max_difference(mid.position, forward.particles.position, kBox);
  std::vector<Vec3> v0 = forward.particles.velocity;
  for (Vec3& v : v0) v = -v;
  const double dv = max_difference(end.velocity, v0, max_magnitude(v0));
  std::printf(
      "[ reversibility ] %ld steps each way, %ld contacts at the turn: max |x_back - x0| "
      "= %.3e box (moved up to %.3e box); max |v_back + v0| = %.3e max|v0|\n",
      k, a.contact_count() + a.wall_contact_count(), dx, moved, dv);
  EXPECT_LT(dx, 1e-9);
  EXPECT_LT(dv, 1e-8);
  EXPECT_GT(moved, 0.1);  // a real excursion, not a trivial one
}

}  // namespace
}  // namespace odem::test
