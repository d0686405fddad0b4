// The generators of host/scene/grain_generator.h ([[random_grains]]) and host/scene/agglomerate.h
// ([[agglomerate]]). Their case-file blocks with [bond]: tests/test_unit_generator_case.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include "host/scene/agglomerate.h"
#include "host/common/errors.h"
#include "host/scene/grain_generator.h"
#include "kernels/core/particles.h"
#include "reference_bed.h"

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

}  // namespace
}  // namespace odem
