// The wall neighbour list's test (kernels/core/walls.h, wall_within_reach) against the exact contact
// test (wall_distance and overlap): the list (kernels/neighbor/wall_list.h) holds only the walls this test
// keeps, so it must never drop a wall that a sphere touches after moving by up to the margin,
// also within a few ulps of touching; and it must drop the grains well inside a cylinder (else
// the list saves nothing). Reference: the exact test.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <algorithm>
#include <random>

#include "kernels/core/walls.h"

namespace odem {
namespace {

bool touches_exactly(const Wall& w, Vec3 x, double r) {
  double dist;
  Vec3 n;
  return wall_distance(w, x, dist, n) && dist < r;
}

Wall cylinder(double z_min, double z_max) {
  Wall w{};
  w.type = kWallCylinder;
  w.cx = 0.001;
  w.cy = -0.002;
  w.radius = 0.02;
  w.z_min = z_min;
  w.z_max = z_max;
  return w;
}

Wall plane() {
  Wall w{};
  w.type = kWallPlane;
  w.point = {0.0, 0.0, 0.003};
  const double s = 1.0 / std::sqrt(1.0 + 0.04 + 0.09);
  w.normal = {0.2 * s, -0.3 * s, s};
  return w;
}

// Spheres whose surface is within a few ulps of the wall (both sides), and others anywhere; each
// tested where it is (margin 0) and from a point up to `margin` away (the list's use).
TEST(WallReach, NeverRulesOutASphereThatTouchesWithinTheMargin) {
  const double inf = std::numeric_limits<double>::infinity();
  const Wall walls[] = {cylinder(-inf, inf), cylinder(0.0, 0.01), plane()};
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  long touching = 0, ruled_out = 0, tested = 0;
  for (const Wall& w : walls) {
    for (int k = 0; k < 200000; ++k) {
      const double r = 1e-4 + 2e-3 * unit(rng);
      const double phi = 2.0 * M_PI * unit(rng);
      const double z = -0.002 + 0.014 * unit(rng);
      // gap: from -2r to +2r, half the samples within 8 ulps of zero
      double gap = (unit(rng) - 0.5) * 4.0 * r;
      if (k % 2 == 0) gap = std::ldexp(unit(rng) - 0.5, -48) * r;
      Vec3 x;
      if (w.type == kWallCylinder) {
        const double rho = w.radius - r - gap;
        x = {w.cx + rho * std::cos(phi), w.cy + rho * std::sin(phi), z};
      } else {
        const Vec3 t{std::cos(phi), std::sin(phi), 0.0};
        x = w.point + (r + gap) * w.normal + 0.01 * (t - dot(t, w.normal) * w.normal);
      }
      const bool exact = touches_exactly(w, x, r);
      const bool may = wall_within_reach(w, x, r, 0.0);
      ++tested;
      touching += exact;
      ruled_out += !may;
      ASSERT_TRUE(!exact || may) << "a touching sphere was ruled out: r " << r << " gap " << gap;
      if (w.type == kWallPlane) {
        ASSERT_EQ(exact, may) << "with no margin the plane test is the exact one";
      }
      // The same sphere seen from a point within the margin (any direction, up to the margin):
      // the list built there must hold the wall.
      const double margin = 2e-4;
      const Vec3 dir{unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5};
      const Vec3 from = x + (margin * unit(rng) / std::max(norm(dir), 1e-3)) * dir;
      if (norm(from - x) <= margin) {
        ASSERT_TRUE(!exact || wall_within_reach(w, from, r, margin))
            << "a sphere touching within the margin was ruled out: r " << r << " gap " << gap;
      }
    }
  }
  EXPECT_GT(touching, tested / 4);   // the samples do test the borderline
  EXPECT_GT(ruled_out, tested / 4);
}

TEST(WallReach, RulesOutGrainsInsideACylinderAndOutsideItsHeight) {
  const Wall w = cylinder(0.0, 0.01);
  const double r = 0.001, m = 2e-4;
  EXPECT_FALSE(wall_within_reach(w, {w.cx, w.cy, 0.005}, r, m));                  // on the axis
  EXPECT_FALSE(wall_within_reach(w, {w.cx + 0.019 - 1e-9, w.cy, 0.005}, r, 0.0));  // 1 nm clear
  EXPECT_TRUE(wall_within_reach(w, {w.cx + 0.019 - 1e-9, w.cy, 0.005}, r, m));     // within m
  EXPECT_FALSE(wall_within_reach(w, {w.cx + 0.0185, w.cy, 0.005}, r, m));         // 0.3 mm clear
  EXPECT_TRUE(wall_within_reach(w, {w.cx + 0.0195, w.cy, 0.005}, r, 0.0));        // overlapping
  EXPECT_FALSE(wall_within_reach(w, {w.cx + 0.0195, w.cy, 0.0101}, r, 0.0));      // above z_max
  EXPECT_TRUE(wall_within_reach(w, {w.cx + 0.0195, w.cy, 0.0101}, r, m));         // within m of it
  EXPECT_FALSE(wall_within_reach(w, {w.cx + 0.0195, w.cy, 0.0103}, r, m));
  // A grain wider than the cylinder's radius is never ruled out by the radial test.
  EXPECT_TRUE(wall_within_reach(w, {w.cx, w.cy, 0.005}, 0.03, 0.0));
  // A plane: within r + m of its signed distance, including behind it.
  const Wall p = plane();
  EXPECT_TRUE(wall_within_reach(p, p.point + (r + 0.9 * m) * p.normal, r, m));
  EXPECT_FALSE(wall_within_reach(p, p.point + (r + 1.1 * m) * p.normal, r, m));
  EXPECT_TRUE(wall_within_reach(p, p.point - r * p.normal, r, m));
}

}  // namespace
}  // namespace odem
