// The crater (crater analysis, host/analysis/crater_steps.h), on the topography map with the
// projectile grains (or the bed-only map), smoothed by a box of smooth_cells:
//   - centre: the centroid of the depression, the 4-connected cells below depression_fraction x
//     the lowest smoothed elevation, connected to the lowest cell within the search radius and
//     weighted by how far each lies below that level;
//   - rim crest: along each of `rays` rays from the centre, the highest point beyond the lowest,
//     taken on the unsmoothed map within one cell of the smoothed crest (parabolic refinement);
//   - diameter D_c: 2 R of the circle fitted to the crest points (host/analysis/circle_fit.h,
//     one pass of outlier rejection), or sqrt(4 A / pi) of the crest polygon when the crest
//     radii differ by more than asymmetry_limit;
//   - depth: -(lowest elevation) inside the crest (paper's y, > 0 below the surface).
// Defined in cases/README.md, "Crater analysis" (Carvalho, Lima & Franklin, PRE 108, 054904).
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "host/analysis/circle_fit.h"
#include "host/analysis/crater_steps.h"

namespace odem::crater {
namespace {

// Crest radius at azimuth theta (degrees) by linear interpolation between the rim points
// (sorted by theta, periodic).
double crest_radius_at(const std::vector<RimPoint>& rim, double theta) {
  const std::size_t n = rim.size();
  if (n == 0) return kNaN;
  if (n == 1) return rim[0].r;
  std::size_t k = 0;
  while (k < n && rim[k].theta <= theta) ++k;
  const RimPoint& hi = rim[k % n];
  const RimPoint& lo = rim[(k + n - 1) % n];
  double t0 = lo.theta, t1 = hi.theta;
  double t = theta;
  if (t1 <= t0) t1 += 360.0;
  if (t < t0) t += 360.0;
  const double w = (t1 > t0) ? (t - t0) / (t1 - t0) : 0.0;
  return lo.r + w * (hi.r - lo.r);
}

// The crest point on the ray at azimuth theta (degrees) from (cx, cy), sampled every dr for
// `steps` steps: false where the ray finds no crest.
bool crest_on_ray(const TopographyMap& M, const TopographyMap& S, double cx, double cy,
                  double theta, double dr, int steps, double search_radius, double cell,
                  RimPoint& p) {
  const double c = std::cos(theta * kPi / 180.0), s = std::sin(theta * kPi / 180.0);
  std::vector<double> prof(steps + 1, kNaN);
  for (int q = 0; q <= steps; ++q) prof[q] = S.sample(cx + q * dr * c, cy + q * dr * s);
  int qlow = -1;
  for (int q = 0; q <= steps && q * dr <= search_radius; ++q)
    if (!std::isnan(prof[q]) && (qlow < 0 || prof[q] < prof[qlow])) qlow = q;
  if (qlow < 0) return false;
  int qmax = -1;
  for (int q = qlow + 1; q <= steps; ++q)
    if (!std::isnan(prof[q]) && (qmax < 0 || prof[q] > prof[qmax])) qmax = q;
  if (qmax < 0 || qmax == steps || std::isnan(prof[qmax + 1]) || !(prof[qmax] > prof[qlow]))
    return false;  // no crest: still rising where the ray ends
  // Smoothing moves the crest of an asymmetric rim (steep inside, gentle outside) outwards:
  // the crest is the highest point of the unsmoothed map within one cell of the smoothed
  // crest, refined between samples by a parabola through its neighbours.
  const int win = static_cast<int>(std::lround(cell / dr));
  const int qa = std::max(qlow + 1, qmax - win), qb = std::min(steps, qmax + win);
  std::vector<double> raw(steps + 1, kNaN);
  for (int q = std::max(0, qa - 1); q <= std::min(steps, qb + 1); ++q)
    raw[q] = M.sample(cx + q * dr * c, cy + q * dr * s);
  int qr = -1;
  for (int q = qa; q <= qb; ++q)
    if (!std::isnan(raw[q]) && (qr < 0 || raw[q] > raw[qr])) qr = q;
  if (qr < 0) qr = qmax;
  double rq = qr;
  if (qr > 0 && qr < steps && !std::isnan(raw[qr - 1]) && !std::isnan(raw[qr + 1])) {
    const double f0 = raw[qr - 1], f1 = raw[qr], f2 = raw[qr + 1];
    const double den = f0 - 2 * f1 + f2;
    if (den < 0) rq += std::clamp(0.5 * (f0 - f2) / den, -0.5, 0.5);
  }
  p.theta = theta;
  p.r = rq * dr;
  p.x = cx + p.r * c;
  p.y = cy + p.r * s;
  p.elevation = M.sample(p.x, p.y);
  return true;
}

// The circle fitted to the rim crest points, refined when spec.geometric_refine, with one pass
// of outlier rejection; sets m.fit_* and the residual of every rim point.
CircleFit fit_rim_circle(const CraterAnalysisSpec& spec, CraterMetrics& m) {
  std::vector<double> xs, ys;
  for (const RimPoint& p : m.rim) xs.push_back(p.x), ys.push_back(p.y);
  auto fit = [&](const std::vector<double>& x, const std::vector<double>& y) {
    CircleFit f = kasa_fit(x, y);
    if (spec.geometric_refine) f = geometric_fit(x, y, f);
    return f;
  };
  CircleFit f = fit(xs, ys);
  if (f.ok) {
    // One pass of outlier rejection (a ray that jumped to an ejecta pile or a fragment).
    const double rms = fit_rms(xs, ys, f);
    const double cut = std::max(3.0 * rms, m.cell);
    std::vector<double> x2, y2;
    for (std::size_t i = 0; i < xs.size(); ++i)
      if (std::fabs(std::hypot(xs[i] - f.a, ys[i] - f.b) - f.R) <= cut)
        x2.push_back(xs[i]), y2.push_back(ys[i]);
    if (x2.size() < xs.size() && x2.size() >= std::max<std::size_t>(3, xs.size() / 2)) {
      const CircleFit f2 = fit(x2, y2);
      if (f2.ok) f = f2, xs = x2, ys = y2;
    }
  }
  if (f.ok) {
    m.fit_center_x = f.a;
    m.fit_center_y = f.b;
    m.fit_diameter = 2 * f.R;
    m.fit_rms = fit_rms(xs, ys, f);
    m.fit_points = static_cast<int>(xs.size());
    for (RimPoint& p : m.rim) p.residual = std::hypot(p.x - f.a, p.y - f.b) - f.R;
  }
  return f;
}

}  // namespace

void find_crater_centre(const TopographyMap& S, const CraterAnalysisSpec& spec,
                        const CraterSearch& search, CraterMetrics& m) {
  const double search_radius = search.search_radius;
  int imin = -1, jmin = -1;
  double emin = std::numeric_limits<double>::infinity();
  for (int j = 0; j < S.ny; ++j)
    for (int i = 0; i < S.nx; ++i) {
      const double e = S.at(i, j);
      if (std::isnan(e)) continue;
      if (std::hypot(S.cx(i) - spec.center.x, S.cy(j) - spec.center.y) > search_radius) continue;
      if (e < emin) emin = e, imin = i, jmin = j;
    }
  double cx = spec.center.x, cy = spec.center.y;
  m.crater_found = imin >= 0 && emin < -0.25 * m.cell;
  if (m.crater_found) {
    m.lowest_x = S.cx(imin);
    m.lowest_y = S.cy(jmin);
    // The depression: 4-connected cells below depression_fraction x emin, from the lowest cell;
    // centre = centroid weighted by how far each cell lies below that level.
    const double thr = spec.depression_fraction * emin;
    std::vector<char> seen(S.elevation.size(), 0);
    std::vector<std::pair<int, int>> stack = {{imin, jmin}};
    seen[static_cast<std::size_t>(jmin) * S.nx + imin] = 1;
    double sw = 0, sx = 0, sy = 0;
    while (!stack.empty()) {
      const auto [i, j] = stack.back();
      stack.pop_back();
      const double w = thr - S.at(i, j);
      sw += w, sx += w * S.cx(i), sy += w * S.cy(j);
      const int di[4] = {1, -1, 0, 0}, dj[4] = {0, 0, 1, -1};
      for (int k = 0; k < 4; ++k) {
        const int ii = i + di[k], jj = j + dj[k];
        if (ii < 0 || jj < 0 || ii >= S.nx || jj >= S.ny) continue;
        const std::size_t c = static_cast<std::size_t>(jj) * S.nx + ii;
        if (seen[c] || !(S.elevation[c] < thr)) continue;
        seen[c] = 1;
        stack.push_back({ii, jj});
      }
    }
    if (sw > 0) cx = sx / sw, cy = sy / sw;
  }
  m.center_x = cx;
  m.center_y = cy;
}

std::vector<RimPoint> rim_crest_points(const TopographyMap& M, const TopographyMap& S,
                                       const CraterAnalysisSpec& spec, const CraterSearch& search,
                                       const CraterMetrics& m) {
  std::vector<RimPoint> rim;
  if (!m.crater_found) return rim;
  const double cx = m.center_x, cy = m.center_y;
  const double dr = 0.25 * m.cell;
  const int steps = static_cast<int>(std::floor(search.rim_search / dr));
  for (int k = 0; k < spec.rays; ++k) {
    const double theta = 360.0 * k / spec.rays;
    RimPoint p;
    if (crest_on_ray(M, S, cx, cy, theta, dr, steps, search.search_radius, m.cell, p))
      rim.push_back(p);
  }
  return rim;
}

void measure_rim(const CraterAnalysisSpec& spec, CraterMetrics& m) {
  if (m.rim.size() < 3) {
    m.diameter_method = "none";
    return;
  }
  const double cx = m.center_x, cy = m.center_y;
  const CircleFit f = fit_rim_circle(spec, m);
  // Region inside the crest polygon (star-shaped about the centre).
  double area = 0, rmin = std::numeric_limits<double>::infinity(), rmax = 0;
  for (std::size_t i = 0; i < m.rim.size(); ++i) {
    const RimPoint& a = m.rim[i];
    const RimPoint& b = m.rim[(i + 1) % m.rim.size()];
    area += 0.5 * ((a.x - cx) * (b.y - cy) - (b.x - cx) * (a.y - cy));
    rmin = std::min(rmin, a.r);
    rmax = std::max(rmax, a.r);
  }
  m.equivalent_diameter = std::sqrt(4 * std::fabs(area) / kPi);
  m.asymmetry = rmin > 0 ? rmax / rmin : kNaN;
  m.rim_height = -std::numeric_limits<double>::infinity();
  double hs = 0;
  int hn = 0;
  for (const RimPoint& p : m.rim)
    if (!std::isnan(p.elevation)) m.rim_height = std::max(m.rim_height, p.elevation), hs += p.elevation, ++hn;
  if (hn == 0) m.rim_height = kNaN;
  m.rim_height_mean = hn ? hs / hn : kNaN;
  if (f.ok && m.asymmetry <= spec.asymmetry_limit) {
    m.diameter = m.fit_diameter;
    m.diameter_method = "circle_fit";
  } else {
    m.diameter = m.equivalent_diameter;
    m.diameter_method = "equivalent";
  }
}

// Depth: lowest elevation inside the rim (within the search radius if there is no rim).
void measure_depth(const TopographyMap& M, const TopographyMap& without,
                   const CraterSearch& search, CraterMetrics& m) {
  const double cx = m.center_x, cy = m.center_y;
  const double search_radius = search.search_radius;
  double low = std::numeric_limits<double>::infinity(), low_bed = low;
  int below = 0;
  for (int j = 0; j < M.ny; ++j)
    for (int i = 0; i < M.nx; ++i) {
      const double dx = M.cx(i) - cx, dy = M.cy(j) - cy, d = std::hypot(dx, dy);
      bool inside;
      if (m.rim.size() >= 3)
        inside = d <= crest_radius_at(m.rim, azimuth_deg(dx, dy));
      else
        inside = d <= search_radius;
      if (!inside) continue;
      const double e = M.at(i, j), eb = without.at(i, j);
      if (!std::isnan(e)) {
        low = std::min(low, e);
        below += e < 0;
      }
      if (!std::isnan(eb)) low_bed = std::min(low_bed, eb);
    }
  if (std::isfinite(low)) m.depth = -low;
  if (std::isfinite(low_bed)) m.depth_bed_only = -low_bed;
  if (m.rim.size() >= 3)
    m.depression_equivalent_diameter = std::sqrt(4 * below * m.cell * m.cell / kPi);
  m.depth_at_center = -M.sample(cx, cy);
}

}  // namespace odem::crater
