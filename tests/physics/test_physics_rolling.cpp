// Rolling resistance (kernels/contact/rolling_cdt.h, rolling_epsd2.h, rolling_none.h): a sphere
// rolling on a plane wall.
//
// Reference (rolling without slip; e.g. Ai, Chen, Rotter & Ooi, Powder Technol. 206 (2011) 269,
// sec. 2 and the "rolling on a flat surface" test): a resisting torque of constant magnitude
// M_r = mu_r R* F_n (R* = R for a wall, F_n = m g at rest on the plane) dissipates at the rate
// M_r w = mu_r R m g v / R, and the kinetic energy of rolling is (1/2 m + 1/2 I / R^2) v^2 =
// 7/10 m v^2, so  d/dt (7/10 m v^2) = -mu_r m g v  gives the constant deceleration
//     a = 5/7 mu_r g.
// (The engine's lever arm c = R - d/2 changes this by O(d/R) ~ 4e-4 here.) Both the constant
// directional torque (cdt) and the elastic-plastic spring (epsd2, which saturates at M_r after a
// rotation M_r / k_r ~ 1e-5 rad) give it. Asserted within 2 % on a least-squares slope of v(t)
// over the steady part of the rolling.
//
// This file's values: sphere R = 5 mm, E = 1e8 Pa, nu = 0.3, rho = 2500 kg/m^3 (a soft solid, so
// that dt = 1e-5 s resolves the contact: ~200 steps per tangential oscillation period), plane of
// the same material, mu = 0.5, mu_r = 0.1, e = 0.5, g = 9.81 m/s^2, initial speed 0.2 m/s
// (a = 0.7007 m/s^2: stops after 0.285 s).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "physics/rolling_sphere.h"
#include "physics_helpers.h"

namespace odem::test {
namespace {

using namespace rolling;
constexpr double kSpeed = 0.2;

SimulationConfig rolling_sphere(RollingModel model) { return rolling::rolling_sphere(model, kSpeed); }

// The contact-point slip v_x - R w_y of each sample.
std::vector<double> slip(const Trace& tr) {
  std::vector<double> s(tr.v.size());
  for (std::size_t k = 0; k < s.size(); ++k) s[k] = tr.v[k] - kRadius * tr.w[k];
  return s;
}

// Least-squares slope of v(t) over t in [t0, t1].
double fitted_slope(const Trace& tr, double t0, double t1) {
  double n = 0, st = 0, sv = 0, stt = 0, stv = 0;
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    if (tr.t[k] < t0 || tr.t[k] > t1) continue;
    n += 1;
    st += tr.t[k];
    sv += tr.v[k];
    stt += tr.t[k] * tr.t[k];
    stv += tr.t[k] * tr.v[k];
  }
  return (n * stv - st * sv) / (n * stt - st * st);
}

double max_abs_over(const std::vector<double>& y, const Trace& tr, double t0, double t1) {
  double m = 0.0;
  for (std::size_t k = 0; k < tr.t.size(); ++k)
    if (tr.t[k] >= t0 && tr.t[k] <= t1) m = std::max(m, std::fabs(y[k]));
  return m;
}

const double kDeceleration = 5.0 / 7.0 * kMuR * kGravity;
const double kStopTime = kSpeed / kDeceleration;

// Deceleration a = 5/7 mu_r g, fitted over 0.02 s .. t_stop - 0.03 s (after the start-up
// transient of the tangential spring, before the stop), within 2 %; the sphere rolls without
// slipping (|v - R w| < 1 % of v0: friction 0.5 is far above the 2/7 mu_r needed).
void check_deceleration(RollingModel model, const char* name, const Trace& tr) {
  const double a = -fitted_slope(tr, 0.02, kStopTime - 0.03);
  std::printf("[ rolling %-5s] fitted deceleration %.5f m/s^2, 5/7 mu_r g = %.5f  (ratio %.5f)\n",
              name, a, kDeceleration, a / kDeceleration);
  EXPECT_NEAR(a / kDeceleration, 1.0, 0.02) << name;
  EXPECT_LT(max_abs_over(slip(tr), tr, 0.0, kStopTime - 0.03), 0.01 * kSpeed) << name;
  (void)model;
}

TEST(Rolling, CdtDeceleratesAtFiveSeventhsMuRG) {
  const Stopwatch w;
  Simulation sim(rolling_sphere(RollingModel::cdt));
  const Trace tr = roll(sim, kStopTime - 0.02, 50);
  check_deceleration(RollingModel::cdt, "cdt", tr);
  std::printf("[ rolling cdt  ] %.2f s wall\n", w.seconds());
}

// epsd2 also comes to rest and stays there: its spring holds the sphere (|M_r| <= mu_r R F_n
// elastically), so after the stop the speed stays below 1e-3 v0 (the residual rocking of the
// spring-held sphere) and the position creeps by less than 1 um over 0.1 s (a creeping cdt-like
// model would move at ~1e-3 v0 * 0.1 s = 20 um).
TEST(Rolling, Epsd2DeceleratesAtFiveSeventhsMuRGAndStops) {
  const Stopwatch w;
  Simulation sim(rolling_sphere(RollingModel::epsd2));
  const Trace tr = roll(sim, kStopTime + 0.15, 50);
  check_deceleration(RollingModel::epsd2, "epsd2", tr);
  const double t0 = kStopTime + 0.05, t1 = kStopTime + 0.15;
  const double v_rest = max_abs_over(tr.v, tr, t0, t1);
  double x0 = 0, x1 = 0;
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    if (tr.t[k] <= t0) x0 = tr.x[k];
    if (tr.t[k] <= t1) x1 = tr.x[k];
  }
  std::printf(
      "[ rolling epsd2] after the stop: max |v| %.3e m/s, drift over %.2f s %.3e m; "
      "rolled %.5f m (theory v0^2/(2a) = %.5f m); %.2f s wall\n",
      v_rest, t1 - t0, x1 - x0, x1 - tr.x[0], kSpeed * kSpeed / (2 * kDeceleration), w.seconds());
  EXPECT_LT(v_rest, 1e-3 * kSpeed);
  EXPECT_LT(std::fabs(x1 - x0), 1e-6);
}

// No rolling resistance: the sphere keeps rolling, v constant to 1e-3 over 0.1 s (nothing
// dissipates: no slip, no normal motion; e only damps what does not happen).
TEST(Rolling, NoneKeepsRolling) {
  Simulation sim(rolling_sphere(RollingModel::none));
  const Trace tr = roll(sim, 0.1, 50);
  double dv = 0.0;
  for (double v : tr.v) dv = std::max(dv, std::fabs(v - kSpeed));
  std::printf("[ rolling none ] max |v - v0| over 0.1 s: %.3e m/s\n", dv);
  EXPECT_LT(dv, 1e-3 * kSpeed);
}

}  // namespace
}  // namespace odem::test
