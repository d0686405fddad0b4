// Physics tests of the parallel-bond model (kernels/loops/bonds.h).
//
// References: Potyondy & Cundall (2004) for the bond stiffnesses K_n = E A/L0, K_t = G A/L0,
// K_tor = G J/L0, K_ben = E I/L0; Guo et al. (2013) for the damping -2 beta sqrt(m* K) (so the
// damping ratio of each mode is beta); Euler-Bernoulli beam theory for the cantilever
// (tip deflection under point loads P_k at distance x_k from the clamp:
// sum P_k x_k^2 (3L - x_k) / (6 E I), Timoshenko & Gere, Mechanics of Materials).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "host/engine/simulation.h"
#include "host/engine/timestep_check.h"
#include "kernels/core/particles.h"
#include "physics_helpers.h"

namespace {

using namespace odem;
using namespace odem::test;

constexpr double kRadius = 0.5e-3;       // the paper's projectile grains (d = 1 mm)
constexpr double kDensity = 15523.0;     // kg/m^3 (paper, Table I)
constexpr double kBondE = 2e10;          // Pa (paper, Table I)
constexpr double kBondPoisson = 0.3;
constexpr double kNeverBreaks = 1e32;

Material projectile_grain() { return {"projectile", 2e10, 0.3, kDensity}; }

double grain_mass() { return 4.0 / 3.0 * M_PI * std::pow(kRadius, 3) * kDensity; }
double grain_inertia() { return 0.4 * grain_mass() * kRadius * kRadius; }

BondModelSpec bond_model(double radius_ratio, double damping, double strength) {
  return {kBondE, kBondPoisson, radius_ratio, damping, strength, strength, true};
}

// Stiffnesses of a bond of radius ratio lambda between two grains of kRadius at rest length L0.
struct BondStiffness {
  double k_n, k_t, k_tor, k_ben, area, inertia;
};
BondStiffness stiffness(double radius_ratio, double length0) {
  const double rb = radius_ratio * kRadius;
  const double area = M_PI * rb * rb, polar = 0.5 * M_PI * std::pow(rb, 4);
  const double g = kBondE / (2.0 * (1.0 + kBondPoisson));
  return {kBondE * area / length0, g * area / length0, g * polar / length0,
          kBondE * 0.5 * polar / length0, area, 0.5 * polar};
}

// A scene of projectile grains without gravity, walls or contacts other than grain-grain.
SimulationConfig grain_scene(double dt, double half_size) {
  SimulationConfig c = empty_scene(dt, {-half_size, -half_size, -half_size},
                                   {half_size, half_size, half_size});
  const int m = add_material(c, projectile_grain());
  set_contact(c, m, m, {0.56, 0.57, 0.3});
  return c;
}

// Two bonded grains touching on the x axis, with the given velocities and spins.
SimulationConfig bonded_pair(double dt, const BondModelSpec& model, Vec3 v0, Vec3 v1, Vec3 w0,
                             Vec3 w1) {
  SimulationConfig c = grain_scene(dt, 0.01);
  c.particles.add(0, kRadius, {-kRadius, 0, 0}, v0, w0);
  c.particles.add(0, kRadius, {kRadius, 0, 0}, v1, w1);
  c.bond_model = model;
  c.bonds.push_back({0, 1});
  return c;
}

// Times of the downward zero crossings of signal() over `steps` steps, one step at a time.
template <class Signal>
std::vector<double> downward_crossings(Simulation& sim, long steps, Signal signal) {
  std::vector<double> t;
  double prev = signal(sim.download());
  for (long k = 0; k < steps; ++k) {
    sim.advance(1);
    const double now = signal(sim.download());
    if (prev > 0.0 && now <= 0.0) {
      // linear interpolation inside the step
      t.push_back(sim.time() - sim.config().dt * now / (now - prev));
    }
    prev = now;
  }
  return t;
}

double mean_period(const std::vector<double>& crossings) {
  return (crossings.back() - crossings.front()) / (crossings.size() - 1);
}

TEST(Bonds, AxialOscillationFrequencyIsSqrtKnOverReducedMass) {
  const BondStiffness k = stiffness(0.1, 2 * kRadius);
  const double period = 2 * M_PI * std::sqrt(0.5 * grain_mass() / k.k_n);
  const double dt = period / 400;
  SimulationConfig c = bonded_pair(dt, bond_model(0.1, 0.0, kNeverBreaks), {-1e-3, 0, 0},
                                   {1e-3, 0, 0}, {}, {});
  Simulation sim(c);
  const auto t = downward_crossings(sim, 2400, [](const ParticleState& s) {
    return s.velocity[1].x - s.velocity[0].x;
  });
  ASSERT_GE(t.size(), 5u);
  EXPECT_NEAR(mean_period(t) / period, 1.0, 0.01);
  EXPECT_EQ(sim.contact_count(), 0) << "bonded grains must not also touch";
}

// The stretching mode is the stiffest: dt_c = sqrt(m*/K_n)/(1 + 2.93 beta) (Guo et al. 2013).
TEST(Bonds, TimeStepCheckUsesBondCriticalStep) {
  const double beta = 0.5, lambda = 1.0;  // a bond as thick as the grains: stiffer than contacts
  const BondStiffness k = stiffness(lambda, 2 * kRadius);
  const double expected = std::sqrt(0.5 * grain_mass() / k.k_n) / (1 + 2.93 * beta);
  SimulationConfig c = bonded_pair(1e-9, bond_model(lambda, beta, kNeverBreaks), {}, {}, {}, {});
  const TimeStepLimits limits = compute_time_step_limits(c);
  EXPECT_NEAR(limits.bond_time / expected, 1.0, 1e-12);
  EXPECT_TRUE(check_time_step(c).empty());
  c.dt = 1.5 * expected;
  const auto warnings = check_time_step(c);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("stretching mode of bond 0"), std::string::npos) << warnings[0];
}

// Opposite spins about an axis perpendicular to the bond: pure bending (the contact points move
// together, no shear); about the bond axis: pure twisting. omega^2 = K / J*, J* = I/2.
TEST(Bonds, BendingAndTwistingFrequenciesMatchStiffness) {
  const BondStiffness k = stiffness(0.1, 2 * kRadius);
  const double j_eff = 0.5 * grain_inertia();
  struct Mode {
    const char* name;
    Vec3 axis;
    double stiffness;
  };
  for (const Mode& mode : {Mode{"bending", {0, 1, 0}, k.k_ben}, Mode{"twisting", {1, 0, 0}, k.k_tor}}) {
    const double period = 2 * M_PI * std::sqrt(j_eff / mode.stiffness);
    const double dt = period / 400;
    const double w = 1e-2;
    SimulationConfig c = bonded_pair(dt, bond_model(0.1, 0.0, kNeverBreaks), {}, {},
                                     w * mode.axis, -w * mode.axis);
    Simulation sim(c);
    const Vec3 a = mode.axis;
    const auto t = downward_crossings(sim, 2400, [a](const ParticleState& s) {
      return dot(s.angular_velocity[0] - s.angular_velocity[1], a);
    });
    ASSERT_GE(t.size(), 5u) << mode.name;
    EXPECT_NEAR(mean_period(t) / period, 1.0, 0.01) << mode.name;
  }
}

// Damped axial mode: m* x'' + 2 beta sqrt(m* K) x' + K x = 0 has damping ratio beta, so the
// amplitude falls by exp(-2 pi beta / sqrt(1 - beta^2)) per period.
TEST(Bonds, DampingRatioOfAxialModeIsBeta) {
  const double beta = 0.05;
  const BondStiffness k = stiffness(0.1, 2 * kRadius);
  const double period = 2 * M_PI * std::sqrt(0.5 * grain_mass() / k.k_n);
  const double dt = period / 1000;
  SimulationConfig c = bonded_pair(dt, bond_model(0.1, beta, kNeverBreaks), {-1e-3, 0, 0},
                                   {1e-3, 0, 0}, {}, {});
  Simulation sim(c);
  // Peaks of the stretch L - L0 over 4 periods.
  std::vector<double> peaks;
  double prev2 = 0, prev1 = 0;
  for (long step = 0; step < 4000; ++step) {
    sim.advance(1);
    const ParticleState s = sim.download();
    const double stretch = s.position[1].x - s.position[0].x - 2 * kRadius;
    if (step > 1 && prev1 > prev2 && prev1 >= stretch && prev1 > 0) peaks.push_back(prev1);
    prev2 = prev1;
    prev1 = stretch;
  }
  ASSERT_GE(peaks.size(), 3u);
  const double measured = std::log(peaks[0] / peaks[2]) / 2.0;  // per period
  const double expected = 2 * M_PI * beta / std::sqrt(1 - beta * beta);
  EXPECT_NEAR(measured / expected, 1.0, 0.02);
}

// A cantilever of bonded grains along x, clamped by fixing its first two grains, bends under
// gravity (-z) on the free grains; the static tip deflection is Euler-Bernoulli's for point loads
// m g at each free grain. Shear deflection is ~1e-3 of the bending one here (Timoshenko). The
// load is applied suddenly, so the tip oscillates about the static deflection: its time average
// over many periods of the first mode (omega_1 = 1.875^2 sqrt(EI / (mu L^4))) is the static value.
TEST(Bonds, CantileverTipDeflectionMatchesEulerBernoulli) {
  const int grains = 8;
  const double lambda = 0.5;  // thick bonds: a stiff beam with a short first period
  const double length0 = 2 * kRadius;
  const BondStiffness k = stiffness(lambda, length0);
  const double dt = 0.1 * std::sqrt(0.5 * grain_mass() / k.k_n);
  SimulationConfig c = grain_scene(dt, 0.05);
  c.gravity = {0, 0, -1.0};
  for (int n = 0; n < grains; ++n)
    c.particles.add(0, kRadius, {n * length0, 0, 0}, {}, {}, n < 2 ? kFlagFixed : 0);
  for (int n = 0; n + 1 < grains; ++n) c.bonds.push_back({n, n + 1});
  c.bond_model = bond_model(lambda, 0.7, kNeverBreaks);
  Simulation sim(c);
  // Euler-Bernoulli: clamp at grain 1, loads m g at x_k = (k - 1) L0 for k = 2 .. grains-1.
  const double ei = kBondE * k.inertia;
  const double span = (grains - 2) * length0;
  double expected = 0.0;
  for (int n = 2; n < grains; ++n) {
    const double x = (n - 1) * length0;
    expected += grain_mass() * 1.0 * x * x * (3 * span - x) / (6 * ei);
  }
  const double omega1 = 1.875 * 1.875 * std::sqrt(ei / (grain_mass() / length0 * std::pow(span, 4)));
  const long steps = std::lround(60 * 2 * M_PI / omega1 / dt);
  double sum = 0.0;
  long samples = 0;
  for (long done = 0; done < steps; done += 10) {
    sim.advance(10);
    sum += -sim.download({grains - 1}).position[0].z;
    ++samples;
  }
  const double tip = sum / samples;
  std::printf("[ cantilever ] mean tip deflection %.4e m, Euler-Bernoulli %.4e m, ratio %.4f\n",
              tip, expected, tip / expected);
  EXPECT_NEAR(tip / expected, 1.0, 0.03) << "tip " << tip << " m, Euler-Bernoulli " << expected;
}

// Pulled apart at a constant rate (a very heavy grain moving away from a fixed one), the bond
// breaks when K_n (L - L0) / A reaches sigma_c, i.e. at L - L0 = sigma_c L0 / E (+-1 step).
TEST(Bonds, BreaksExactlyAtTensileStrength) {
  const double sigma_c = 1e7, v = 0.01;
  const double dt = 1e-8;
  SimulationConfig c = grain_scene(dt, 0.01);
  c.materials.push_back({"heavy", 2e10, 0.3, 1e12});
  c.pairs.push_back({0, 1, 0.56, 0.57, 0.3});
  c.pairs.push_back({1, 1, 0.56, 0.57, 0.3});
  c.particles.add(0, kRadius, {-kRadius, 0, 0}, {}, {}, kFlagFixed);
  c.particles.add(1, kRadius, {kRadius, 0, 0}, {v, 0, 0});
  c.bond_model = bond_model(0.1, 0.0, sigma_c);
  c.bond_model.shear_strength = kNeverBreaks;
  c.bonds.push_back({0, 1});
  Simulation sim(c);
  const double break_time = sigma_c * 2 * kRadius / (kBondE * v);
  const long expected_step = std::lround(break_time / dt);
  sim.advance(expected_step + 10);
  const BondState b = sim.download_bonds();
  ASSERT_EQ(b.broken(), 1u);
  EXPECT_NEAR(static_cast<double>(b.broken_step[0]), static_cast<double>(expected_step), 1.0);
  EXPECT_EQ(sim.counters().broken_bonds, 1);
}

// A small cubic cluster of bonded grains (bonds to the 6 lattice neighbours).
void add_cubic_cluster(SimulationConfig& c, int n, Vec3 centre, Vec3 v, Vec3 w) {
  const int first = static_cast<int>(c.particles.size());
  const double a = 2 * kRadius;
  auto id = [&](int x, int y, int z) { return first + (z * n + y) * n + x; };
  const double h = 0.5 * (n - 1) * a;
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const Vec3 r{x * a - h, y * a - h, z * a - h};
        c.particles.add(0, kRadius, centre + r, v + cross(w, r), w, kFlagProjectile);
      }
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        if (x + 1 < n) c.bonds.push_back({id(x, y, z), id(x + 1, y, z)});
        if (y + 1 < n) c.bonds.push_back({id(x, y, z), id(x, y + 1, z)});
        if (z + 1 < n) c.bonds.push_back({id(x, y, z), id(x, y, z + 1)});
      }
}

Vec3 angular_momentum(const ParticleState& s) {
  Vec3 l{0, 0, 0};
  for (std::size_t k = 0; k < s.size(); ++k)
    l += grain_mass() * cross(s.position[k], s.velocity[k]) +
         grain_inertia() * s.angular_velocity[k];
  return l;
}

// Free, undamped and spinning: angular momentum is conserved (the bond forces are central pairs
// plus equal and opposite moments) and kinetic energy stays within the small share that the
// centrifugal stretch of the bonds holds.
TEST(Bonds, FreeSpinningClusterConservesAngularMomentumAndEnergy) {
  SimulationConfig c = grain_scene(2e-8, 0.01);
  add_cubic_cluster(c, 3, {0, 0, 0}, {0, 0, 0}, {0, 0, 200.0});
  c.bond_model = bond_model(0.3, 0.0, kNeverBreaks);
  Simulation sim(c);
  const Vec3 l0 = angular_momentum(sim.download());
  const double e0 = sim.kinetic_energy().total_kinetic();
  sim.advance(20000);
  const Vec3 l1 = angular_momentum(sim.download());
  EXPECT_LT(norm(l1 - l0) / norm(l0), 1e-9);
  EXPECT_NEAR(sim.kinetic_energy().total_kinetic() / e0, 1.0, 1e-3);
  EXPECT_EQ(sim.counters().broken_bonds, 0);
}

// A cluster dropped onto a steel plane at 1.4 m/s (the paper's lowest impact speed): with
// sigma = 1e32 no bond breaks; with a weak cement some do.
TEST(Bonds, StrongClusterSurvivesImpactWeakOneBreaks) {
  for (double strength : {kNeverBreaks, 2e5}) {
    SimulationConfig c = grain_scene(2e-8, 0.01);
    const int steel = add_material(c, {"steel", 2e11, 0.3, 7865});
    set_contact(c, 0, steel, {0.6, 1.0, 1.0});
    add_plane(c, {0, 0, -0.004}, {0, 0, 1}, steel);
    add_cubic_cluster(c, 3, {0, 0, -0.004 + 3 * kRadius + 0.02e-3}, {0, 0, -1.4}, {0, 0, 0});
    c.bond_model = bond_model(0.1, 0.5, strength);
    Simulation sim(c);
    sim.advance(25000);  // 0.5 ms: impact and rebound
    const long broken = sim.counters().broken_bonds;
    if (strength == kNeverBreaks) {
      EXPECT_EQ(broken, 0);
    } else {
      EXPECT_GT(broken, 0) << "a weak cluster must break on impact";
    }
  }
}

}  // namespace
