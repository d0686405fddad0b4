// Wall geometry: an infinite plane, and the inside of a vertical (z-axis) cylinder, optionally
// bounded in z. A wall acts like a particle of infinite radius and mass of its own material, with
// the same Hertz-Mindlin and rolling laws (R* = r_i, m* = m_i).
#pragma once
#include "vec3.h"

ODEM_DEVICE_BEGIN
namespace odem {

enum WallType : int { kWallPlane = 0, kWallCylinder = 1 };

struct Wall {
  int type;
  int material;
  Vec3 point;    // plane: a point on it
  Vec3 normal;   // plane: unit normal pointing to the side where particles are
  double cx, cy; // cylinder: axis through (cx, cy), along z
  double radius; // cylinder radius
  double z_min, z_max;  // cylinder extent along z (may be infinite)
};

// Distance from the particle centre to the wall surface along the contact normal, and that
// normal (unit, from the wall towards the particle). Returns false when no contact is possible
// (outside the cylinder's z range, or exactly on the axis).
inline bool wall_distance(const Wall& w, Vec3 x, double& distance, Vec3& normal) {
  if (w.type == kWallPlane) {
    distance = dot(x - w.point, w.normal);
    normal = w.normal;
    return true;
  }
  if (x.z < w.z_min || x.z > w.z_max) return false;
  const double dx = x.x - w.cx, dy = x.y - w.cy;
  const double rho = std::sqrt(dx * dx + dy * dy);
  if (rho == 0.0) return false;
  distance = w.radius - rho;
  normal = Vec3{-dx / rho, -dy / rho, 0.0};
  return true;
}

// A quick test before wall_distance: false when the wall certainly does not touch a sphere of
// radius r at x. For a plane it is wall_distance's own test; for a cylinder it needs no square
// root or division (rho^2 well below (R - r)^2: the margin leaves the borderline cases to the
// exact test), so skipping the walls it rules out changes no result.
inline bool wall_may_touch(const Wall& w, Vec3 x, double r) {
  if (w.type == kWallPlane) return dot(x - w.point, w.normal) < r;
  if (x.z < w.z_min || x.z > w.z_max) return false;
  const double dx = x.x - w.cx, dy = x.y - w.cy, inner = w.radius - r;
  return !(inner > 0.0 && dx * dx + dy * dy < (1.0 - 1e-12) * inner * inner);
}

}  // namespace odem
ODEM_DEVICE_END
