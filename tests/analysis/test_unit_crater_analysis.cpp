// Crater analysis (host/analysis/crater_analysis.h) on synthetic beds whose free surface is prescribed:
// a square grid of grains whose tops follow z_s(x, y) (a paraboloid crater with a Gaussian rim),
// hand-made bond graphs, known projectile-grain distributions and a simple cubic lattice.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "host/analysis/crater_analysis.h"
#include "host/common/errors.h"
#include "kernels/core/particles.h"

namespace odem {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double mm = 1e-3;

// One layer of grains of radius r on a square grid of spacing 2 r inside the container circle,
// each grain's top at surface_z + zs(x, y) (plus a uniform jitter of +-jitter if given).
ParticleState grid_bed(double container_radius, double r, const std::function<double(double, double)>& zs,
                       double surface_z, double jitter = 0.0, Vec3 axis = {0, 0, 0}) {
  ParticleState s;
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double d = 2 * r;
  const int n = static_cast<int>(std::floor(2 * container_radius / d));
  int64_t id = 0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double x = axis.x - container_radius + (i + 0.5) * d;
      const double y = axis.y - container_radius + (j + 0.5) * d;
      if (std::hypot(x - axis.x, y - axis.y) > container_radius - r) continue;
      s.id.push_back(id++);
      s.position.push_back({x, y, surface_z + zs(x, y) - r + jitter * u(rng)});
      s.radius.push_back(r);
      s.flags.push_back(kFlagNone);
      s.material.push_back(0);
    }
  const std::size_t m = s.id.size();
  s.velocity.assign(m, {0, 0, 0});
  s.angular_velocity.assign(m, {0, 0, 0});
  s.force.assign(m, {0, 0, 0});
  s.torque.assign(m, {0, 0, 0});
  return s;
}

void add_grain(ParticleState& s, Vec3 p, double r, int32_t flags) {
  s.id.push_back(s.id.empty() ? 0 : s.id.back() + 1);
  s.position.push_back(p);
  s.radius.push_back(r);
  s.flags.push_back(flags);
  s.material.push_back(flags & kFlagProjectile ? 1 : 0);
  s.velocity.push_back({0, 0, 0});
  s.angular_velocity.push_back({0, 0, 0});
  s.force.push_back({0, 0, 0});
  s.torque.push_back({0, 0, 0});
}

// Paraboloid crater of depth d and radius R with a Gaussian rim of height h and width w at R;
// the elliptical version uses the elliptical radius rho = sqrt((u/a)^2 + (v/b)^2) in axes turned
// by `angle`, with the rim width measured in units of sqrt(a b).
struct CraterShape {
  double cx = 0, cy = 0;   // crater centre
  double a = 15 * mm, b = 15 * mm, angle = 0;
  double d = 5 * mm, h = 2 * mm, w = 2.5 * mm;
  double operator()(double x, double y) const {
    const double dx = x - cx, dy = y - cy;
    const double u = std::cos(angle) * dx + std::sin(angle) * dy;
    const double v = -std::sin(angle) * dx + std::cos(angle) * dy;
    const double rho = std::sqrt((u / a) * (u / a) + (v / b) * (v / b));
    const double Rm = std::sqrt(a * b);
    const double bowl = rho < 1 ? -d * (1 - rho * rho) : 0.0;
    const double t = (rho - 1) * Rm / w;
    return bowl + h * std::exp(-0.5 * t * t);
  }
};

constexpr double kContainer = 40 * mm;
constexpr double kGrain = 0.5 * mm;  // grain radius: the default cell is 2 mm
constexpr double kSurface = 0.05;    // undisturbed surface height (z up)

CraterAnalysisSpec basic_spec() {
  CraterAnalysisSpec spec;
  spec.center = {0, 0, 0};
  spec.surface_z = kSurface;
  spec.container_radius = kContainer;
  return spec;
}

TEST(CraterAnalysis, TopographyFollowsTheGrainTops) {
  const ParticleState bed = grid_bed(kContainer, kGrain, [](double, double) { return 0.0; }, kSurface);
  CraterAnalysisSpec spec = basic_spec();
  EXPECT_NEAR(resolve_cell(bed, spec), 2 * mm, 1e-15);
  EXPECT_NEAR(free_surface_height(bed, spec), kSurface, 1e-12);
  const TopographyMap t = topography(bed, spec, true);
  EXPECT_EQ(t.nx, 40);
  EXPECT_EQ(t.ny, 40);
  int filled = 0, empty = 0;
  for (double e : t.elevation) {
    if (std::isnan(e)) {
      ++empty;
      continue;
    }
    ++filled;
    EXPECT_NEAR(e, 0.0, 1e-12);
  }
  EXPECT_GT(filled, 1100);  // ~ pi 20^2 cells
  EXPECT_GT(empty, 200);    // the corners outside the container

  // A projectile grain sticking out shows on one map only.
  ParticleState s = bed;
  add_grain(s, {1 * mm, 1 * mm, kSurface + 2 * mm}, kGrain, kFlagProjectile);
  const TopographyMap with = topography(s, spec, true), without = topography(s, spec, false);
  EXPECT_NEAR(with.sample(1 * mm, 1 * mm), 2.5 * mm, 1e-12);
  EXPECT_NEAR(without.sample(1 * mm, 1 * mm), 0.0, 1e-12);
  // The cell is still 2 x the mean *bed* grain diameter.
  EXPECT_NEAR(resolve_cell(s, spec), 2 * mm, 1e-15);
}

// Ejecta still in flight when the run ends are not the surface; a spinning projectile resting on
// the bed (fast grains, but at rest as a body) is.
TEST(CraterAnalysis, GrainsInFlightAreNotTheSurface) {
  ParticleState s = grid_bed(kContainer, kGrain, [](double, double) { return 0.0; }, kSurface);
  const CraterAnalysisSpec spec = basic_spec();
  add_grain(s, {5 * mm, 5 * mm, kSurface + 10 * mm}, kGrain, kFlagNone);
  s.velocity.back() = {0.0, 0.0, 0.3};  // a bed grain flying upwards
  add_grain(s, {-5 * mm, -5 * mm, kSurface + 1 * mm}, kGrain, kFlagProjectile);
  s.velocity.back() = {0.5, 0.0, 0.0};  // a projectile grain spinning in place
  const TopographyMap with = topography(s, spec, true);
  EXPECT_NEAR(with.sample(5 * mm, 5 * mm), 0.0, 1e-12);
  EXPECT_NEAR(with.sample(-5 * mm, -5 * mm), 1.5 * mm, 1e-12);
  s.velocity[s.size() - 2] = {0.0, 0.0, 0.01};  // the same grain at rest counts
  EXPECT_NEAR(topography(s, spec, true).sample(5 * mm, 5 * mm), 10.5 * mm, 1e-12);
}

void expect_round_crater(const CraterMetrics& m, const CraterShape& c, double cell) {
  ASSERT_TRUE(m.crater_found);
  EXPECT_NEAR(m.center_x, c.cx, 0.5 * cell);
  EXPECT_NEAR(m.center_y, c.cy, 0.5 * cell);
  EXPECT_EQ(m.diameter_method, "circle_fit");
  EXPECT_NEAR(m.fit_diameter, 2 * c.a, cell);
  EXPECT_NEAR(m.diameter, 2 * c.a, cell);
  EXPECT_NEAR(m.fit_center_x, c.cx, 0.5 * cell);
  EXPECT_NEAR(m.fit_center_y, c.cy, 0.5 * cell);
  EXPECT_LT(m.fit_rms, 0.5 * cell);
  EXPECT_GE(m.fit_points, 60);
  // Depth within a grain radius plus what the cell's discretisation of the bowl loses.
  const double tol = kGrain + c.d * (cell / c.a) * (cell / c.a);
  EXPECT_NEAR(m.depth, c.d, tol);
  EXPECT_NEAR(m.depth_bed_only, c.d, tol);
  EXPECT_NEAR(m.rim_height, c.h, kGrain);
  EXPECT_NEAR(m.rim_height_mean, c.h, kGrain);
  EXPECT_NEAR(m.equivalent_diameter, 2 * c.a, cell);
  EXPECT_LT(m.asymmetry, 1.15);
  // Below the surface inside the rim: the bowl up to where the rim lifts it above zero.
  EXPECT_LT(m.depression_equivalent_diameter, 2 * c.a);
  EXPECT_GT(m.depression_equivalent_diameter, 2 * c.a - 3 * cell);
}

TEST(CraterAnalysis, CentredCrater) {
  const CraterShape c;
  const ParticleState bed = grid_bed(kContainer, kGrain, c, kSurface);
  const CraterAnalysisSpec spec = basic_spec();
  const CraterMetrics m = analyse_crater(bed, BondState{}, spec, nullptr);
  EXPECT_NEAR(m.cell, 2 * mm, 1e-15);
  expect_round_crater(m, c, m.cell);
  EXPECT_NEAR(m.depth_at_center, c.d, kGrain);
  EXPECT_EQ(m.projectile_grains, 0);
  EXPECT_TRUE(std::isnan(m.penetration_depth));
  EXPECT_TRUE(std::isnan(m.broken_bond_percent));
}

TEST(CraterAnalysis, OffCentreCraterIsFound) {
  CraterShape c;
  c.cx = 6.3 * mm;
  c.cy = -4.1 * mm;
  const ParticleState bed = grid_bed(kContainer, kGrain, c, kSurface);
  const CraterMetrics m = analyse_crater(bed, BondState{}, basic_spec(), nullptr);
  expect_round_crater(m, c, m.cell);
}

TEST(CraterAnalysis, RoughSurfaceStillGivesTheRim) {
  CraterShape c;
  c.cx = -3 * mm;
  const ParticleState bed = grid_bed(kContainer, kGrain, c, kSurface, 0.3 * mm);
  const CraterMetrics m = analyse_crater(bed, BondState{}, basic_spec(), nullptr);
  ASSERT_TRUE(m.crater_found);
  EXPECT_NEAR(m.center_x, c.cx, m.cell);
  EXPECT_NEAR(m.center_y, c.cy, m.cell);
  EXPECT_NEAR(m.diameter, 2 * c.a, m.cell);
  EXPECT_NEAR(m.depth, c.d, kGrain + 0.3 * mm);
  EXPECT_NEAR(m.rim_height, c.h, kGrain + 0.3 * mm);
}

TEST(CraterAnalysis, EllipticalCraterUsesTheEquivalentDiameter) {
  CraterShape c;
  c.a = 18 * mm;
  c.b = 12 * mm;
  c.angle = 30 * kPi / 180;
  c.cx = 2 * mm;
  c.cy = 1 * mm;
  const ParticleState bed = grid_bed(kContainer, kGrain, c, kSurface);
  const CraterMetrics m = analyse_crater(bed, BondState{}, basic_spec(), nullptr);
  ASSERT_TRUE(m.crater_found);
  EXPECT_NEAR(m.center_x, c.cx, 0.5 * m.cell);
  EXPECT_NEAR(m.center_y, c.cy, 0.5 * m.cell);
  const double d_eq = 2 * std::sqrt(c.a * c.b);
  EXPECT_NEAR(m.equivalent_diameter, d_eq, m.cell);  // as the circle's diameter: within a cell
  EXPECT_NEAR(m.equivalent_diameter, d_eq, 0.05 * d_eq);
  EXPECT_GT(m.asymmetry, 1.3);
  EXPECT_NEAR(m.asymmetry, c.a / c.b, 0.15);
  EXPECT_EQ(m.diameter_method, "equivalent");
  EXPECT_DOUBLE_EQ(m.diameter, m.equivalent_diameter);
  EXPECT_GT(m.fit_rms, 1 * mm);  // a circle does not fit an ellipse
  EXPECT_NEAR(m.depth, c.d, kGrain + 0.1 * mm);
}

TEST(CraterAnalysis, FlatBedHasNoCrater) {
  const ParticleState bed = grid_bed(kContainer, kGrain, [](double, double) { return 0.0; }, kSurface);
  const CraterMetrics m = analyse_crater(bed, BondState{}, basic_spec(), nullptr);
  EXPECT_FALSE(m.crater_found);
  EXPECT_EQ(m.diameter_method, "none");
  EXPECT_TRUE(std::isnan(m.diameter));
  EXPECT_DOUBLE_EQ(m.center_x, 0.0);
  EXPECT_NEAR(m.depth, 0.0, 1e-12);
}

TEST(CraterAnalysis, FragmentsOfAHandMadeBondGraph) {
  ParticleState s = grid_bed(kContainer, kGrain, [](double, double) { return 0.0; }, kSurface);
  const int64_t first = s.id.back() + 1;
  for (int k = 0; k < 10; ++k)  // projectile grains first .. first+9, 1 mm below the surface
    add_grain(s, {(k - 5) * mm, 2 * mm, kSurface - 1 * mm - kGrain}, kGrain, kFlagProjectile);
  BondState b;
  auto bond = [&](int64_t i, int64_t j, int64_t broken) {
    b.a.push_back(i);
    b.b.push_back(j);
    b.broken_step.push_back(broken);
  };
  const int64_t p = first;
  bond(p + 0, p + 1, -1);  // {0, 1, 2}
  bond(p + 1, p + 2, -1);
  bond(p + 3, p + 4, -1);  // {3, 4}
  bond(p + 4, p + 5, 120); // broken: {5} alone
  bond(p + 7, p + 8, -1);  // {7, 8, 9}: a triangle with one broken side stays one piece
  bond(p + 8, p + 9, -1);
  bond(p + 9, p + 7, 55);
  bond(p + 6, 0, -1);      // to a bed grain: not a projectile bond, {6} stays alone
  const CraterMetrics m = analyse_crater(s, b, basic_spec(), nullptr);
  EXPECT_EQ(m.projectile_grains, 10);
  EXPECT_EQ(m.bonds, 8);
  EXPECT_EQ(m.broken_bonds, 2);
  EXPECT_DOUBLE_EQ(m.broken_bond_percent, 25.0);
  ASSERT_EQ(m.fragment_count, 5);
  ASSERT_EQ(m.fragments.size(), 5u);
  EXPECT_EQ(m.fragments[0].size, 3);
  EXPECT_EQ(m.fragments[1].size, 3);
  EXPECT_EQ(m.fragments[2].size, 2);
  EXPECT_EQ(m.fragments[3].size, 1);
  EXPECT_EQ(m.fragments[4].size, 1);
  EXPECT_EQ(m.largest_fragment, 3);
  EXPECT_DOUBLE_EQ(m.largest_fragment_fraction, 0.3);
  EXPECT_EQ(m.single_grains, 2);
  // {3, 4}: centre of mass between grains 3 and 4.
  EXPECT_NEAR(m.fragments[2].com.x, -1.5 * mm, 1e-12);
  // Penetration depth: the COM of the projectile grains below the surface (paper's y, > 0 down).
  EXPECT_NEAR(m.penetration_depth, 1 * mm + kGrain, 1e-12);
  EXPECT_NEAR(m.deepest_grain_depth, 1 * mm + kGrain, 1e-12);
  EXPECT_NEAR(m.deepest_grain_bottom_depth, 1 * mm + 2 * kGrain, 1e-12);

  // No bonds: every grain is its own fragment.
  const CraterMetrics m0 = analyse_crater(s, BondState{}, basic_spec(), nullptr);
  EXPECT_EQ(m0.fragment_count, 10);
  EXPECT_EQ(m0.largest_fragment, 1);
}

TEST(CraterAnalysis, ProjectileGrainDistributions) {
  ParticleState s = grid_bed(kContainer, kGrain, [](double, double) { return 0.0; }, kSurface);
  auto ring = [&](int n, double r, double depth, double theta0) {
    for (int k = 0; k < n; ++k) {
      const double t = (theta0 + 360.0 * k / n) * kPi / 180;
      add_grain(s, {r * std::cos(t), r * std::sin(t), kSurface - depth}, kGrain, kFlagProjectile);
    }
  };
  ring(36, 7.2 * mm, 3.2 * mm, 5.0);  // one per 10-degree bin
  ring(20, 3.0 * mm, 5.5 * mm, 1.0);
  ring(30, 15.0 * mm, 5.5 * mm, 2.0);
  const CraterMetrics m = analyse_crater(s, BondState{}, basic_spec(), nullptr);
  EXPECT_FALSE(m.crater_found);  // flat bed: the grains are measured from the nominal centre
  ASSERT_EQ(m.projectile_grains, 86);
  // r bins of 2 x the mean projectile-grain diameter (2 mm): the 7.2-mm ring is in [6, 8).
  EXPECT_NEAR(m.hist_r.width, 2 * mm, 1e-15);
  EXPECT_NEAR(m.most_probable_radius, 7 * mm, 1e-12);
  EXPECT_EQ(m.hist_r.counts[3], 36);
  EXPECT_EQ(m.hist_r.counts[1], 20);
  EXPECT_EQ(m.hist_r.counts[7], 30);
  // Depth bins of one diameter (1 mm): 3.2 mm falls in [3, 4) mm.
  EXPECT_NEAR(m.hist_depth.width, 1 * mm, 1e-15);
  EXPECT_NEAR(m.most_probable_depth, 5.5 * mm, 1e-9);  // 50 grains at 5.5 mm
  int64_t total = 0;
  for (int64_t c : m.hist_depth.counts) total += c;
  EXPECT_EQ(total, 86);
  ASSERT_EQ(m.hist_theta.counts.size(), 36u);
  total = 0;
  for (int64_t c : m.hist_theta.counts) {
    EXPECT_GE(c, 1);
    total += c;
  }
  EXPECT_EQ(total, 86);
  ASSERT_EQ(m.hist_r_theta.counts.size(), static_cast<std::size_t>(m.hist_r_theta.nr * 36));
  total = 0;
  for (int64_t c : m.hist_r_theta.counts) total += c;
  EXPECT_EQ(total, 86);
  for (int it = 0; it < 36; ++it) EXPECT_EQ(m.hist_r_theta.counts[3 * 36 + it], 1);
  // Grains: r, theta and depth of each.
  for (const ProjectileGrain& g : m.grains) {
    EXPECT_GE(g.theta, 0.0);
    EXPECT_LT(g.theta, 360.0);
  }
  EXPECT_NEAR(m.grains[0].r, 7.2 * mm, 1e-12);
  EXPECT_NEAR(m.grains[0].theta, 5.0, 1e-9);
  EXPECT_NEAR(m.grains[0].depth, 3.2 * mm, 1e-12);
}

TEST(CraterAnalysis, PackingFractionOfASimpleCubicLattice) {
  // Touching spheres of 1 mm on a cubic lattice from the floor z = 0: phi = pi / 6.
  const double r = 0.5 * mm, R = 30 * mm;
  ParticleState s;
  for (int k = 0; k < 25; ++k)
    for (int j = 0; j < 60; ++j)
      for (int i = 0; i < 60; ++i)
        add_grain(s, {-R + (i + 0.5) * 2 * r, -R + (j + 0.5) * 2 * r, (k + 0.5) * 2 * r}, r, kFlagNone);
  CraterAnalysisSpec spec;
  spec.container_radius = R;
  spec.surface_z = 25 * mm;
  spec.bottom_height = 20 * mm;
  const CraterMetrics m = analyse_crater(s, BondState{}, spec, &s);
  EXPECT_NEAR(m.floor_z, 0.0, 1e-15);
  EXPECT_NEAR(m.packing_region_radius, R - 2 * r, 1e-15);
  EXPECT_NEAR(m.packing_after, kPi / 6, 1e-3);
  EXPECT_NEAR(m.packing_before, kPi / 6, 1e-3);
  EXPECT_NEAR(m.packing_change_percent, 0.0, 1e-12);
  // Half a layer of slab more: still exact for the slab (caps), so the fraction changes as the
  // lattice's own density profile does: the last half layer holds half of its spheres' volume.
  EXPECT_NEAR(packing_fraction(s, 0, 0, R - 2 * r, 0.0, 20.5 * mm), kPi / 6, 1e-3);
  // A region reaching above the surface (25 mm) gives no packing fraction at all.
  spec.bottom_height = 26 * mm;
  const CraterMetrics above = analyse_crater(s, BondState{}, spec, &s);
  EXPECT_TRUE(std::isnan(above.packing_after));
  EXPECT_TRUE(std::isnan(above.packing_before));
  EXPECT_TRUE(std::isnan(above.packing_change_percent));
}

TEST(CraterAnalysis, SphereVolumeInsideACylinder) {
  // A sphere of radius 0.3 crossing both the side of a cylinder of radius 0.4 and its floor.
  const double r = 0.3, xs = 0.35, zs = 0.1, R = 0.4, z0 = 0.0, height = 2.0;
  ParticleState s;
  add_grain(s, {xs, 0.0, zs}, r, kFlagNone);
  const double v = packing_fraction(s, 0, 0, R, z0, height) * kPi * R * R * height;
  // Reference: midpoint rule in z and x over the exact chord in y (the overlap of the sphere's and
  // the cylinder's chords), 2400 x 2400 points (the floor falls on a z-cell boundary).
  const int n = 2400;
  double ref = 0;
  const double hz = r / n * 2, hx = 2 * r / n;
  for (int k = 0; k < n; ++k) {
    const double z = zs - r + (k + 0.5) * hz;
    if (z < z0) continue;
    const double a2 = r * r - (z - zs) * (z - zs);
    for (int i = 0; i < n; ++i) {
      const double x = xs - r + (i + 0.5) * hx;
      const double c1 = a2 - (x - xs) * (x - xs), c2 = R * R - x * x;
      if (c1 > 0 && c2 > 0) ref += 2 * std::sqrt(std::min(c1, c2)) * hx * hz;
    }
  }
  EXPECT_NEAR(v, ref, 1e-4 * v);
  // A sphere centred on the side of a wide cylinder: just under half inside.
  ParticleState c;
  add_grain(c, {R, 0.0, 1.0}, 1e-3, kFlagNone);
  const double half = 0.5 * 4.0 / 3.0 * kPi * 1e-9;
  const double vc = packing_fraction(c, 0, 0, R, z0, height) * kPi * R * R * height;
  EXPECT_LT(vc, half);
  EXPECT_NEAR(vc, half, 1e-2 * half);
  // A sphere cut in half by the floor, well inside the cylinder: half its volume, exactly.
  ParticleState t;
  add_grain(t, {0.0, 0.0, 0.0}, 0.1, kFlagNone);
  EXPECT_NEAR(packing_fraction(t, 0, 0, 1.0, 0.0, 1.0) * kPi, 0.5 * 4.0 / 3.0 * kPi * 1e-3, 1e-15);
}

TEST(CraterAnalysis, JsonAndOutputFiles) {
  CraterShape c;
  ParticleState s = grid_bed(kContainer, kGrain, c, kSurface);
  for (int k = 0; k < 5; ++k)
    add_grain(s, {k * mm, 0, kSurface - 4 * mm}, kGrain, kFlagProjectile);
  BondState b;
  b.a = {s.id.back() - 1};
  b.b = {s.id.back()};
  b.broken_step = {-1};
  const CraterAnalysisSpec spec = basic_spec();
  const CraterMetrics m = analyse_crater(s, b, spec, nullptr);
  const nlohmann::json j = to_json(m);
  EXPECT_NEAR(j.at("diameter").get<double>(), 2 * c.a, m.cell);
  EXPECT_NEAR(j.at("penetration_depth").get<double>(), 4 * mm, 1e-12);
  EXPECT_DOUBLE_EQ(j.at("broken_bond_percent").get<double>(), 0.0);
  EXPECT_EQ(j.at("fragment_count").get<int>(), 4);
  EXPECT_TRUE(j.at("packing").at("before").is_null());  // NaN -> null
  EXPECT_TRUE(j.contains("sign_convention"));

  const std::string dir = (std::filesystem::temp_directory_path() /
                           ("odem_crater_test_" + std::to_string(::getpid())))
                              .string();
  write_crater_outputs(dir, m, topography(s, spec, true), topography(s, spec, false));
  auto head = [&](const std::string& name) {
    std::ifstream in(dir + "/" + name);
    std::string line;
    std::getline(in, line);
    return line;
  };
  EXPECT_EQ(head("topography_with_projectile.csv"), "x,y,elevation,y_paper");
  EXPECT_EQ(head("topography_bed_only.csv"), "x,y,elevation,y_paper");
  EXPECT_EQ(head("profile_x.csv"), "r,elevation_with,elevation_bed_only,y_paper_with,y_paper_bed_only");
  EXPECT_EQ(head("profile_y.csv"), "r,elevation_with,elevation_bed_only,y_paper_with,y_paper_bed_only");
  EXPECT_EQ(head("projectile_grains.csv"), "id,x,y,z,radius,r,theta_deg,depth");
  EXPECT_EQ(head("rim_points.csv"), "theta_deg,r,x,y,elevation,residual");
  EXPECT_EQ(head("fragments.csv"), "rank,size,x,y,z,r,theta_deg,depth");
  EXPECT_EQ(head("projectile_hist_r.csv"), "r_lo,r_hi,count");
  EXPECT_EQ(head("projectile_hist_theta.csv"), "theta_lo,theta_hi,count");
  EXPECT_EQ(head("projectile_hist_depth.csv"), "depth_lo,depth_hi,count");
  EXPECT_EQ(head("projectile_hist_r_theta.csv"), "r_lo,r_hi,theta_lo,theta_hi,count");
  std::ifstream js(dir + "/crater.json");
  const nlohmann::json back = nlohmann::json::parse(js);
  EXPECT_EQ(back.at("projectile_grains").get<int>(), 5);
  // The profile through the centre reaches the crater floor at r = 0 (paper's y: + depth).
  std::ifstream prof(dir + "/profile_x.csv");
  std::string line;
  std::getline(prof, line);
  double best = 1e9, y_at_best = 0;
  while (std::getline(prof, line)) {
    std::stringstream ss(line);
    std::string f[5];
    for (auto& x : f) std::getline(ss, x, ',');
    const double r = std::stod(f[0]);
    if (std::fabs(r) < best) best = std::fabs(r), y_at_best = std::stod(f[4]);
  }
  EXPECT_NEAR(y_at_best, c.d, 1 * mm);
  std::filesystem::remove_all(dir);
}

TEST(CraterAnalysis, RejectsABadSpec) {
  const ParticleState bed = grid_bed(kContainer, kGrain, [](double, double) { return 0.0; }, kSurface);
  CraterAnalysisSpec spec;
  EXPECT_THROW(analyse_crater(bed, BondState{}, spec, nullptr), InputError);  // no container radius
  spec = basic_spec();
  EXPECT_THROW(analyse_crater(ParticleState{}, BondState{}, spec, nullptr), InputError);
}

}  // namespace
}  // namespace odem
