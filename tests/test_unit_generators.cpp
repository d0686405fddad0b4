// The generators of host/scene/grain_generator.h ([[random_grains]]) and host/scene/agglomerate.h
// ([[agglomerate]]), and their case-file blocks with [bond].
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include "host/scene/agglomerate.h"
#include "host/scene/case_file.h"
#include "host/common/errors.h"
#include "host/scene/grain_generator.h"
#include "kernels/core/particles.h"

namespace odem {
namespace {

double norm2(Vec3 a) { return dot(a, a); }

// ---------------------------------------------------------------------------------------------
// Random numbers

TEST(Random, UniformIsTheTop53BitsOfMt19937_64) {
  // The C++ standard fixes mt19937_64's output: the first value for seed 5489 and the 10000th.
  std::mt19937_64 reference(5489u);
  EXPECT_EQ(reference(), 14514284786278117030ull);
  Random random(5489u);
  EXPECT_EQ(random.uniform(), static_cast<double>(14514284786278117030ull >> 11) * 0x1.0p-53);
  std::mt19937_64 tenth_thousand(5489u);
  tenth_thousand.discard(9999);
  EXPECT_EQ(tenth_thousand(), 9981545732273789042ull);
}

TEST(Random, NormalHasZeroMeanAndUnitVariance) {
  Random random(3);
  const int n = 200000;
  double sum = 0.0, sum2 = 0.0;
  for (int i = 0; i < n; ++i) {
    const double x = random.normal();
    sum += x;
    sum2 += x * x;
  }
  EXPECT_NEAR(sum / n, 0.0, 5.0 / std::sqrt(n));
  EXPECT_NEAR(sum2 / n, 1.0, 5.0 * std::sqrt(2.0 / n));
}

// Mean and standard deviation of N(mu, s) truncated to [a, b].
void truncated_moments(double mu, double s, double a, double b, double& mean, double& std) {
  const double alpha = (a - mu) / s, beta = (b - mu) / s;
  auto pdf = [](double x) { return std::exp(-0.5 * x * x) / std::sqrt(2.0 * M_PI); };
  auto cdf = [](double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); };
  const double z = cdf(beta) - cdf(alpha);
  const double d = (pdf(alpha) - pdf(beta)) / z;
  mean = mu + s * d;
  std = s * std::sqrt(1.0 + (alpha * pdf(alpha) - beta * pdf(beta)) / z - d * d);
}

TEST(Random, TruncatedGaussianMomentsAndRange) {
  struct Case {
    double mean, std, min, max;
  };
  // The reference beds (symmetric, +-2 sigma), and an asymmetric cut.
  for (const Case& c : {Case{1.0e-3, 0.2e-3, 0.6e-3, 1.4e-3}, Case{1.0e-3, 0.2e-3, 0.6e-3, 1.1e-3}}) {
    Random random(11);
    const int n = 200000;
    double sum = 0.0, sum2 = 0.0, lo = 1.0, hi = 0.0;
    for (int i = 0; i < n; ++i) {
      const double x = truncated_gaussian(random, c.mean, c.std, c.min, c.max);
      sum += x;
      sum2 += x * x;
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
    double mean = 0.0, std = 0.0;
    truncated_moments(c.mean, c.std, c.min, c.max, mean, std);
    const double sample_mean = sum / n;
    const double sample_std = std::sqrt(sum2 / n - sample_mean * sample_mean);
    EXPECT_NEAR(sample_mean, mean, 5.0 * std / std::sqrt(n)) << c.max;
    EXPECT_NEAR(sample_std, std, 5.0 * std / std::sqrt(2.0 * n)) << c.max;
    EXPECT_GE(lo, c.min);
    EXPECT_LE(hi, c.max);
    EXPECT_LT(lo, c.min + 0.01 * c.std);  // the tails reach the cuts
    EXPECT_GT(hi, c.max - 0.01 * c.std);
  }
  Random random(1);
  EXPECT_EQ(truncated_gaussian(random, 1e-3, 0.0, 1e-3, 1e-3), 1e-3);  // std 0: monodisperse
}

// ---------------------------------------------------------------------------------------------
// [[random_grains]]

RandomGrainsSpec reference_bed_spec() {
  RandomGrainsSpec s;
  s.count = 4000;
  s.diameter_mean = 1.0e-3;
  s.diameter_std = 0.2e-3;
  s.diameter_min = 0.6e-3;
  s.diameter_max = 1.4e-3;
  s.region = RandomGrainsSpec::Region::cylinder;
  s.radius = 0.0095;
  s.z_min = 0.0;
  s.z_max = 0.08;
  s.seed = 1;
  return s;
}

// Largest overlap (m) over all pairs, brute force; negative when none touch.
double largest_overlap(const std::vector<Vec3>& x, const std::vector<double>& r) {
  double largest = -1.0;
  for (std::size_t i = 0; i < x.size(); ++i)
    for (std::size_t j = i + 1; j < x.size(); ++j)
      largest = std::max(largest, r[i] + r[j] - std::sqrt(norm2(x[i] - x[j])));
  return largest;
}

TEST(RandomGrains, CylinderGrainsAreInsideAndApart) {
  const RandomGrainsSpec s = reference_bed_spec();
  const GeneratedGrains g = generate_random_grains(s);
  ASSERT_EQ(g.size(), 4000u);
  const double tiny = 1e-12;
  for (std::size_t k = 0; k < g.size(); ++k) {
    const double r = g.radius[k];
    const Vec3 x = g.position[k];
    ASSERT_GE(2 * r, s.diameter_min);
    ASSERT_LE(2 * r, s.diameter_max);
    const double clear = (1.0 + kGrainRegionClearance) * r;  // inside by 2 % of r
    ASSERT_LE(std::hypot(x.x, x.y), s.radius - clear + tiny) << k;
    ASSERT_GE(x.z, s.z_min + clear - tiny) << k;
    ASSERT_LE(x.z, s.z_max - clear + tiny) << k;
  }
  EXPECT_LT(largest_overlap(g.position, g.radius), 0.0);
  // Filled from the bottom: a full first layer, the top grain well below z_max.
  const GrainLattice lattice = grain_lattice(s);
  EXPECT_DOUBLE_EQ(lattice.pitch, 1.05 * s.diameter_max);
  EXPECT_GE(lattice.capacity(), 4000);
  for (int64_t k = 0; k < lattice.sites_per_layer; ++k)
    EXPECT_LT(g.position[k].z, s.z_min + 0.5 * (1.02 + 1.05) * s.diameter_max);
  const int64_t layers = (4000 + lattice.sites_per_layer - 1) / lattice.sites_per_layer;
  double top = 0.0;
  for (const Vec3& x : g.position) top = std::max(top, x.z);
  EXPECT_LT(top, s.z_min + (static_cast<double>(layers) + 0.5) * lattice.pitch);
  // Diameters: the truncated Gaussian.
  double sum = 0.0;
  for (double r : g.radius) sum += 2 * r;
  EXPECT_NEAR(sum / 4000, 1.0e-3, 5 * 0.18e-3 / std::sqrt(4000.0));
}

TEST(RandomGrains, BoxGrainsAreInsideAndApart) {
  RandomGrainsSpec s = reference_bed_spec();
  s.region = RandomGrainsSpec::Region::box;
  s.box_min = Vec3{-0.01, -0.005, 0.01};
  s.box_max = Vec3{0.01, 0.006, 0.03};
  s.count = 1100;
  const GeneratedGrains g = generate_random_grains(s);
  ASSERT_EQ(g.size(), 1100u);
  for (std::size_t k = 0; k < g.size(); ++k) {
    const double c = (1.0 + kGrainRegionClearance) * g.radius[k] - 1e-12;
    const Vec3 x = g.position[k];
    ASSERT_TRUE(x.x >= s.box_min.x + c && x.x <= s.box_max.x - c) << k;
    ASSERT_TRUE(x.y >= s.box_min.y + c && x.y <= s.box_max.y - c) << k;
    ASSERT_TRUE(x.z >= s.box_min.z + c && x.z <= s.box_max.z - c) << k;
  }
  EXPECT_LT(largest_overlap(g.position, g.radius), 0.0);
}

TEST(RandomGrains, DeterministicForASeed) {
  RandomGrainsSpec s = reference_bed_spec();
  const GeneratedGrains a = generate_random_grains(s);
  const GeneratedGrains b = generate_random_grains(s);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.position.data(), b.position.data(), a.size() * sizeof(Vec3)), 0);
  EXPECT_EQ(std::memcmp(a.radius.data(), b.radius.data(), a.size() * sizeof(double)), 0);
  s.seed = 2;
  const GeneratedGrains c = generate_random_grains(s);
  EXPECT_NE(std::memcmp(a.radius.data(), c.radius.data(), a.size() * sizeof(double)), 0);
  // Monodisperse: std = 0.
  s.diameter_std = 0.0;
  s.count = 10;
  for (double r : generate_random_grains(s).radius) EXPECT_EQ(r, 0.5e-3);
}

TEST(RandomGrains, TooSmallRegionSaysWhatFitsAndWhatZMaxIsNeeded) {
  RandomGrainsSpec s = reference_bed_spec();
  const GrainLattice lattice = grain_lattice(s);
  s.count = lattice.capacity();
  EXPECT_NO_THROW(generate_random_grains(s));
  s.count = lattice.capacity() + 1;
  std::string message;
  try {
    generate_random_grains(s);
  } catch (const InputError& e) {
    message = e.what();
  }
  ASSERT_NE(message.find("holds only " + std::to_string(lattice.capacity()) + " grains"),
            std::string::npos)
      << message;
  const std::size_t at = message.find("z_max >= ");
  ASSERT_NE(at, std::string::npos) << message;
  // The z_max the message names is enough.
  s.z_max = std::stod(message.substr(at + 9)) * (1.0 + 1e-5);
  EXPECT_EQ(generate_random_grains(s).size(), static_cast<std::size_t>(s.count));

  s.radius = 0.5e-3;  // narrower than a grain
  try {
    generate_random_grains(s);
    ADD_FAILURE() << "no error for a too narrow region";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("too narrow"), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------------------------------------
// [[agglomerate]]

AgglomerateSpec projectile_spec() {
  AgglomerateSpec s;
  s.grains = 1710;
  s.grain_radius = 0.5e-3;
  s.diameter = 0.015;
  s.density = 15523.0;
  s.center = Vec3{0.0, 0.0, 0.05};
  s.velocity = Vec3{0.0, 0.0, -1.4};
  s.spin_axis = Vec3{0.0, 0.0, 1.0};
  s.spin_energy_ratio = 1.0;
  s.bond_gap = 0.02;
  s.seed = 7;
  return s;
}

// The paper's projectile, generated once for the tests below.
const Agglomerate& projectile() {
  static const Agglomerate a = [] {
    const auto t0 = std::chrono::steady_clock::now();
    Agglomerate g = generate_agglomerate(projectile_spec());
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::cout << describe_agglomerate(g.report) << "  generated in " << s << " s, "
              << g.report.relaxation_sweeps << " sweeps, " << g.report.settled_grains
              << " rattlers settled, largest overlap " << g.report.largest_overlap << " r\n";
    return g;
  }();
  return a;
}

TEST(Agglomerate, PackingFractionMassAndContainment) {
  const AgglomerateSpec s = projectile_spec();
  const Agglomerate& a = projectile();
  ASSERT_EQ(a.size(), 1710u);
  EXPECT_NEAR(a.report.packing_fraction, 0.5067, 1e-3);
  EXPECT_NEAR(a.report.packing_fraction, 1710 / 3375.0, 1e-12);
  EXPECT_NEAR(a.report.mass, 13.9e-3, 0.01 * 13.9e-3);
  EXPECT_NEAR(a.report.mass, 1710 * 4.0 / 3.0 * M_PI * std::pow(0.5e-3, 3) * 15523, 1e-15);
  for (const Vec3& x : a.position)
    ASSERT_LE(std::sqrt(norm2(x - s.center)) + s.grain_radius, 0.5 * s.diameter * (1 + 1e-12));
  const std::vector<double> radii(a.size(), s.grain_radius);
  EXPECT_LT(largest_overlap(a.position, radii), 1e-6 * s.grain_radius);
  EXPECT_LT(a.report.largest_overlap, 1e-6);
}

TEST(Agglomerate, BondsAreAllNearContactsAndMakeOneBody) {
  const AgglomerateSpec s = projectile_spec();
  const Agglomerate& a = projectile();
  // Independently: every pair closer than (r_i + r_j)(1 + gap).
  std::vector<std::pair<int32_t, int32_t>> expected;
  const double reach = 2 * s.grain_radius * (1 + s.bond_gap);
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = i + 1; j < a.size(); ++j)
      if (norm2(a.position[i] - a.position[j]) < reach * reach)
        expected.emplace_back(static_cast<int32_t>(i), static_cast<int32_t>(j));
  EXPECT_EQ(a.bonds, expected);
  EXPECT_EQ(a.report.bonds, static_cast<int64_t>(expected.size()));
  EXPECT_DOUBLE_EQ(a.report.coordination_number, 2.0 * expected.size() / 1710.0);
  EXPECT_GT(a.report.coordination_number, 3.0);
  // Connected: a search from grain 0 reaches all.
  std::vector<std::vector<int32_t>> neighbours(a.size());
  for (const auto& [i, j] : a.bonds) {
    neighbours[i].push_back(j);
    neighbours[j].push_back(i);
  }
  std::vector<char> seen(a.size(), 0);
  std::vector<int32_t> stack{0};
  seen[0] = 1;
  std::size_t reached = 1;
  while (!stack.empty()) {
    const int32_t i = stack.back();
    stack.pop_back();
    for (int32_t j : neighbours[i])
      if (!seen[j]) seen[j] = 1, ++reached, stack.push_back(j);
  }
  EXPECT_EQ(reached, a.size());
  EXPECT_EQ(a.report.components, 1);
}

TEST(Agglomerate, InertiaAboutTheCentreOfMassIsNearlyIsotropic) {
  const AgglomerateSpec s = projectile_spec();
  const Agglomerate& a = projectile();
  const double m = a.report.mass / 1710.0, r = s.grain_radius;
  Vec3 com{0, 0, 0};
  for (const Vec3& x : a.position) com += (1.0 / 1710.0) * x;
  EXPECT_LT(std::sqrt(norm2(com - a.report.center_of_mass)), 1e-15);
  EXPECT_LT(std::sqrt(norm2(com - s.center)), 0.02 * s.diameter);
  double inertia[3][3] = {};
  for (const Vec3& x : a.position) {
    const double d[3] = {x.x - com.x, x.y - com.y, x.z - com.z};
    const double d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) inertia[i][j] += m * ((i == j) * (d2 + 0.4 * r * r) - d[i] * d[j]);
  }
  const double scale = inertia[0][0];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      EXPECT_NEAR(a.report.inertia[i][j], inertia[i][j], 1e-12 * scale) << i << j;
  const double* moments = a.report.principal_moments;
  EXPECT_NEAR(moments[0] + moments[1] + moments[2],
              inertia[0][0] + inertia[1][1] + inertia[2][2], 1e-12 * scale);
  EXPECT_LE(moments[0], moments[1]);
  EXPECT_LE(moments[1], moments[2]);
  EXPECT_LT(moments[2] / moments[0], 1.06);  // random packing: a few % anisotropy
  // Near the solid sphere's 2/5 M R^2 (R = D/2); a little less: the centres stay D/2 - r inside.
  const double solid = 0.4 * a.report.mass * std::pow(0.5 * s.diameter, 2);
  EXPECT_NEAR(moments[1] / solid, 0.93, 0.05);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (i != j) {
        EXPECT_LT(std::fabs(inertia[i][j]), 0.03 * inertia[i][i]);
      }
}

// Kinetic energy of the grains' motion relative to the COM, spin included (J).
double rotational_energy(const Agglomerate& a, double m, double& k_v) {
  Vec3 v_com{0, 0, 0};
  for (const Vec3& v : a.velocity) v_com += (1.0 / static_cast<double>(a.size())) * v;
  k_v = 0.5 * m * static_cast<double>(a.size()) * norm2(v_com);
  double k = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i)
    k += 0.5 * m * norm2(a.velocity[i] - v_com) +
         0.5 * 0.4 * m * a.grain_radius * a.grain_radius * norm2(a.angular_velocity);
  return k;
}

TEST(Agglomerate, SpinEnergyIsTheRatioOfTheTranslationalEnergy) {
  const Agglomerate& a = projectile();
  const double m = a.report.mass / 1710.0;
  double k_v = 0.0;
  const double k_w = rotational_energy(a, m, k_v);
  EXPECT_NEAR(k_v, 0.5 * a.report.mass * 1.4 * 1.4, 1e-12 * k_v);
  EXPECT_NEAR(k_w, 1.0 * k_v, 1e-10 * k_v);
  EXPECT_NEAR(a.report.rotational_energy, k_w, 1e-10 * k_v);
  EXPECT_EQ(a.angular_velocity.x, 0.0);
  EXPECT_EQ(a.angular_velocity.y, 0.0);
  EXPECT_GT(a.angular_velocity.z, 0.0);

  // A tilted axis and another ratio.
  AgglomerateSpec s = projectile_spec();
  s.grains = 300;
  s.diameter = 0.009;
  s.spin_axis = Vec3{0.3, -0.5, 0.8};
  s.spin_energy_ratio = 0.45;
  s.velocity = Vec3{0.2, 0.1, -2.0};
  const Agglomerate b = generate_agglomerate(s);
  const double mb = b.report.mass / 300.0;
  const double kw_b = rotational_energy(b, mb, k_v);
  EXPECT_NEAR(kw_b, 0.45 * k_v, 1e-10 * k_v);
  const Vec3 w = b.angular_velocity;
  EXPECT_NEAR(std::sqrt(norm2(cross(w, s.spin_axis))), 0.0, 1e-12 * std::sqrt(norm2(w)));
  EXPECT_GT(dot(w, s.spin_axis), 0.0);
  // No spin: every grain moves with the COM.
  s.spin_energy_ratio = 0.0;
  const Agglomerate c = generate_agglomerate(s);
  for (const Vec3& v : c.velocity) EXPECT_EQ(norm2(v - s.velocity), 0.0);
}

TEST(Agglomerate, DeterministicForASeed) {
  AgglomerateSpec s = projectile_spec();
  const Agglomerate& a = projectile();
  const Agglomerate b = generate_agglomerate(s);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.position.data(), b.position.data(), a.size() * sizeof(Vec3)), 0);
  EXPECT_EQ(std::memcmp(a.velocity.data(), b.velocity.data(), a.size() * sizeof(Vec3)), 0);
  EXPECT_EQ(a.bonds, b.bonds);
  s.seed = 8;
  s.grains = 400;
  s.diameter = 0.01;
  const Agglomerate c = generate_agglomerate(s), d = generate_agglomerate(s);
  EXPECT_EQ(std::memcmp(c.position.data(), d.position.data(), c.size() * sizeof(Vec3)), 0);
  EXPECT_NE(std::memcmp(a.position.data(), c.position.data(), c.size() * sizeof(Vec3)), 0);
}

TEST(Agglomerate, InconsistentSpecsAreErrors) {
  auto error = [](AgglomerateSpec s) -> std::string {
    try {
      generate_agglomerate(s);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  AgglomerateSpec s = projectile_spec();
  s.diameter = 0.001;
  EXPECT_NE(error(s).find("diameter must be > 2 grain_radius"), std::string::npos);
  s = projectile_spec();
  s.diameter = 0.013;  // packing fraction 0.78
  EXPECT_NE(error(s).find("too high"), std::string::npos);
  s = projectile_spec();
  s.spin_axis = Vec3{0, 0, 0};
  EXPECT_NE(error(s).find("spin_axis"), std::string::npos);
  s = projectile_spec();
  s.velocity = Vec3{0, 0, 0};
  EXPECT_NE(error(s).find("needs a velocity"), std::string::npos);
}

TEST(Agglomerate, OverlapWithEarlierParticlesIsFound) {
  AgglomerateSpec s = projectile_spec();
  s.grains = 100;
  s.diameter = 0.006;
  const Agglomerate a = generate_agglomerate(s);
  ParticleSpec earlier;
  earlier.add(0, 1e-3, Vec3{0.0, 0.0, 0.0});                      // far away
  earlier.add(0, 1e-3, s.center + Vec3{0.0, 0.0, 0.5 * s.diameter + 1.01e-3});  // clear above
  EXPECT_FALSE(find_agglomerate_overlap(earlier, earlier.size(), a, s.center, s.diameter));
  earlier.add(0, 1e-4, a.position[42]);  // on top of grain 42 (and no other)
  const auto o = find_agglomerate_overlap(earlier, earlier.size(), a, s.center, s.diameter);
  ASSERT_TRUE(o);
  EXPECT_EQ(o->particle, 2);
  EXPECT_EQ(o->grain, 42);
  EXPECT_FALSE(find_agglomerate_overlap(earlier, 2, a, s.center, s.diameter));  // only the first 2
}

// ---------------------------------------------------------------------------------------------
// Case-file blocks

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
