// The bed surface (crater analysis, host/analysis/crater_steps.h): the topography map — the
// top z + r of the highest grain whose centre lies in each cell, minus the undisturbed surface
// height — its NaN-aware box smoothing, bilinear sampling and vertical profiles, and the
// undisturbed surface height itself (median of the cell tops within 0.8 R of the axis). Defined
// in cases/README.md, "Crater analysis" (after Carvalho, Lima & Franklin, PRE 108, 054904, 2023).
#include <algorithm>
#include <cmath>
#include <vector>

#include "host/analysis/crater_steps.h"
#include "host/common/errors.h"

namespace odem {
namespace crater {

TopographyMap smooth(const TopographyMap& m, int k) {
  if (k <= 0) return m;
  TopographyMap s = m;
  for (int j = 0; j < m.ny; ++j)
    for (int i = 0; i < m.nx; ++i) {
      if (std::isnan(m.at(i, j))) continue;
      double sum = 0;
      int n = 0;
      for (int jj = std::max(0, j - k); jj <= std::min(m.ny - 1, j + k); ++jj)
        for (int ii = std::max(0, i - k); ii <= std::min(m.nx - 1, i + k); ++ii) {
          const double v = m.at(ii, jj);
          if (!std::isnan(v)) sum += v, ++n;
        }
      s.elevation[static_cast<std::size_t>(j) * m.nx + i] = sum / n;
    }
  return s;
}


}  // namespace crater

using crater::is_projectile;
using crater::kNaN;

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return kNaN;
  const std::size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + m, v.end());
  double med = v[m];
  if (v.size() % 2 == 0) med = 0.5 * (med + *std::max_element(v.begin(), v.begin() + m));
  return med;
}


}  // namespace

double TopographyMap::sample(double x, double y) const {
  if (nx == 0 || ny == 0) return kNaN;
  const double fx = (x - x0) / cell - 0.5, fy = (y - y0) / cell - 0.5;
  const int i0 = static_cast<int>(std::floor(fx)), j0 = static_cast<int>(std::floor(fy));
  const double wx = fx - i0, wy = fy - j0;
  double s = 0, w = 0;
  for (int dj = 0; dj <= 1; ++dj)
    for (int di = 0; di <= 1; ++di) {
      const int i = i0 + di, j = j0 + dj;
      if (i < 0 || j < 0 || i >= nx || j >= ny) continue;
      const double v = at(i, j);
      if (std::isnan(v)) continue;
      const double wk = (di ? wx : 1 - wx) * (dj ? wy : 1 - wy);
      s += wk * v;
      w += wk;
    }
  return w > 0 ? s / w : kNaN;
}

double resolve_cell(const ParticleState& state, const CraterAnalysisSpec& spec) {
  if (spec.cell > 0) return spec.cell;
  double sum = 0, sum_all = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < state.size(); ++i) {
    sum_all += state.radius[i];
    if (!is_projectile(state, i)) sum += state.radius[i], ++n;
  }
  if (state.size() == 0) throw InputError("crater analysis: empty particle state");
  const double mean_r = n > 0 ? sum / n : sum_all / state.size();
  if (!(mean_r > 0)) throw InputError("crater analysis: grains have no size");
  return 4.0 * mean_r;  // 2 x mean diameter
}

TopographyMap topography(const ParticleState& state, const CraterAnalysisSpec& spec,
                         bool include_projectile) {
  crater::check_spec(spec);
  TopographyMap m;
  m.cell = resolve_cell(state, spec);
  const double L = spec.container_radius;
  m.x0 = spec.center.x - L;
  m.y0 = spec.center.y - L;
  m.nx = m.ny = std::max(1, static_cast<int>(std::ceil(2 * L / m.cell - 1e-9)));
  m.elevation.assign(static_cast<std::size_t>(m.nx) * m.ny, -std::numeric_limits<double>::infinity());
  for (std::size_t p = 0; p < state.size(); ++p) {
    if (!include_projectile && is_projectile(state, p)) continue;
    // Bed grains still in flight (ejecta) are not the surface; projectile grains always count
    // (a spinning projectile at rest on the bed has fast grains).
    if (!is_projectile(state, p) && norm(state.velocity[p]) > spec.resting_speed) continue;
    const Vec3 x = state.position[p];
    const int i = static_cast<int>(std::floor((x.x - m.x0) / m.cell));
    const int j = static_cast<int>(std::floor((x.y - m.y0) / m.cell));
    if (i < 0 || j < 0 || i >= m.nx || j >= m.ny) continue;
    double& e = m.elevation[static_cast<std::size_t>(j) * m.nx + i];
    e = std::max(e, x.z + state.radius[p]);
  }
  for (int j = 0; j < m.ny; ++j)
    for (int i = 0; i < m.nx; ++i) {
      double& e = m.elevation[static_cast<std::size_t>(j) * m.nx + i];
      const bool inside = std::hypot(m.cx(i) - spec.center.x, m.cy(j) - spec.center.y) <= L;
      e = (inside && std::isfinite(e)) ? e - spec.surface_z : kNaN;
    }
  return m;
}

double free_surface_height(const ParticleState& bed, const CraterAnalysisSpec& spec) {
  CraterAnalysisSpec s = spec;
  s.surface_z = 0;
  const TopographyMap m = topography(bed, s, false);
  std::vector<double> tops;
  for (int j = 0; j < m.ny; ++j)
    for (int i = 0; i < m.nx; ++i)
      if (!std::isnan(m.at(i, j)) &&
          std::hypot(m.cx(i) - spec.center.x, m.cy(j) - spec.center.y) <= 0.8 * spec.container_radius)
        tops.push_back(m.at(i, j));
  return median(tops);
}

CraterProfile profile(const TopographyMap& map, double xc, double yc, int axis) {
  CraterProfile p;
  const int n = axis == 0 ? map.nx : map.ny;
  for (int k = 0; k < n; ++k) {
    const double x = axis == 0 ? map.cx(k) : xc;
    const double y = axis == 0 ? yc : map.cy(k);
    p.s.push_back(axis == 0 ? x - xc : y - yc);
    p.elevation.push_back(map.sample(x, y));
  }
  return p;
}
}  // namespace odem
