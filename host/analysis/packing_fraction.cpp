// The packing fraction of the bottom of the bed (crater analysis, host/analysis/crater_steps.h):
// the volume of solid inside a cylinder about the container axis, floor_z <= z <= floor_z + h,
// over the cylinder's volume. Each sphere's part inside the slab is exact (spherical caps,
// V = pi (r^2 t - t^3 / 3) between heights); a sphere crossing the cylinder's side adds the
// circle-circle lens areas of its horizontal slices integrated over its height by 16-point
// Gauss-Legendre quadrature (in phi, t = r sin(phi), split at the kinks of the lens area).
// Defined in cases/README.md, "Crater analysis" (Carvalho, Lima & Franklin, PRE 108, 054904).
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "host/analysis/crater_steps.h"

namespace odem {

using crater::kNaN;
using crater::kPi;

namespace {

// Volume of a sphere of radius r centred at 0 between heights t1 < t2 (clipped to [-r, r]).
double slab_volume(double r, double t1, double t2) {
  t1 = std::max(t1, -r);
  t2 = std::min(t2, r);
  if (t2 <= t1) return 0.0;
  auto f = [r](double t) { return r * r * t - t * t * t / 3.0; };
  return kPi * (f(t2) - f(t1));
}

// Area of the intersection of a disk of radius a with a disk of radius b at centre distance d.
double lens_area(double a, double b, double d) {
  if (a <= 0 || b <= 0) return 0.0;
  if (d >= a + b) return 0.0;
  if (d <= std::fabs(b - a)) {
    const double m = std::min(a, b);
    return kPi * m * m;
  }
  const double ca = std::clamp((d * d + a * a - b * b) / (2 * d * a), -1.0, 1.0);
  const double cb = std::clamp((d * d + b * b - a * a) / (2 * d * b), -1.0, 1.0);
  const double k = (-d + a + b) * (d + a - b) * (d - a + b) * (d + a + b);
  const double area = a * a * std::acos(ca) + b * b * std::acos(cb) - 0.5 * std::sqrt(std::max(0.0, k));
  const double m = std::min(a, b);
  return std::clamp(area, 0.0, kPi * m * m);  // round-off when one disk is much the larger
}

// 16-point Gauss-Legendre nodes and weights on [-1, 1].
constexpr std::array<double, 8> kGLx = {0.0950125098376374, 0.2816035507792589, 0.4580167776572274,
                                        0.6178762444026438, 0.7554044083550030, 0.8656312023878318,
                                        0.9445750230732326, 0.9894009349916499};
constexpr std::array<double, 8> kGLw = {0.1894506104550685, 0.1826034150449236, 0.1691565193950025,
                                        0.1495959888165767, 0.1246289712555339, 0.0951585116824928,
                                        0.0622535239386479, 0.0271524594117541};

template <class F>
double gauss_legendre(F f, double a, double b) {
  if (b <= a) return 0.0;
  const double h = 0.5 * (b - a), c = 0.5 * (a + b);
  double s = 0;
  for (std::size_t k = 0; k < kGLx.size(); ++k) s += kGLw[k] * (f(c - h * kGLx[k]) + f(c + h * kGLx[k]));
  return s * h;
}

// Volume of the sphere (centre at horizontal distance rho from the axis, height zc, radius r)
// inside the cylinder of radius R, zlo <= z <= zhi.
double sphere_in_cylinder(double rho, double zc, double r, double R, double zlo, double zhi) {
  if (rho - r >= R) return 0.0;
  if (rho + r <= R) return slab_volume(r, zlo - zc, zhi - zc);
  // t = r sin(phi): the slice radius is r cos(phi), dt = r cos(phi) dphi (smooth integrand).
  const double t1 = std::max(zlo - zc, -r), t2 = std::min(zhi - zc, r);
  if (t2 <= t1) return 0.0;
  const double p1 = std::asin(std::clamp(t1 / r, -1.0, 1.0));
  const double p2 = std::asin(std::clamp(t2 / r, -1.0, 1.0));
  auto f = [&](double phi) {
    const double a = r * std::cos(phi);
    return lens_area(a, R, rho) * a;
  };
  // Split where the slice becomes entirely inside or outside (kinks of the lens area).
  std::vector<double> cuts = {p1, p2};
  const double g = std::fabs(R - rho);
  if (g < r) {
    const double pk = std::acos(g / r);
    for (double c : {-pk, pk})
      if (c > p1 && c < p2) cuts.push_back(c);
  }
  std::sort(cuts.begin(), cuts.end());
  double v = 0;
  for (std::size_t k = 0; k + 1 < cuts.size(); ++k) v += gauss_legendre(f, cuts[k], cuts[k + 1]);
  return v;
}

}  // namespace

double packing_fraction(const ParticleState& state, double ax, double ay, double radius,
                        double floor_z, double height) {
  if (!(radius > 0) || !(height > 0)) return kNaN;
  const double zhi = floor_z + height;
  double v = 0;
  for (std::size_t i = 0; i < state.size(); ++i) {
    const Vec3 p = state.position[i];
    const double r = state.radius[i];
    if (p.z + r <= floor_z || p.z - r >= zhi) continue;
    v += sphere_in_cylinder(std::hypot(p.x - ax, p.y - ay), p.z, r, radius, floor_z, zhi);
  }
  return v / (kPi * radius * radius * height);
}

void crater::measure_packing(const ParticleState& final_state, const ParticleState* before_impact,
                             const CraterAnalysisSpec& spec, CraterMetrics& m) {
  const ParticleState& ref = before_impact && before_impact->size() > 0 ? *before_impact : final_state;
  double floor_z = spec.floor_z;
  if (std::isnan(floor_z)) {
    floor_z = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < ref.size(); ++i)
      floor_z = std::min(floor_z, ref.position[i].z - ref.radius[i]);
  }
  double margin = spec.wall_margin;
  if (!(margin > 0)) {
    margin = 0;
    for (double r : final_state.radius) margin = std::max(margin, 2 * r);
    if (before_impact)
      for (double r : before_impact->radius) margin = std::max(margin, 2 * r);
  }
  m.floor_z = floor_z;
  m.bottom_height = spec.bottom_height;
  m.packing_region_radius = spec.container_radius - margin;
  // A region reaching above the undisturbed surface would count the crater as "packing":
  // no value then (null in summary.json).
  if (floor_z + spec.bottom_height > spec.surface_z) return;
  m.packing_after = packing_fraction(final_state, spec.center.x, spec.center.y,
                                     m.packing_region_radius, floor_z, spec.bottom_height);
  if (before_impact) {
    m.packing_before = packing_fraction(*before_impact, spec.center.x, spec.center.y,
                                        m.packing_region_radius, floor_z, spec.bottom_height);
    if (m.packing_before > 0)
      m.packing_change_percent = 100.0 * (m.packing_after - m.packing_before) / m.packing_before;
  }
}

}  // namespace odem
