// Neighbour list, force assembly and contact history against brute force, and determinism.
//
// Scenes: dense polydisperse packings (radii 0.3..0.7 mm on a 1 mm lattice jittered by 0.015 mm,
// each sphere overlapping its already placed neighbours by up to 0.02 mm, then squeezed by 5 %:
// ~1 contact per sphere, overlaps up to 0.3 R*), in a box of six planes that the outer layer
// overlaps. References:
//   - contacts: an O(N^2) scan of all pairs and all (wall, particle) pairs;
//   - forces: the contact law of kernels/contact/contact_models.h (contact_law)
//     evaluated directly for every touching pair and wall on the host, with the conventions of
//     kernels/loops/pair_forces.h and kernels/loops/force_assembly.h, summed per particle;
//   - contact history: the same run with a forced re-sort before every step;
//   - determinism: the engine sums in a fixed order (cell sort by gid, reverse list sorted by
//     slot), so repeated runs and runs on 1 or 2 threads are bitwise identical.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "kernels/contact/contact_models.h"
#include "kernels/neighbor/neighbor_view.h"
#include "physics_helpers.h"

namespace odem::test {
namespace {

constexpr double kSpacing = 1.0e-3, kDt = 1e-6;

Material soft_grain() { return {"grain", 1.0e7, 0.3, 2500.0}; }

// A packing of n^3 spheres in a box of walls; contact law and rolling model as given; velocities
// uniform in a ball of radius v_max, spins in a ball of radius w_max, plus a shear profile
// v_x += shear_rate * (z - z_mid).
struct Packing {
  int n = 13;
  unsigned seed = 1;
  ContactLaw law{0.6, 0.5, 0.1};
  RollingModel rolling = RollingModel::epsd2;
  double v_max = 0.0, w_max = 0.0, shear_rate = 0.0;
  NormalModel normal = NormalModel::hertz;
  double characteristic_velocity = 0.0;                     // hooke
  double rolling_stiffness = 0.0, rolling_damping = 0.0;    // epsd3
};

constexpr double kSqueeze = 0.05;

SimulationConfig packing_scene(const Packing& p) {
  const double extent = (1.0 - kSqueeze) * (p.n - 1) * kSpacing;
  // The walls sit 0.62 mm outside the outer lattice planes: the larger outer spheres overlap them.
  const Vec3 lo{-0.62e-3, -0.62e-3, -0.62e-3};
  const Vec3 hi{extent + 0.62e-3, extent + 0.62e-3, extent + 0.62e-3};
  const Vec3 margin{2e-3, 2e-3, 2e-3};
  SimulationConfig c = empty_scene(kDt, lo - margin, hi + margin, {0, 0, 0}, p.rolling);
  const int mat = add_material(c, soft_grain());
  set_contact(c, mat, mat, p.law);
  c.normal = p.normal;
  c.characteristic_velocity = p.characteristic_velocity;
  c.rolling_stiffness = p.rolling_stiffness;
  c.pairs.back().rolling_viscous_damping = p.rolling_damping;
  add_box_walls(c, lo, hi, mat);
  add_dense_packing(c.particles, mat, p.n, p.n, p.n, kSpacing, {0, 0, 0}, 0.015e-3, 0.3e-3, 0.7e-3,
                    0.02e-3, kSqueeze, p.seed);
  // The packing starts squeezed by 5 %: overlaps up to ~20 % of the smaller radius.
  c.max_start_overlap = 0.3;
  std::mt19937_64 rng(p.seed + 1000);
  for (std::size_t i = 0; i < c.particles.size(); ++i) {
    c.particles.velocity[i] = random_in_ball(rng, p.v_max);
    c.particles.velocity[i].x += p.shear_rate * (c.particles.position[i].z - 0.5 * extent);
    c.particles.angular_velocity[i] = random_in_ball(rng, p.w_max);
  }
  return c;
}

// ---------------------------------------------------------------------------------------------
// Brute-force forces and torques: every touching pair and wall from `s` (positions), with the
// velocities v, w the force kernel saw, contact history zero before this evaluation (true at the
// first two evaluations of a run, and for any evaluation when mu = 0 and mu_r = 0), history step
// dt. `scale_f` / `scale_t` collect sum |f| and sum |t| of the contributions per particle, the
// natural size of round-off in a sum taken in another order.
struct BruteForce {
  std::vector<Vec3> force, torque;
  std::vector<double> scale_f, scale_t;
};

template <class Law>
BruteForce brute_force_forces(const ParticleState& s, const std::vector<Vec3>& v,
                              const std::vector<Vec3>& w, const SimulationConfig& c, SpringSteps dt) {
  const std::vector<PairParams> table = build_pair_table(c);
  const int nm = static_cast<int>(c.materials.size());
  const std::size_t n = s.size();
  BruteForce b;
  b.force.assign(n, {0, 0, 0});
  b.torque.assign(n, {0, 0, 0});
  b.scale_f.assign(n, 0.0);
  b.scale_t.assign(n, 0.0);
  auto mass = [&](int i) { return sphere_mass(s.radius[i], c.materials[s.material[i]].density); };
  for (const PairContact& pc : brute_force_pair_contacts(s)) {
    const int i = pc.i, j = pc.j;
    const double ri = s.radius[i], rj = s.radius[j];
    const double r_eff = ri * rj / (ri + rj);
    const double m_eff = 1.0 / (1.0 / mass(i) + 1.0 / mass(j));
    const double ci = ri - 0.5 * pc.overlap, cj = rj - 0.5 * pc.overlap;
    const Vec3 v_rel = v[i] - v[j] - cross(ci * w[i] + cj * w[j], pc.n);
    const PairParams& pp = table[s.material[i] * nm + s.material[j]];
    const double mr2_eff = 1.0 / (1.0 / (mass(i) * ri * ri) + 1.0 / (mass(j) * rj * rj));
    Vec3 shear{0, 0, 0}, roll{0, 0, 0};
    const ContactForce h = contact_law<Law>(pc.n, pc.overlap, v_rel, w[i] - w[j], r_eff, m_eff,
                                            mr2_eff, pp, dt, shear, roll);
    const Vec3 m_r = h.m_r;
    const Vec3 f = h.fn * pc.n + h.ft;
    const Vec3 nxft = cross(pc.n, h.ft);
    b.force[i] += f;
    b.force[j] -= f;
    b.torque[i] += m_r - ci * nxft;
    b.torque[j] += -cj * nxft - m_r;
    b.scale_f[i] += norm(f);
    b.scale_f[j] += norm(f);
    b.scale_t[i] += norm(m_r) + ci * norm(nxft);
    b.scale_t[j] += norm(m_r) + cj * norm(nxft);
  }
  for (const WallContact& wc : brute_force_wall_contacts(s, c.walls)) {
    const int i = wc.i;
    const double ri = s.radius[i];
    const double ci = ri - 0.5 * wc.overlap;
    const Vec3 v_rel = v[i] - ci * cross(w[i], wc.n);
    const PairParams& pp = table[s.material[i] * nm + c.walls[wc.wall].wall.material];
    Vec3 shear{0, 0, 0}, roll{0, 0, 0};
    // The rolling models see LIGGGHTS' contact-point spin c_i w_i / d_w at a wall (history_update
    // "liggghts"), w_i itself with "objective".
    const Vec3 spin = c.history_update == HistoryUpdate::liggghts
                          ? (1.0 / (ri - wc.overlap)) * (ci * w[i]) : w[i];
    const ContactForce h = contact_law<Law>(wc.n, wc.overlap, v_rel, spin, ri, mass(i),
                                            mass(i) * ri * ri, pp, dt, shear, roll);
    const Vec3 m_r = h.m_r;
    const Vec3 f = h.fn * wc.n + h.ft;
    b.force[i] += f;
    b.torque[i] += m_r - ci * cross(wc.n, h.ft);
    b.scale_f[i] += norm(f);
    b.scale_t[i] += norm(m_r) + ci * norm(cross(wc.n, h.ft));
  }
  for (std::size_t i = 0; i < n; ++i) b.force[i] += mass(static_cast<int>(i)) * c.gravity;
  return b;
}

BruteForce brute_force_forces(RollingModel model, const ParticleState& s,
                              const std::vector<Vec3>& v, const std::vector<Vec3>& w,
                              const SimulationConfig& c, SpringSteps dt) {
  return with_contact_law(c.normal, model, c.history_update, [&](auto law) {
    return brute_force_forces<decltype(law)>(s, v, w, c, dt);
  });
}

// Largest per-particle |engine - brute force| relative to the contribution scale (absolute
// differences are allowed where a particle has no contact: both must be exactly the gravity
// force then, i.e. scale 0 -> the difference must be 0).
double worst_relative(const std::vector<Vec3>& engine, const std::vector<Vec3>& reference,
                      const std::vector<double>& scale) {
  double worst = 0.0;
  for (std::size_t i = 0; i < engine.size(); ++i) {
    const double d = norm(engine[i] - reference[i]);
    worst = std::max(worst, scale[i] > 0.0 ? d / scale[i] : (d > 0.0 ? 1.0 : 0.0));
  }
  return worst;
}

// Velocities v + 0.5 dt F/m, spins w + 0.5 dt T/I, as the first half-kick computes them
// (kernels/loops/integrator.h), with masses as the engine computes them.
void half_kick(const ParticleState& s, const SimulationConfig& c, double sign, std::vector<Vec3>& v,
               std::vector<Vec3>& w) {
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double m = sphere_mass(s.radius[i], c.materials[s.material[i]].density);
    const double inv_m = 1.0 / m, inv_i = 1.0 / (0.4 * m * s.radius[i] * s.radius[i]);
    const double hm = 0.5 * c.dt * inv_m, hi = 0.5 * c.dt * inv_i;
    v[i] = v[i] + sign * hm * s.force[i];
    w[i] = w[i] + sign * hi * s.torque[i];
  }
}

void expect_contact_counts(const Simulation& sim, const ParticleState& s, const char* when) {
  const long pairs = static_cast<long>(brute_force_pair_contacts(s).size());
  const long walls = static_cast<long>(brute_force_wall_contacts(s, sim.config().walls).size());
  std::printf(
      "[ contacts %-22s] engine %ld pairs + %ld wall, brute force %ld + %ld (%zu spheres)\n", when,
      sim.contact_count(), sim.wall_contact_count(), pairs, walls, s.size());
  EXPECT_EQ(sim.contact_count(), pairs) << when;
  EXPECT_EQ(sim.wall_contact_count(), walls) << when;
}

// ---------------------------------------------------------------------------------------------

// contact_count() and wall_contact_count() equal the O(N^2) counts, for 1000, 2197 and 4096
// spheres, at the start and after a step.
// The entries of the far reverse list (kernels/neighbor/neighbor_view.h): a far slot's and a
// contact's told apart, each read back as what it names.
TEST(Neighbors, FarEntriesNameASlotOrAContact) {
  for (int32_t k : {0, 1, 7, 1 << 20, 2147483647}) {
    EXPECT_FALSE(far_entry_is_contact(far_entry_of_slot(k)));
    EXPECT_EQ(slot_of_far_entry(far_entry_of_slot(k)), k);
    EXPECT_TRUE(far_entry_is_contact(far_entry_of_contact(k)));
    EXPECT_EQ(contact_of_far_entry(far_entry_of_contact(k)), k);
  }
}

TEST(Neighbors, ContactCountsMatchBruteForce) {
  for (int n : {10, 13, 16}) {
    Packing p;
    p.n = n;
    p.seed = 7u + n;
    Simulation sim(packing_scene(p));
    const ParticleState s0 = sim.download();
    expect_contact_counts(sim, s0, "at rest");
    EXPECT_GT(sim.contact_count(), static_cast<long>(0.8 * s0.size()));  // ~1 contact/sphere
    EXPECT_GT(sim.wall_contact_count(), 0);
    sim.advance(1);
    expect_contact_counts(sim, sim.download(), "after one step");
  }
}

// Forces and torques at the start (t = 0, the constructor's evaluation: LIGGGHTS' set-up pass, no
// tangential spring increment, one step's rolling increment, SpringSteps) and after one step equal
// the brute-force sums to 1e-12 of the per-particle contribution scale: from rest with zero
// velocities (then only the normal elastic force at t = 0 and the first tangential spring
// increment dt v_t at step 1), and with random velocities (|v| <= 0.2 m/s) and spins
// (|w| <= 300 rad/s), so that dashpots, the tangential spring and the rolling torque all act,
// for each rolling model.
void check_one_step_forces(const Packing& p, const char* name) {
  const SimulationConfig c = packing_scene(p);
  Simulation sim(c);
  const ParticleState s0 = sim.download();
  const BruteForce b0 = brute_force_forces(p.rolling, s0, s0.velocity, s0.angular_velocity, c,
                                           SpringSteps(0.0, c.dt));
  const double f0 = worst_relative(s0.force, b0.force, b0.scale_f);
  const double t0 = worst_relative(s0.torque, b0.torque, b0.scale_t);
  sim.advance(1);
  const ParticleState s1 = sim.download();
  std::vector<Vec3> v = s0.velocity, w = s0.angular_velocity;
  half_kick(s0, c, +1.0, v, w);  // what the step-1 force kernel saw
  const BruteForce b1 = brute_force_forces(p.rolling, s1, v, w, c, c.dt);
  const double f1 = worst_relative(s1.force, b1.force, b1.scale_f);
  const double t1 = worst_relative(s1.torque, b1.torque, b1.scale_t);
  std::printf(
      "[ forces %-18s] worst relative difference: t=0 force %.2e torque %.2e; step 1 "
      "force %.2e torque %.2e; max |T| %.3e N m\n",
      name, f0, t0, f1, t1, max_magnitude(s1.torque));
  EXPECT_LT(f0, 1e-12) << name;
  EXPECT_LT(t0, 1e-12) << name;
  EXPECT_LT(f1, 1e-12) << name;
  EXPECT_LT(t1, 1e-12) << name;
  if (p.v_max > 0.0) {
    EXPECT_GT(max_magnitude(s1.torque), 0.0) << name;
  }
}

TEST(Neighbors, ForcesFromRestMatchBruteForce) {
  Packing p;
  check_one_step_forces(p, "from rest, epsd2");
}

TEST(Neighbors, ForcesWithMotionMatchBruteForceEveryRollingModel) {
  for (RollingModel m : {RollingModel::none, RollingModel::cdt, RollingModel::epsd2}) {
    Packing p;
    p.seed = 3;
    p.rolling = m;
    p.v_max = 0.2;
    p.w_max = 300.0;
    const char* name = m == RollingModel::none  ? "moving, none"
                       : m == RollingModel::cdt ? "moving, cdt"
                                                : "moving, epsd2";
    check_one_step_forces(p, name);
  }
}

// The same for the contact models added behind the interface (kernels/contact/contact_models.h):
// the kernels' hooke (V = 1 m/s) with epsd3 (k_rs = 2.25, eta_r = 0.3) and with cdt equal the
// brute-force contact_law.
TEST(Neighbors, ForcesWithMotionMatchBruteForceHooke) {
  for (RollingModel m : {RollingModel::cdt, RollingModel::epsd3}) {
    Packing p;
    p.seed = 3;
    p.normal = NormalModel::hooke;
    p.characteristic_velocity = 1.0;
    p.rolling = m;
    p.rolling_stiffness = 2.25;
    p.rolling_damping = m == RollingModel::epsd3 ? 0.3 : 0.0;
    p.v_max = 0.2;
    p.w_max = 300.0;
    check_one_step_forces(p, m == RollingModel::cdt ? "moving, hooke cdt" : "moving, hooke epsd3");
  }
}

// After 3000 steps of a frictionless (mu = 0, mu_r = 0: no history enters the forces), damped
// (e = 0.8) packing released with random velocities (|v| <= 1 m/s), with several neighbour
// rebuilds behind it: contact counts equal the brute-force counts and the forces equal the
// brute-force forces (velocities the kernel saw recovered as v - 0.5 dt F/m, exact to round-off).
TEST(Neighbors, ForcesAfterRebuildsMatchBruteForce) {
  Packing p;
  p.seed = 11;
  p.law = ContactLaw{0.8, 0.0, 0.0};
  p.rolling = RollingModel::none;
  p.v_max = 1.0;
  const SimulationConfig c = packing_scene(p);
  Simulation sim(c);
  const Stopwatch watch;
  for (int k = 0; k < 3; ++k) {
    sim.advance(1000);
    const ParticleState s = sim.download();
    expect_contact_counts(sim, s, "after rebuilds");
    std::vector<Vec3> v = s.velocity, w = s.angular_velocity;
    half_kick(s, c, -1.0, v, w);
    const BruteForce b = brute_force_forces(RollingModel::none, s, v, w, c, c.dt);
    const double f = worst_relative(s.force, b.force, b.scale_f);
    std::printf("[ forces after %ld steps] %ld rebuilds, worst relative force difference %.2e\n",
                sim.step(), sim.counters().rebuilds, f);
    EXPECT_LT(f, 1e-12);
  }
  EXPECT_GT(sim.counters().rebuilds, 5);
  std::printf("[ forces after rebuilds ] %.2f s wall\n", watch.seconds());
}

// A sheared frictional packing: mu = 0.5, e = 0.5, epsd2 rolling (mu_r = 0.1), shear profile
// v_x = 100/s (z - z_mid) (+-0.6 m/s at the top and bottom) on random velocities |v| <= 0.1 m/s.
Packing sheared_packing() {
  Packing p;
  p.seed = 5;
  p.law = ContactLaw{0.5, 0.5, 0.1};
  p.rolling = RollingModel::epsd2;
  p.v_max = 0.1;
  p.shear_rate = 100.0;
  return p;
}

// Contact history survives a re-sort: the sheared packing run 1000 steps with request_rebuild()
// before every step (cell sort, permutation of the particles, new lists of pairs and walls, history
// carried over, at every step) follows the same trajectory as the plain run (rebuilds only when
// the skin requires), to 1e-10 relative (positions relative to the largest radius, velocities and
// spins to their largest values). The two runs sum forces in different orders after a re-sort, so
// they agree to round-off, not bitwise, and the collisions amplify round-off: measured, the
// difference grows ~3x per 250 steps (1e-14 at 250 steps, ~1e-11 at 1000, ~2e-10 at 2000), hence
// 1000 steps rather than 2000. A history lost or mismatched at a re-sort restarts tangential and
// rolling springs from zero: differences of order 1e-3..1 within a few steps.
TEST(Neighbors, ContactHistorySurvivesResort) {
  const SimulationConfig c = packing_scene(sheared_packing());
  const long steps = 1000;
  const Stopwatch watch;
  Simulation plain(c);
  plain.advance(steps);
  Simulation resorted(c);
  for (long k = 0; k < steps; ++k) {
    resorted.request_rebuild();
    resorted.advance(1);
  }
  const ParticleState a = plain.download(), b = resorted.download();
  const double dx = max_difference(a.position, b.position, 0.7e-3);
  const double dv = max_difference(a.velocity, b.velocity, max_magnitude(a.velocity));
  const double dw =
      max_difference(a.angular_velocity, b.angular_velocity, max_magnitude(a.angular_velocity));
  std::printf(
      "[ history ] %ld steps: %ld rebuilds plain, %ld re-sorted; %ld pair + %ld wall "
      "contacts; relative differences x %.2e v %.2e w %.2e; %.2f s wall\n",
      steps, plain.counters().rebuilds, resorted.counters().rebuilds, plain.contact_count(),
      plain.wall_contact_count(), dx, dv, dw, watch.seconds());
  EXPECT_EQ(resorted.counters().rebuilds, steps + 1);
  EXPECT_LT(plain.counters().rebuilds, steps / 10);
  EXPECT_GT(plain.contact_count(), 500);
  EXPECT_GT(plain.wall_contact_count(), 50);
  EXPECT_LT(dx, 1e-10);
  EXPECT_LT(dv, 1e-10);
  EXPECT_LT(dw, 1e-10);
}

// Determinism: the same configuration run twice in one process gives bitwise identical states,
// and so does a run on 1 thread against one on 2 threads (fixed summation order everywhere).
// On 1 thread the CPU pair kernel sums every particle's near partner shares itself; on 2, the
// particles at the start of the second part, reached from the first, go through the reverse
// list instead (kernels/neighbor/neighbor_list.h, direct_sum): both ways must give the same bits (a sum
// in another order differs within the 1000 steps). The device builds take the reverse list
// for every particle; tests/compare_builds.sh checks that they agree with the CPU build.
TEST(Neighbors, RunsAreBitwiseDeterministicAcrossRepeatsAndThreadCounts) {
  const SimulationConfig c = packing_scene(sheared_packing());
  const long steps = 1000;
  auto run = [&](int threads) {
    const ScopedThreads team(threads);
    Simulation sim(c);
    sim.advance(steps);
    return std::make_pair(sim.download(), sim.counters());
  };
  const auto first = run(2);
  const auto second = run(2);
  const auto single = run(1);
  const long n = static_cast<long>(c.particles.size());
  std::printf("[ determinism ] %ld steps, %ld rebuilds each; direct partner sums: %ld of %ld "
              "on 2 threads, %ld on 1\n",
              steps, first.second.rebuilds, first.second.direct_sums, n,
              single.second.direct_sums);
  EXPECT_GT(first.second.rebuilds, 1);
  EXPECT_TRUE(bitwise_equal(first.first, second.first)) << "repeat run differs";
  EXPECT_TRUE(bitwise_equal(first.first, single.first)) << "1 thread differs from 2";
  EXPECT_EQ(first.second.rebuilds, single.second.rebuilds);
#if !defined(ODEM_OFFLOAD_DEVICE)
  EXPECT_GT(first.second.direct_sums, n / 2);  // both ways taken on 2 threads
  EXPECT_LT(first.second.direct_sums, n);
  EXPECT_EQ(single.second.direct_sums, n);
#else
  EXPECT_EQ(first.second.direct_sums, 0);
#endif
}

// The contact pool (kernels/neighbor/neighbor_list.h) only decides where the contacts that start between
// two builds are stored: a pool of the minimum size, which has to grow during the run, and one
// of every far slot, which never does, give bitwise identical runs. A contact lost or misplaced
// when the pool grows (history, flag or partner share) changes the states within a few steps.
TEST(Neighbors, ContactPoolSizeChangesNoResult) {
  SimulationConfig c = packing_scene(sheared_packing());
  const long steps = 1000;
  auto run = [&](double pool) {
    c.contact_pool = pool;
    Simulation sim(c);
    sim.advance(steps);
    return std::make_pair(sim.download(), sim.counters());
  };
  const auto small = run(0.0);
  const auto large = run(1e9);
  std::printf("[ pool ] %ld steps, %ld rebuilds; the minimum pool grew %ld times\n", steps,
              small.second.rebuilds, small.second.pool_growths);
  EXPECT_GT(small.second.pool_growths, 0);
  EXPECT_EQ(large.second.pool_growths, 0);
  EXPECT_EQ(small.second.rebuilds, large.second.rebuilds);
  EXPECT_TRUE(bitwise_equal(small.first, large.first));
}

}  // namespace
}  // namespace odem::test
