// Circle fits to the rim crest points: see host/analysis/circle_fit.h.
#include "host/analysis/circle_fit.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

namespace odem::crater {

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

}  // namespace odem::crater
