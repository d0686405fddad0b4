// Capacity: nothing in the engine has a fixed number of neighbour pairs or contacts. The Verlet
// list (kernels/neighbor/neighbor_list.h) is counted, scanned and sized at every rebuild, the contact
// slots (partner shares, pair history, bond-of-slot) follow its size, and the history is carried
// into the new list (kernels/neighbor/neighbor_list.h); wall history is one entry per (wall, particle) and
// bonds are fixed at set-up. So a scene that compacts can only gain contacts, never drop them.
// Test: a dilute cloud of 1000 grains with no neighbour pair at all at the start collapses onto
// itself (uniform implosion) until it has ~2 contacts per grain; the contact count equals the
// O(N^2) count and the forces equal those of a fresh engine built from the same state (e = 1 and
// mu = 0: the force is the Hertz force of the overlaps alone, whatever the history), to round-off.
#include <gtest/gtest.h>

#include <random>

#include "physics_helpers.h"

namespace odem::test {
namespace {

TEST(Capacity, NeighbourListGrowsFromNothingAsACloudCollapses) {
  const int side = 10;
  const double r = 1e-3, spacing = 2.4e-3, rate = 40.0;  // v = -rate x (1/s)
  const double half = 0.5 * (side - 1) * spacing;
  SimulationConfig c = empty_scene(1e-5, {-0.03, -0.03, -0.03}, {0.03, 0.03, 0.03});
  const int soft = add_material(c, {"soft", 1e7, 0.3, 2500});
  set_contact(c, soft, soft, {1.0, 0.0, 0.0});
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int z = 0; z < side; ++z)
    for (int y = 0; y < side; ++y)
      for (int x = 0; x < side; ++x) {
        const Vec3 p{x * spacing - half + 0.05e-3 * u(rng), y * spacing - half + 0.05e-3 * u(rng),
                     z * spacing - half + 0.05e-3 * u(rng)};
        c.particles.add(soft, r * (0.95 + 0.05 * u(rng)), p, -rate * p);
      }
  Simulation sim(c);
  EXPECT_EQ(sim.counters().pairs, 0);  // the skin (0.2 r) reaches no neighbour: an empty list
  EXPECT_EQ(sim.contact_count(), 0);
  sim.advance(560);  // the densest moment of the collapse
  const ParticleState s = sim.download();
  const long contacts = sim.contact_count();
  std::printf("[ capacity ] %zu grains: 0 pairs at the start, %ld pairs and %ld contacts after "
              "%ld steps and %ld rebuilds\n",
              s.size(), sim.counters().pairs, contacts, sim.step(), sim.counters().rebuilds);
  EXPECT_GT(contacts, static_cast<long>(1.5 * s.size()));
  EXPECT_EQ(contacts, static_cast<long>(brute_force_pair_contacts(s).size()));

  SimulationConfig fresh_config = c;
  fresh_config.max_start_overlap = 0.5;  // a start in the middle of the collapse, overlaps ~7 %
  fresh_config.particles.position = s.position;
  fresh_config.particles.velocity = s.velocity;
  fresh_config.particles.angular_velocity = s.angular_velocity;
  const Simulation fresh(fresh_config);
  const ParticleState f = fresh.download();
  EXPECT_EQ(fresh.contact_count(), contacts);
  const double scale = max_magnitude(f.force);
  EXPECT_GT(scale, 0.0);
  EXPECT_LT(max_difference(s.force, f.force, scale), 1e-12);
}

}  // namespace
}  // namespace odem::test
