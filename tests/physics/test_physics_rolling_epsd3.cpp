// Rolling model epsd3 (kernels/contact/rolling_epsd3.h, LIGGGHTS-PUBLIC 3.8
// src/rolling_model_epsd3.h): the elastic-plastic spring-dashpot of Ai, Chen, Rotter & Ooi,
// Powder Technol. 206 (2011) 269 (model C), k_r = k_rs k_n mu_r^2 R*^2, damping
// C_r = 2 eta_r sqrt(I_r k_r) while the spring is not fully mobilised.
//
// References:
//   - the torque law itself, written out by hand from the LIGGGHTS source (spring increment,
//     saturation at mu_r R* |F_n| with no dashpot there, dashpot below it) and its stored energy
//     |M_r|^2 / (2 k_r);
//   - rolling on a flat surface (Ai et al. 2011, sec. 2; as tests/physics/test_physics_rolling.cpp for
//     cdt and epsd2): once the spring saturates, a resisting torque mu_r R m g decelerates the
//     rolling sphere at a = 5/7 mu_r g, and the spring holds it at rest after it stops;
//   - the damping: rocking about the contact point without slip is a damped oscillator
//     I_r theta'' + C_r theta' + k_r theta = 0 with I_r = 7/5 m R^2 the moment of inertia about
//     that point, so eta_r is its damping ratio: successive maxima of w decay by
//     exp(-2 pi eta_r / sqrt(1 - eta_r^2)).
// This file's values: as tests/physics/test_physics_rolling.cpp (soft solid R = 5 mm, E = 1e8 Pa,
// mu = 0.5, mu_r = 0.1, e = 0.5, dt = 1e-5 s), k_rs = 2.25, eta_r = 0.1 or 0.3.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "kernels/contact/contact_models.h"
#include "physics/rolling_sphere.h"
#include "physics_helpers.h"

namespace odem::test {
namespace {

using namespace rolling;
constexpr double kStiffness = 2.25;

// The rolling sphere of tests/physics/rolling_sphere.h with epsd3: k_rs and the pair's eta_r.
SimulationConfig rolling_sphere(double v0, double eta_r) {
  SimulationConfig c = rolling::rolling_sphere(RollingModel::epsd3, v0);
  c.rolling_stiffness = kStiffness;
  for (MaterialPair& p : c.pairs) p.rolling_viscous_damping = eta_r;
  return c;
}

// The torque law against the LIGGGHTS formulas: from a zero spring under a constant rolling
// rate, each step adds -k_r omega_r dt and the torque is the spring minus C_r omega_r, until the
// spring reaches mu_r R* |F_n|; from then on the torque is the saturated spring alone. The
// twisting part of omega_rel is ignored. The stored energy is |M_r|^2 / (2 k_r).
TEST(RollingEpsd3, TorqueAndEnergyMatchTheLiggghtsFormulas) {
  PairInputs in{};
  in.e_star = 5e7;
  in.g_star = 2e7;
  in.restitution = 0.5;
  in.friction = 0.5;
  in.rolling_friction = kMuR;
  in.rolling_viscous_damping = 0.3;
  in.rolling_stiffness = kStiffness;
  const PairParams pp = PairParams::make(in);
  const double r_eff = kRadius, mr2 = 1.3e-3 * kRadius * kRadius, dt = 1e-5;
  const NormalForce f{0.0128, 7000.0, 12000.0, 0.0};
  const Vec3 n{0, 0, 1}, omega_rel{0, 2.0, 0.5};  // rolling part (0, 2, 0)
  const RollingContact c{n, omega_rel, f.fn / f.k_n, r_eff, mr2, f, kMuR};
  const double k_r = kStiffness * f.k_n * kMuR * kMuR * r_eff * r_eff;
  const double c_r = 0.3 * 2.0 * std::sqrt(1.4 * mr2 * k_r);
  const double m_max = kMuR * r_eff * f.fn;
  Vec3 spring{0, 0, 0};
  int saturated_at = -1;
  for (int k = 1; k <= 100; ++k) {
    const Vec3 m = Epsd3Rolling::torque(pp, c, dt, spring);
    const double elastic = k * dt * k_r * 2.0;  // |spring| before saturation
    if (elastic <= m_max) {
      EXPECT_NEAR(spring.y, -elastic, 1e-12 * m_max) << k;
      EXPECT_NEAR(m.y, -elastic - c_r * 2.0, 1e-12 * m_max) << k;
    } else {
      if (saturated_at < 0) saturated_at = k;
      EXPECT_NEAR(norm(spring), m_max, 1e-12 * m_max) << k;
      EXPECT_NEAR(m.y, -m_max, 1e-12 * m_max) << k;  // no dashpot at full mobilisation
    }
    EXPECT_EQ(m.x, 0.0);
    EXPECT_EQ(m.z, 0.0);
  }
  EXPECT_GT(saturated_at, 1);
  // Energy: the rolling term of the contact's elastic energy (hertz normal model's k_n).
  using Law = ModelPair<HertzNormal, Epsd3Rolling>;
  const double d = 2e-6;
  const double k_n = HertzNormal::stiffness(pp, d, r_eff, 0.0).k_n;
  const Vec3 roll{1e-5, -2e-5, 0.0}, none{0, 0, 0};
  const double rolling = contact_elastic_energy<Law>(d, r_eff, 0.0, pp, none, roll) -
                         contact_elastic_energy<Law>(d, r_eff, 0.0, pp, none, none);
  const double k_r_hertz = kStiffness * k_n * kMuR * kMuR * r_eff * r_eff;
  EXPECT_NEAR(rolling / (dot(roll, roll) / (2.0 * k_r_hertz)), 1.0, 1e-9);
}

// Rolling at 0.2 m/s: deceleration 5/7 mu_r g within 2 % (fitted over 0.02 s .. t_stop - 0.03 s),
// then at rest: speed below 1e-3 v0 and creep below 1 um over 0.1 s (as epsd2).
TEST(RollingEpsd3, DeceleratesAtFiveSeventhsMuRGAndStops) {
  const double v0 = 0.2, a_theory = 5.0 / 7.0 * kMuR * kGravity, t_stop = v0 / a_theory;
  Simulation sim(rolling_sphere(v0, 0.3));
  const Trace tr = roll(sim, t_stop + 0.15, 50);
  double n = 0, st = 0, sv = 0, stt = 0, stv = 0, v_rest = 0, x0 = 0, x1 = 0;
  const double t0 = t_stop + 0.05, t1 = t_stop + 0.15;
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    const double t = tr.t[k];
    if (t >= 0.02 && t <= t_stop - 0.03) {
      n += 1, st += t, sv += tr.v[k], stt += t * t, stv += t * tr.v[k];
    }
    if (t >= t0 && t <= t1) v_rest = std::max(v_rest, std::fabs(tr.v[k]));
    if (t <= t0) x0 = tr.x[k];
    if (t <= t1) x1 = tr.x[k];
  }
  const double a = -(n * stv - st * sv) / (n * stt - st * st);
  std::printf("[ rolling epsd3] deceleration %.5f m/s^2, 5/7 mu_r g = %.5f (ratio %.5f); after "
              "the stop max |v| %.3e m/s, drift %.3e m\n",
              a, a_theory, a / a_theory, v_rest, x1 - x0);
  EXPECT_NEAR(a / a_theory, 1.0, 0.02);
  EXPECT_LT(v_rest, 1e-3 * v0);
  EXPECT_LT(std::fabs(x1 - x0), 1e-6);
}

// The damping ratio of the rocking (w0 = 0.2 rad/s about the contact point: amplitude
// w0 / omega_n ~ 7e-4 rad, below the ~1.6e-3 rad at which the spring saturates): measured from
// the decay of successive maxima of w_y over the first three periods, against eta_r = 0.1 and
// 0.3 within 3 % of eta_r (measured 1.1 %: the tangential spring, 75 times stiffer, and the lever
// arm R - d/2 perturb it slightly); without the dashpot (eta_r = 0) the measured ratio is below
// 1e-3 (measured 2e-4).
double rocking_damping_ratio(double eta_r) {
  const double w0 = 0.2;
  Simulation sim(rolling_sphere(w0 * kRadius, eta_r));
  const Trace tr = roll(sim, 0.07, 1);
  std::vector<double> peaks;
  for (std::size_t k = 1; k + 1 < tr.w.size(); ++k)
    if (tr.w[k] > tr.w[k - 1] && tr.w[k] >= tr.w[k + 1] && tr.w[k] > 0.0) peaks.push_back(tr.w[k]);
  if (peaks.size() < 3) {
    ADD_FAILURE() << "fewer than 3 maxima of w_y";
    return 0.0;
  }
  const double delta = std::log(peaks[0] / peaks[2]) / 2.0;  // per period
  return delta / std::sqrt(4.0 * M_PI * M_PI + delta * delta);
}

TEST(RollingEpsd3, RockingDecaysWithTheDampingRatioEtaR) {
  for (double eta_r : {0.1, 0.3}) {
    const double zeta = rocking_damping_ratio(eta_r);
    std::printf("[ rolling epsd3] eta_r %.2f: measured damping ratio %.4f\n", eta_r, zeta);
    EXPECT_NEAR(zeta / eta_r, 1.0, 0.03) << eta_r;
  }
  const double undamped = rocking_damping_ratio(0.0);
  std::printf("[ rolling epsd3] eta_r 0: measured damping ratio %.2e\n", undamped);
  EXPECT_LT(std::fabs(undamped), 1e-3);
}

}  // namespace
}  // namespace odem::test
