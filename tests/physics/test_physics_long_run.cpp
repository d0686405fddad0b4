// A long run: 10^6 steps of a few elastic grains bouncing in a closed box under gravity.
//
// Reference: with restitution e = 1 (no dashpot), no friction and no rolling resistance, the
// Hertz force is the gradient of U = 8/15 E* sqrt(R*) d^(5/2) per contact (grain pairs and walls),
// so E = sum 1/2 m v^2 + 1/2 I w^2 + sum m g z + sum U is conserved. Velocity Verlet is
// symplectic: it conserves a modified energy within O(dt^2) of E (Hairer, Lubich & Wanner,
// Geometric Numerical Integration, 2nd ed., ch. IX.8), so the error of E stays bounded over
// arbitrarily many steps instead of growing with time. The exception is the kink of the Hertz
// law at contact onset (U is not smooth at d = 0): each contact leaves a small error of its own,
// of either sign, and these add up like a random walk, not secularly. The test checks both:
//   - bounded: max |E(t) - E0| / E0 < (dt / t_c)^2 = 2e-4 over the 10^6 steps, the order of
//     Verlet's energy error within one contact of duration t_c (measured: 3.4e-5; a first-order
//     scheme errs by ~dt / t_c = 1.4e-2, a lost or doubled force by O(1));
//   - no secular growth: the mean error over the last tenth of the run is within 1e-4 E0 of that
//     over the first tenth (measured: 7e-6); a non-symplectic scheme (explicit Euler) gains
//     energy at every one of the hundreds of contacts and is off by orders of magnitude more.
//
// This file's values: 6 grains, radii 2..3 mm, E = 1e7 Pa, nu = 0.3, rho = 2500 kg/m^3 (walls of
// the same material), in a closed box of 20 x 20 x 30 mm, speeds up to 0.3 m/s, g = 9.81 m/s^2.
// The shortest contact (two 2 mm grains at the largest relative speed, ~2 m/s) lasts ~3.5e-4 s;
// dt = 5e-6 s puts 70 steps in it. 10^6 steps = 5 s: each grain hits the floor ~25 times and the
// walls and the other grains more often. One host thread; the wall time is printed.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "physics_helpers.h"

namespace odem::test {
namespace {

constexpr double kDt = 5e-6;
constexpr long kSteps = 1000000, kSampleEvery = 1000;

SimulationConfig bouncing_grains() {
  const Vec3 lo{0, 0, 0}, hi{0.02, 0.02, 0.03}, margin{0.005, 0.005, 0.005};
  SimulationConfig c = empty_scene(kDt, lo - margin, hi + margin, {0, 0, -9.81});
  const int mat = add_material(c, {"soft", 1.0e7, 0.3, 2500.0});
  set_contact(c, mat, mat, ContactLaw{1.0, 0.0, 0.0});
  add_box_walls(c, lo, hi, mat);
  add_random_gas(c.particles, mat, 6, 0.002, 0.003, lo, hi, 0.3, 50.0, 2024u);
  return c;
}

double total_energy(const Simulation& sim) {
  return sim.kinetic_energy().total_kinetic() + sim.gravitational_energy() +
         elastic_energy(sim.download(), sim.config());
}

TEST(LongRun, MillionStepsOfElasticGrainsKeepTheirEnergy) {
  const ScopedThreads one_thread(1);
  Simulation sim(bouncing_grains());
  const Stopwatch w;
  // Energies relative to the floor: E0 is then the energy the motion can exchange.
  const double e0 = total_energy(sim);
  std::vector<double> error;
  double elastic_max = 0.0;
  long contact_samples = 0;
  for (long step = 0; step < kSteps; step += kSampleEvery) {
    sim.advance(kSampleEvery);
    error.push_back((total_energy(sim) - e0) / e0);
    elastic_max = std::max(elastic_max, elastic_energy(sim.download(), sim.config()));
    contact_samples += sim.contact_count() + sim.wall_contact_count() > 0;
  }
  double worst = 0.0, first = 0.0, last = 0.0;
  const std::size_t tenth = error.size() / 10;
  for (std::size_t k = 0; k < error.size(); ++k) {
    worst = std::max(worst, std::fabs(error[k]));
    if (k < tenth) first += error[k] / tenth;
    if (k >= error.size() - tenth) last += error[k] / tenth;
  }
  std::printf(
      "[ long run ] %ld steps, %zu grains: max |E - E0| / E0 = %.3e; mean error first tenth "
      "%.3e, last tenth %.3e; %ld of %zu samples in contact; %ld rebuilds; %.1f s wall\n",
      sim.step(), sim.config().particles.size(), worst, first, last, contact_samples,
      error.size(), sim.counters().rebuilds, w.seconds());
  EXPECT_EQ(sim.step(), kSteps);
  EXPECT_LT(worst, 2e-4);
  EXPECT_LT(std::fabs(last - first), 1e-4);
  EXPECT_GT(elastic_max, 0.0);              // contacts were sampled: U was exercised
  EXPECT_GT(contact_samples, 20);
}

}  // namespace
}  // namespace odem::test
