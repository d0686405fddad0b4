#include "host/analysis/crater_analysis.h"

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <string>
#include <unordered_map>

#include "kernels/core/particle_flags.h"
#include "host/common/atomic_file.h"
#include "host/common/errors.h"

namespace odem {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool is_projectile(const ParticleState& s, std::size_t i) {
  return (s.flags[i] & kFlagProjectile) != 0;
}

void check_spec(const CraterAnalysisSpec& spec) {
  if (!(spec.container_radius > 0) || !std::isfinite(spec.container_radius))
    throw InputError("crater analysis: container_radius must be > 0");
  if (spec.cell < 0 || !std::isfinite(spec.cell))
    throw InputError("crater analysis: cell must be >= 0");
  if (!(spec.bottom_height > 0)) throw InputError("crater analysis: bottom_height must be > 0");
  if (spec.rays < 3) throw InputError("crater analysis: rays must be >= 3");
  if (spec.theta_bins < 1) throw InputError("crater analysis: theta_bins must be >= 1");
  if (spec.smooth_cells < 0) throw InputError("crater analysis: smooth_cells must be >= 0");
  if (!(spec.depression_fraction > 0 && spec.depression_fraction < 1))
    throw InputError("crater analysis: depression_fraction must be in (0, 1)");
}

// Azimuth in degrees, [0, 360).
double azimuth_deg(double dx, double dy) {
  double t = std::atan2(dy, dx) * 180.0 / kPi;
  if (t < 0) t += 360.0;
  if (t >= 360.0) t -= 360.0;
  return t;
}

// NaN-aware box mean of half-width k; cells that are NaN stay NaN.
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

// Union-find with path halving.
struct DisjointSets {
  std::vector<int64_t> parent, size;
  explicit DisjointSets(std::size_t n) : parent(n), size(n, 1) {
    std::iota(parent.begin(), parent.end(), int64_t{0});
  }
  int64_t find(int64_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(int64_t a, int64_t b) {
    a = find(a), b = find(b);
    if (a == b) return;
    if (size[a] < size[b]) std::swap(a, b);
    parent[b] = a;
    size[a] += size[b];
  }
};

struct CircleFit {
  double a = kNaN, b = kNaN, R = kNaN;
  bool ok = false;
};

// Algebraic (Kasa) fit: x^2 + y^2 + D x + E y + F = 0 in the least-squares sense, solved through
// its 3 x 3 normal equations (Cholesky, LDLT) in coordinates centred on the points' mean (well conditioned).
CircleFit kasa_fit(const std::vector<double>& x, const std::vector<double>& y) {
  CircleFit c;
  const std::size_t n = x.size();
  if (n < 3) return c;
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < n; ++i) mx += x[i], my += y[i];
  mx /= n, my /= n;
  Eigen::Matrix3d AtA = Eigen::Matrix3d::Zero();
  Eigen::Vector3d Atb = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d row(x[i] - mx, y[i] - my, 1.0);
    const double rhs = -(row(0) * row(0) + row(1) * row(1));
    AtA += row * row.transpose();
    Atb += rhs * row;
  }
  const Eigen::Vector3d p = AtA.ldlt().solve(Atb);
  if (!p.allFinite()) return c;
  const double a = -0.5 * p(0), b = -0.5 * p(1);
  const double R2 = a * a + b * b - p(2);
  if (!(R2 > 0) || !std::isfinite(R2)) return c;
  c.a = a + mx;
  c.b = b + my;
  c.R = std::sqrt(R2);
  c.ok = true;
  return c;
}

// Geometric refinement: Gauss-Newton on sum (|p_i - c| - R)^2 (normal equations, 3 x 3).
CircleFit geometric_fit(const std::vector<double>& x, const std::vector<double>& y, CircleFit c) {
  const std::size_t n = x.size();
  if (!c.ok || n < 3) return c;
  const CircleFit start = c;
  for (int it = 0; it < 50; ++it) {
    Eigen::Matrix3d JtJ = Eigen::Matrix3d::Zero();
    Eigen::Vector3d Jtr = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < n; ++i) {
      const double dx = x[i] - c.a, dy = y[i] - c.b, d = std::hypot(dx, dy);
      if (d == 0) return start;
      const Eigen::Vector3d J(-dx / d, -dy / d, -1.0);
      JtJ += J * J.transpose();
      Jtr += (d - c.R) * J;
    }
    const Eigen::Vector3d step = JtJ.ldlt().solve(-Jtr);
    if (!step.allFinite()) return start;
    c.a += step(0);
    c.b += step(1);
    c.R += step(2);
    if (step.norm() < 1e-12 * std::max(1e-3, std::fabs(c.R))) break;
  }
  c.ok = c.R > 0 && std::isfinite(c.R);
  return c.ok ? c : start;
}

double fit_rms(const std::vector<double>& x, const std::vector<double>& y, const CircleFit& c) {
  double s = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double r = std::hypot(x[i] - c.a, y[i] - c.b) - c.R;
    s += r * r;
  }
  return x.empty() ? kNaN : std::sqrt(s / x.size());
}

Histogram1D histogram(const std::vector<double>& v, double lo, double width, std::size_t bins) {
  Histogram1D h;
  h.lo = lo;
  h.width = width;
  h.counts.assign(bins, 0);
  for (double x : v) {
    long k = static_cast<long>(std::floor((x - lo) / width));
    k = std::clamp(k, 0L, static_cast<long>(bins) - 1);
    ++h.counts[k];
  }
  return h;
}

double mode_of(const Histogram1D& h) {
  if (h.counts.empty()) return kNaN;
  const auto it = std::max_element(h.counts.begin(), h.counts.end());  // first of the ties
  if (*it == 0) return kNaN;
  return h.centre(static_cast<std::size_t>(it - h.counts.begin()));
}

double median(std::vector<double> v) {
  if (v.empty()) return kNaN;
  const std::size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + m, v.end());
  double med = v[m];
  if (v.size() % 2 == 0) med = 0.5 * (med + *std::max_element(v.begin(), v.begin() + m));
  return med;
}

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
  check_spec(spec);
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

CraterMetrics analyse_crater(const ParticleState& final_state, const BondState& bonds,
                             const CraterAnalysisSpec& spec, const ParticleState* before_impact) {
  check_spec(spec);
  if (final_state.size() == 0) throw InputError("crater analysis: empty particle state");
  CraterMetrics m;
  m.surface_z = spec.surface_z;
  m.container_radius = spec.container_radius;
  m.nominal_center = spec.center;
  m.metrics_include_projectile = spec.metrics_include_projectile;
  m.cell = resolve_cell(final_state, spec);
  CraterAnalysisSpec sp = spec;
  sp.cell = m.cell;
  const double R = spec.container_radius;
  const double search_radius = spec.search_radius > 0 ? spec.search_radius : 0.5 * R;
  const double rim_search = spec.rim_search_radius > 0 ? spec.rim_search_radius : 0.9 * R;

  // ---- Maps, centre and depth ----------------------------------------------------------------
  const TopographyMap with = topography(final_state, sp, true);
  const TopographyMap without = topography(final_state, sp, false);
  const TopographyMap& M = spec.metrics_include_projectile ? with : without;
  const TopographyMap S = smooth(M, spec.smooth_cells);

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

  // ---- Rim crest along rays, circle fit ------------------------------------------------------
  if (m.crater_found) {
    const double dr = 0.25 * m.cell;
    const int steps = static_cast<int>(std::floor(rim_search / dr));
    for (int k = 0; k < spec.rays; ++k) {
      const double theta = 360.0 * k / spec.rays;
      const double c = std::cos(theta * kPi / 180.0), s = std::sin(theta * kPi / 180.0);
      std::vector<double> prof(steps + 1, kNaN);
      for (int q = 0; q <= steps; ++q) prof[q] = S.sample(cx + q * dr * c, cy + q * dr * s);
      int qlow = -1;
      for (int q = 0; q <= steps && q * dr <= search_radius; ++q)
        if (!std::isnan(prof[q]) && (qlow < 0 || prof[q] < prof[qlow])) qlow = q;
      if (qlow < 0) continue;
      int qmax = -1;
      for (int q = qlow + 1; q <= steps; ++q)
        if (!std::isnan(prof[q]) && (qmax < 0 || prof[q] > prof[qmax])) qmax = q;
      if (qmax < 0 || qmax == steps || std::isnan(prof[qmax + 1]) || !(prof[qmax] > prof[qlow]))
        continue;  // no crest: still rising where the ray ends
      // Smoothing moves the crest of an asymmetric rim (steep inside, gentle outside) outwards:
      // the crest is the highest point of the unsmoothed map within one cell of the smoothed
      // crest, refined between samples by a parabola through its neighbours.
      const int win = static_cast<int>(std::lround(m.cell / dr));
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
      RimPoint p;
      p.theta = theta;
      p.r = rq * dr;
      p.x = cx + p.r * c;
      p.y = cy + p.r * s;
      p.elevation = M.sample(p.x, p.y);
      m.rim.push_back(p);
    }
  }
  if (m.rim.size() >= 3) {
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
  } else {
    m.diameter_method = "none";
  }

  // Depth: lowest elevation inside the rim (within the search radius if there is no rim).
  {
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

  // ---- Projectile grains ---------------------------------------------------------------------
  std::unordered_map<int64_t, int64_t> proj_index;  // global id -> index in m.grains
  {
    std::vector<std::size_t> order;
    for (std::size_t i = 0; i < final_state.size(); ++i)
      if (is_projectile(final_state, i)) order.push_back(i);
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return final_state.id[a] < final_state.id[b]; });
    double w = 0;
    Vec3 com{0, 0, 0};
    for (std::size_t i : order) {
      ProjectileGrain g;
      g.id = final_state.id[i];
      g.position = final_state.position[i];
      g.radius = final_state.radius[i];
      g.r = std::hypot(g.position.x - cx, g.position.y - cy);
      g.theta = azimuth_deg(g.position.x - cx, g.position.y - cy);
      g.depth = spec.surface_z - g.position.z;
      proj_index[g.id] = static_cast<int64_t>(m.grains.size());
      m.grains.push_back(g);
      const double wi = g.radius * g.radius * g.radius;
      w += wi;
      com += wi * g.position;
    }
    m.projectile_grains = static_cast<int64_t>(m.grains.size());
    if (!m.grains.empty()) {
      m.projectile_com = (1.0 / w) * com;
      m.penetration_depth = spec.surface_z - m.projectile_com.z;
      m.deepest_grain_depth = -std::numeric_limits<double>::infinity();
      m.deepest_grain_bottom_depth = m.deepest_grain_depth;
      for (const ProjectileGrain& g : m.grains) {
        m.deepest_grain_depth = std::max(m.deepest_grain_depth, g.depth);
        m.deepest_grain_bottom_depth = std::max(m.deepest_grain_bottom_depth, g.depth + g.radius);
      }
    }
  }

  // ---- Bonds and fragments -------------------------------------------------------------------
  m.bonds = static_cast<int64_t>(bonds.size());
  m.broken_bonds = static_cast<int64_t>(bonds.broken());
  if (m.bonds > 0) m.broken_bond_percent = 100.0 * m.broken_bonds / m.bonds;
  if (!m.grains.empty()) {
    DisjointSets ds(m.grains.size());
    for (std::size_t k = 0; k < bonds.size(); ++k) {
      if (k < bonds.broken_step.size() && bonds.broken_step[k] >= 0) continue;
      const auto ia = proj_index.find(bonds.a[k]), ib = proj_index.find(bonds.b[k]);
      if (ia == proj_index.end() || ib == proj_index.end()) continue;
      ds.unite(ia->second, ib->second);
    }
    std::unordered_map<int64_t, std::size_t> root_to_fragment;
    std::vector<double> wsum;
    for (std::size_t i = 0; i < m.grains.size(); ++i) {
      const int64_t root = ds.find(static_cast<int64_t>(i));
      auto [it, fresh] = root_to_fragment.emplace(root, m.fragments.size());
      if (fresh) m.fragments.emplace_back(), wsum.push_back(0.0);
      Fragment& f = m.fragments[it->second];
      const ProjectileGrain& g = m.grains[i];
      const double wi = g.radius * g.radius * g.radius;
      ++f.size;
      f.com += wi * g.position;
      wsum[it->second] += wi;
    }
    for (std::size_t k = 0; k < m.fragments.size(); ++k) {
      Fragment& f = m.fragments[k];
      f.com = (1.0 / wsum[k]) * f.com;
      f.r = std::hypot(f.com.x - cx, f.com.y - cy);
      f.theta = azimuth_deg(f.com.x - cx, f.com.y - cy);
      f.depth = spec.surface_z - f.com.z;
    }
    std::sort(m.fragments.begin(), m.fragments.end(), [](const Fragment& a, const Fragment& b) {
      if (a.size != b.size) return a.size > b.size;
      return a.com.z < b.com.z;
    });
    m.fragment_count = static_cast<int64_t>(m.fragments.size());
    m.largest_fragment = m.fragments.front().size;
    m.largest_fragment_fraction = static_cast<double>(m.largest_fragment) / m.projectile_grains;
    for (const Fragment& f : m.fragments) m.single_grains += f.size == 1;
  }

  // ---- Distributions of the projectile grains ------------------------------------------------
  if (!m.grains.empty()) {
    double mean_d = 0;
    std::vector<double> rs, ts, ds;
    for (const ProjectileGrain& g : m.grains) {
      mean_d += 2 * g.radius;
      rs.push_back(g.r);
      ts.push_back(g.theta);
      ds.push_back(g.depth);
    }
    mean_d /= m.grains.size();
    const double rbin = spec.r_bin > 0 ? spec.r_bin : 2 * mean_d;
    const double dbin = spec.depth_bin > 0 ? spec.depth_bin : mean_d;
    const double tbin = 360.0 / spec.theta_bins;
    const double rtop = std::max(R, *std::max_element(rs.begin(), rs.end()));
    const std::size_t nr = std::max<std::size_t>(1, static_cast<std::size_t>(std::floor(rtop / rbin)) + 1);
    m.hist_r = histogram(rs, 0.0, rbin, nr);
    m.hist_theta = histogram(ts, 0.0, tbin, spec.theta_bins);
    const double dlo = std::floor(*std::min_element(ds.begin(), ds.end()) / dbin) * dbin;
    const double dhi = *std::max_element(ds.begin(), ds.end());
    const std::size_t nd = static_cast<std::size_t>(std::floor((dhi - dlo) / dbin)) + 1;
    m.hist_depth = histogram(ds, dlo, dbin, nd);
    Histogram2D& h2 = m.hist_r_theta;
    h2.r_lo = 0;
    h2.r_width = rbin;
    h2.theta_lo = 0;
    h2.theta_width = tbin;
    h2.nr = static_cast<int>(nr);
    h2.ntheta = spec.theta_bins;
    h2.counts.assign(nr * spec.theta_bins, 0);
    for (const ProjectileGrain& g : m.grains) {
      const long ir = std::clamp(static_cast<long>(std::floor(g.r / rbin)), 0L, static_cast<long>(nr) - 1);
      const long it = std::clamp(static_cast<long>(std::floor(g.theta / tbin)), 0L,
                                 static_cast<long>(spec.theta_bins) - 1);
      ++h2.counts[ir * spec.theta_bins + it];
    }
    m.most_probable_radius = mode_of(m.hist_r);
    m.most_probable_depth = mode_of(m.hist_depth);
  }

  // ---- Packing fraction of the bottom cylinder -----------------------------------------------
  {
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
    m.packing_region_radius = R - margin;
    // A region reaching above the undisturbed surface would count the crater as "packing":
    // no value then (null in summary.json).
    if (floor_z + spec.bottom_height > spec.surface_z) return m;
    m.packing_after = packing_fraction(final_state, spec.center.x, spec.center.y,
                                       m.packing_region_radius, floor_z, spec.bottom_height);
    if (before_impact) {
      m.packing_before = packing_fraction(*before_impact, spec.center.x, spec.center.y,
                                          m.packing_region_radius, floor_z, spec.bottom_height);
      if (m.packing_before > 0)
        m.packing_change_percent = 100.0 * (m.packing_after - m.packing_before) / m.packing_before;
    }
  }
  return m;
}

// ---- Output ------------------------------------------------------------------------------------

namespace {

nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }
nlohmann::json xy(double x, double y) { return nlohmann::json::array({num(x), num(y)}); }
nlohmann::json xyz(Vec3 v) { return nlohmann::json::array({num(v.x), num(v.y), num(v.z)}); }

std::string fmt(double v) {
  if (std::isnan(v)) return "nan";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

class Csv {
 public:
  explicit Csv(const std::string& header) : text_(header + "\n") {}
  Csv& operator<<(double v) { return cell(fmt(v)); }
  Csv& operator<<(int64_t v) { return cell(std::to_string(v)); }
  Csv& end() {
    text_ += '\n';
    first_ = true;
    return *this;
  }
  const std::string& text() const { return text_; }

 private:
  Csv& cell(const std::string& s) {
    if (!first_) text_ += ',';
    text_ += s;
    first_ = false;
    return *this;
  }
  std::string text_;
  bool first_ = true;
};

std::string topography_csv(const TopographyMap& t) {
  Csv c("x,y,elevation,y_paper");
  for (int j = 0; j < t.ny; ++j)
    for (int i = 0; i < t.nx; ++i) {
      const double e = t.at(i, j);
      if (std::isnan(e)) continue;
      (c << t.cx(i) << t.cy(j) << e << -e).end();
    }
  return c.text();
}

std::string hist_csv(const Histogram1D& h, const std::string& name) {
  Csv c(name + "_lo," + name + "_hi,count");
  for (std::size_t k = 0; k < h.counts.size(); ++k)
    (c << h.lo + k * h.width << h.lo + (k + 1) * h.width << h.counts[k]).end();
  return c.text();
}

}  // namespace

nlohmann::json to_json(const CraterMetrics& m) {
  nlohmann::json rim = nlohmann::json::array();
  nlohmann::json frags = nlohmann::json::array();
  for (std::size_t k = 0; k < m.fragments.size() && k < 10; ++k) {
    const Fragment& f = m.fragments[k];
    frags.push_back({{"size", f.size}, {"center_of_mass", xyz(f.com)}, {"r", num(f.r)},
                     {"theta_deg", num(f.theta)}, {"depth", num(f.depth)}});
  }
  return {
      {"sign_convention",
       "z up in odem; every depth is the paper's y (pointing down, 0 at the undisturbed surface, "
       "> 0 below it); heights and elevations are z-up (> 0 above the surface)"},
      {"surface_z", num(m.surface_z)},
      {"cell", num(m.cell)},
      {"container_radius", num(m.container_radius)},
      {"nominal_center", xy(m.nominal_center.x, m.nominal_center.y)},
      {"metrics_include_projectile", m.metrics_include_projectile},
      {"crater_found", m.crater_found},
      {"center", xy(m.center_x, m.center_y)},
      {"lowest_point", xy(m.lowest_x, m.lowest_y)},
      {"depth", num(m.depth)},
      {"depth_bed_only", num(m.depth_bed_only)},
      {"depth_at_center", num(m.depth_at_center)},
      {"rim_height", num(m.rim_height)},
      {"rim_height_mean", num(m.rim_height_mean)},
      {"diameter", num(m.diameter)},
      {"diameter_method", m.diameter_method},
      {"fit_diameter", num(m.fit_diameter)},
      {"fit_rms", num(m.fit_rms)},
      {"fit_points", m.fit_points},
      {"rim_points", m.rim.size()},
      {"fit_center", xy(m.fit_center_x, m.fit_center_y)},
      {"equivalent_diameter", num(m.equivalent_diameter)},
      {"depression_equivalent_diameter", num(m.depression_equivalent_diameter)},
      {"asymmetry", num(m.asymmetry)},
      {"projectile_grains", m.projectile_grains},
      {"projectile_center_of_mass", xyz(m.projectile_com)},
      {"penetration_depth", num(m.penetration_depth)},
      {"deepest_grain_depth", num(m.deepest_grain_depth)},
      {"deepest_grain_bottom_depth", num(m.deepest_grain_bottom_depth)},
      {"bonds", m.bonds},
      {"broken_bonds", m.broken_bonds},
      {"broken_bond_percent", num(m.broken_bond_percent)},
      {"fragment_count", m.fragment_count},
      {"largest_fragment", m.largest_fragment},
      {"largest_fragment_fraction", num(m.largest_fragment_fraction)},
      {"single_grains", m.single_grains},
      {"largest_fragments", frags},
      {"most_probable_radius", num(m.most_probable_radius)},
      {"r_bin", m.hist_r.counts.empty() ? nlohmann::json() : num(m.hist_r.width)},
      {"most_probable_depth", num(m.most_probable_depth)},
      {"depth_bin", m.hist_depth.counts.empty() ? nlohmann::json() : num(m.hist_depth.width)},
      {"theta_bin_deg", m.hist_theta.counts.empty() ? nlohmann::json() : num(m.hist_theta.width)},
      {"packing",
       {{"floor_z", num(m.floor_z)},
        {"height", num(m.bottom_height)},
        {"radius", num(m.packing_region_radius)},
        {"before", num(m.packing_before)},
        {"after", num(m.packing_after)},
        {"change_percent", num(m.packing_change_percent)}}},
  };
}

void write_crater_outputs(const std::string& dir, const CraterMetrics& m, const TopographyMap& with,
                          const TopographyMap& without) {
  ensure_directory(dir);
  auto put = [&](const std::string& name, const std::string& text) {
    write_file_atomically(dir + "/" + name, text);
  };
  put("crater.json", to_json(m).dump(2) + "\n");
  put("topography_with_projectile.csv", topography_csv(with));
  put("topography_bed_only.csv", topography_csv(without));

  const double cx = std::isnan(m.center_x) ? m.nominal_center.x : m.center_x;
  const double cy = std::isnan(m.center_y) ? m.nominal_center.y : m.center_y;
  for (int axis = 0; axis < 2; ++axis) {
    const CraterProfile pw = profile(with, cx, cy, axis), pb = profile(without, cx, cy, axis);
    Csv c("r,elevation_with,elevation_bed_only,y_paper_with,y_paper_bed_only");
    for (std::size_t k = 0; k < pw.s.size(); ++k) {
      const double eb = k < pb.elevation.size() ? pb.elevation[k] : kNaN;
      (c << pw.s[k] << pw.elevation[k] << eb << -pw.elevation[k] << -eb).end();
    }
    put(axis == 0 ? "profile_x.csv" : "profile_y.csv", c.text());
  }

  {
    Csv c("theta_deg,r,x,y,elevation,residual");
    for (const RimPoint& p : m.rim) (c << p.theta << p.r << p.x << p.y << p.elevation << p.residual).end();
    put("rim_points.csv", c.text());
  }
  {
    Csv c("id,x,y,z,radius,r,theta_deg,depth");
    for (const ProjectileGrain& g : m.grains)
      (c << g.id << g.position.x << g.position.y << g.position.z << g.radius << g.r << g.theta << g.depth)
          .end();
    put("projectile_grains.csv", c.text());
  }
  {
    Csv c("rank,size,x,y,z,r,theta_deg,depth");
    for (std::size_t k = 0; k < m.fragments.size(); ++k) {
      const Fragment& f = m.fragments[k];
      (c << static_cast<int64_t>(k + 1) << f.size << f.com.x << f.com.y << f.com.z << f.r << f.theta
         << f.depth)
          .end();
    }
    put("fragments.csv", c.text());
  }
  put("projectile_hist_r.csv", hist_csv(m.hist_r, "r"));
  put("projectile_hist_theta.csv", hist_csv(m.hist_theta, "theta"));
  put("projectile_hist_depth.csv", hist_csv(m.hist_depth, "depth"));
  {
    const Histogram2D& h = m.hist_r_theta;
    Csv c("r_lo,r_hi,theta_lo,theta_hi,count");
    for (int ir = 0; ir < h.nr; ++ir)
      for (int it = 0; it < h.ntheta; ++it)
        (c << h.r_lo + ir * h.r_width << h.r_lo + (ir + 1) * h.r_width << h.theta_lo + it * h.theta_width
           << h.theta_lo + (it + 1) * h.theta_width
           << h.counts[static_cast<std::size_t>(ir) * h.ntheta + it])
            .end();
    put("projectile_hist_r_theta.csv", c.text());
  }
}

}  // namespace odem
