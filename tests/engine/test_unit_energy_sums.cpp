// The energies are exact sums of their terms (host/engine/term_sums.h, kernels/core/exact_sum.h):
// the same bits whatever the thread count and the particles' storage order. Reference: the
// order independence of exact summation (Neal, "Fast exact summation using small and large
// superaccumulators", arXiv:1505.05571, 2015); the engine's states are themselves bitwise
// independent of the thread count (docs/ARCHITECTURE.md, "How a step flows").
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <numeric>
#include <random>
#include <vector>

#include "host/engine/simulation.h"
#include "tests/physics_helpers.h"

namespace odem {
namespace {

using namespace odem::test;

uint64_t bits_of(double x) {
  uint64_t b;
  std::memcpy(&b, &x, sizeof b);
  return b;
}

// 150 grains of sand on a squeezed lattice in a box of steel walls, under gravity, moving and
// spinning (EPSD2 rolling springs), with bonds between the first touching pairs: every kind of
// term (kinetic, rotational, gravitational, pair and wall contacts, bonds).
SimulationConfig scene() {
  SimulationConfig c = empty_scene(1e-7, {-2e-3, -2e-3, -2e-3}, {8e-3, 8e-3, 1.2e-2},
                                   {0, 0, -9.81}, RollingModel::epsd2);
  const int sand = add_material(c, {"sand", 1e8, 0.3, 2600});
  const int steel = add_material(c, {"steel", 2e11, 0.3, 7865});
  set_contact(c, sand, sand, {0.6, 0.5, 0.3});
  set_contact(c, sand, steel, {0.6, 0.5, 0.05});
  c.max_start_overlap = 0.2;
  add_dense_packing(c.particles, sand, 5, 5, 6, 1e-3, {0, 0, 0.5e-3}, 2e-5, 0.45e-3, 0.55e-3,
                    5e-6, 0.03, 3);
  std::mt19937_64 rng(4);
  for (std::size_t k = 0; k < c.particles.size(); ++k) {
    c.particles.velocity[k] = random_in_ball(rng, 1e-2);
    c.particles.angular_velocity[k] = random_in_ball(rng, 20.0);
  }
  const double floor = 0.5e-3 - 0.53e-3;  // touched by the lowest grains
  add_plane(c, {0, 0, floor}, {0, 0, 1}, steel);
  c.bond_model = {1e8, 0.3, 0.5, 0.0, 1e32, 1e32, true};
  for (std::size_t i = 0; i < c.particles.size() && c.bonds.size() < 20; ++i)
    for (std::size_t j = i + 1; j < c.particles.size() && c.bonds.size() < 20; ++j)
      if (norm(c.particles.position[i] - c.particles.position[j]) <
          c.particles.radius[i] + c.particles.radius[j])
        c.bonds.push_back({static_cast<int64_t>(i), static_cast<int64_t>(j)});
  return c;
}

// The same scene with its particles listed in another order (so other global ids and another
// storage order), the bonds renamed with them.
SimulationConfig reordered(const SimulationConfig& c, unsigned seed) {
  const std::size_t n = c.particles.size();
  std::vector<std::size_t> order(n);  // new id k is old particle order[k]
  std::iota(order.begin(), order.end(), 0);
  std::mt19937_64 rng(seed);
  std::shuffle(order.begin(), order.end(), rng);
  SimulationConfig r = c;
  r.particles = ParticleSpec{};
  std::vector<int64_t> new_id(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t o = order[k];
    new_id[o] = static_cast<int64_t>(k);
    r.particles.add(c.particles.material[o], c.particles.radius[o], c.particles.position[o],
                    c.particles.velocity[o], c.particles.angular_velocity[o],
                    c.particles.flags[o]);
  }
  for (BondSpec& b : r.bonds) b = {new_id[b.a], new_id[b.b]};
  return r;
}

struct Energies {
  uint64_t translational, rotational, gravitational, total;
};

Energies energies_of(Simulation& sim) {
  const EnergyReport k = sim.kinetic_energy();
  return {bits_of(k.translational), bits_of(k.rotational), bits_of(sim.gravitational_energy()),
          bits_of(sim.total_energy())};
}

void expect_same_bits(const Energies& a, const Energies& b) {
  EXPECT_EQ(a.translational, b.translational);
  EXPECT_EQ(a.rotational, b.rotational);
  EXPECT_EQ(a.gravitational, b.gravitational);
  EXPECT_EQ(a.total, b.total);
}

// The start state listed in three orders: the same energies, bit for bit (at the start every
// contact's springs are at rest, so each term is the same whichever particle owns the pair).
TEST(EnergySums, StorageOrderDoesNotChangeTheBits) {
  const ScopedThreads one_thread(1);
  const SimulationConfig c = scene();
  Simulation reference(c);
  ASSERT_GT(reference.contact_count(), 100);
  ASSERT_GT(reference.wall_contact_count(), 0);
  ASSERT_EQ(reference.bond_count(), 20);
  const Energies e = energies_of(reference);
  for (unsigned seed : {1u, 2u}) {
    Simulation other(reordered(c, seed));
    EXPECT_EQ(other.contact_count(), reference.contact_count());
    expect_same_bits(energies_of(other), e);
  }
}

// 100 steps on 1 and on 2 threads: the same state (the engine's premise) and the same energies,
// bit for bit (a reduction over threads would add its partial sums in another order).
TEST(EnergySums, ThreadCountDoesNotChangeTheBits) {
  const SimulationConfig c = scene();
  auto run = [&](int threads) {
    const ScopedThreads team(threads);
    Simulation sim(c);
    sim.advance(100);
    return std::make_pair(sim.download(), energies_of(sim));
  };
  const auto one = run(1), two = run(2);
  ASSERT_TRUE(bitwise_equal(one.first, two.first));
  expect_same_bits(one.second, two.second);
}

}  // namespace
}  // namespace odem
