// The linear spring-dashpot normal model `hooke` (kernels/contact/normal_hooke.h), as LIGGGHTS'
// `model hooke` (LIGGGHTS-PUBLIC 3.8, src/normal_model_hooke.h), with the shared tangential
// history, checked as Chung & Ooi check a contact model ("Benchmark tests for verifying discrete
// element modelling codes at particle impact level", Granular Matter 13 (2011) 643-656).
//
// References:
//   - the damped linear oscillator m* d'' + gamma_n d' + k_n d = 0 (any mechanics text; the
//     LIGGGHTS damping is chosen from it): contact time t_c = pi / omega,
//     omega = sqrt(k_n/m* - (gamma_n/(2 m*))^2), restitution exp(-gamma_n t_c/(2 m*)) = e, both
//     independent of the impact speed; with e = 1 the largest overlap is v sqrt(m*/k_n), which
//     at v = V (the characteristic velocity) is Hertz's d_max (the point of LIGGGHTS' k_n);
//   - the rigid-body impulse theory of an oblique impact in gross sliding (Maw, Barber &
//     Fawcett, Wear 38 (1976) 101; Chung & Ooi Test 4): v_t' = v_t - mu (1+e) v_n,
//     w' = 5/2 mu (1+e) v_n / R;
//   - hand formulas for the stored energy 1/2 k_n d^2 + 1/2 k_t |xi|^2 and the dt check's
//     contact time (host/engine/timestep_check.h).
// Material: the alumina sphere (R = 2.5 mm) of Chung & Ooi Tests 3-4 on their rigid plane.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "host/engine/timestep_check.h"
#include "kernels/contact/contact_models.h"
#include "physics_helpers.h"

namespace odem::test {
namespace {

constexpr double kRadius = 0.0025;

// LIGGGHTS' k_n and gamma_n written out again from normal_model_hooke.h.
struct Linear {
  double k_n, gamma_n, omega, contact_time;
};

Linear linear_oscillator(const Effective& e, double restitution, double char_vel) {
  Linear l;
  const double sr = std::sqrt(e.r_eff);
  l.k_n = 16.0 / 15.0 * sr * e.e_star *
          std::pow(15.0 * e.m_eff * char_vel * char_vel / (16.0 * sr * e.e_star), 0.2);
  const double ln_e = std::log(restitution);
  l.gamma_n = restitution < 1.0
                  ? std::sqrt(4.0 * e.m_eff * l.k_n / (1.0 + (M_PI / ln_e) * (M_PI / ln_e)))
                  : 0.0;
  const double decay = l.gamma_n / (2.0 * e.m_eff);
  l.omega = std::sqrt(l.k_n / e.m_eff - decay * decay);
  l.contact_time = M_PI / l.omega;
  return l;
}

SimulationConfig hooke_on_plane(const ContactLaw& law, Vec3 v, double char_vel, double dt) {
  SpherePlane s;
  s.sphere = alumina();
  s.plane = rigid(s.sphere.poisson_ratio);
  s.radius = kRadius;
  s.law = law;
  s.velocity = v;
  s.dt = dt;
  s.gap = 5.5 * (-v.z) * dt;
  SimulationConfig c = sphere_plane_scene(s);
  c.normal = NormalModel::hooke;
  c.characteristic_velocity = char_vel;
  return c;
}

struct Impact {
  double contact_time = 0.0, max_overlap = 0.0;
  Vec3 v, w;  // after separation
};

// Stepped until the sphere leaves the plane; contact start and end interpolated linearly
// between the steps that bracket the zero crossings of the overlap.
Impact run_impact(const SimulationConfig& c) {
  const ScopedThreads one_thread(1);
  Simulation sim(c);
  Impact r;
  const double dt = c.dt;
  auto overlap = [&](const ParticleState& p) { return kRadius - p.position[0].z; };
  double prev = overlap(sim.download({0})), t_start = -1.0;
  for (long k = 0; k < 1000000; ++k) {
    sim.advance(1);
    const ParticleState s = sim.download({0});
    const double o = overlap(s), t = sim.time();
    if (o > 0.0) {
      if (prev <= 0.0) t_start = t - dt * o / (o - prev);
      r.max_overlap = std::max(r.max_overlap, o);
    } else if (prev > 0.0 && t_start >= 0.0) {
      r.contact_time = (t - dt * (-o) / (prev - o)) - t_start;
      r.v = s.velocity[0];
      r.w = s.angular_velocity[0];
      return r;
    }
    prev = o;
  }
  ADD_FAILURE() << "no separation";
  return r;
}

Effective sphere_on_rigid_plane() {
  return effective(alumina(), kRadius, rigid(alumina().poisson_ratio), 0.0);
}

// Normal impacts (Chung & Ooi Test 3 set-up, speeds 0.39 and 3.9 m/s, V = 3.9 m/s), 1000 steps
// per contact: the measured restitution is the input e and the contact time pi/omega, both at
// every speed. Tolerances: 2e-3 on e (velocity Verlet evaluates the dashpot with half-step
// velocities, an O(dt/t_c) error; measured <= 3.6e-4), 1e-3 on t_c (measured <= 3.3e-4).
TEST(Hooke, NormalImpactRestitutionAndContactTime) {
  const Effective eff = sphere_on_rigid_plane();
  const double char_vel = 3.9;
  for (double e : {0.5, 0.8, 0.98}) {
    const Linear l = linear_oscillator(eff, e, char_vel);
    const double dt = l.contact_time / 1000.0;
    for (double v0 : {0.39, 3.9}) {
      const Impact r = run_impact(hooke_on_plane({e, 0.0, 0.0}, {0, 0, -v0}, char_vel, dt));
      const double e_measured = r.v.z / v0;
      std::printf("[ hooke ] e %.2f  v %.2f m/s  e_measured %.6f  t_c %.6e s (pi/omega %.6e)\n",
                  e, v0, e_measured, r.contact_time, l.contact_time);
      EXPECT_NEAR(e_measured, e, 2e-3) << "e " << e << " v " << v0;
      EXPECT_NEAR(r.contact_time / l.contact_time, 1.0, 1e-3) << "e " << e << " v " << v0;
    }
  }
}

// Elastic impact (e = 1) at the characteristic velocity: the largest overlap is V sqrt(m*/k_n),
// which LIGGGHTS' k_n makes equal to Hertz's d_max at that speed (Johnson 1985, helpers:
// hertz_impact). Within 0.5 % (sampling of the maximum at 1000 steps per contact).
TEST(Hooke, ElasticImpactAtCharacteristicVelocityReachesHertzOverlap) {
  const Effective eff = sphere_on_rigid_plane();
  const double v0 = 3.9;
  const Linear l = linear_oscillator(eff, 1.0, v0);
  const Impact r = run_impact(hooke_on_plane({1.0, 0.0, 0.0}, {0, 0, -v0}, v0,
                                             l.contact_time / 1000.0));
  const double linear_max = v0 * std::sqrt(eff.m_eff / l.k_n);
  const double hertz_max = hertz_impact(eff, v0).max_overlap;
  std::printf("[ hooke ] d_max %.6e m, V sqrt(m/k) %.6e m, Hertz %.6e m\n", r.max_overlap,
              linear_max, hertz_max);
  EXPECT_NEAR(r.max_overlap / linear_max, 1.0, 5e-3);
  EXPECT_NEAR(linear_max / hertz_max, 1.0, 1e-9);
  EXPECT_NEAR(r.v.z / v0, 1.0, 1e-3);
}

// Oblique impact in gross sliding (Chung & Ooi Test 4: 3.9 m/s, mu = 0.092, e = 0.98; 60 and
// 75 deg from the normal, above the critical 32.5 deg): the rigid sliding theory with the measured
// e_n, within 1 %, as for hertz (tests/physics/test_physics_chung_ooi.cpp). k_t = k_n and gamma_t = gamma_n
// only shape the short initial stick phase.
TEST(Hooke, ObliqueImpactInGrossSlidingFollowsImpulseTheory) {
  const Effective eff = sphere_on_rigid_plane();
  const double speed = 3.9, mu = 0.092, e = 0.98;
  for (double deg : {60.0, 75.0}) {
    const double th = deg * M_PI / 180.0;
    const Vec3 v{speed * std::sin(th), 0.0, -speed * std::cos(th)};
    const Linear l = linear_oscillator(eff, e, speed);
    const Impact r = run_impact(hooke_on_plane({e, mu, 0.0}, v, speed, l.contact_time / 1000.0));
    const double vn = -v.z, vt = v.x, e_n = r.v.z / vn;
    const double rigid_vt = vt - mu * (1.0 + e_n) * vn;
    const double rigid_w = 2.5 * mu * (1.0 + e_n) * vn / kRadius;
    std::printf("[ hooke ] theta %.0f deg  e_n %.5f  v_t' %.5f (rigid %.5f)  w' %.2f (rigid %.2f)\n",
                deg, e_n, r.v.x, rigid_vt, r.w.y, rigid_w);
    EXPECT_NEAR(e_n, e, 2e-3) << deg;
    EXPECT_LT(std::fabs(r.v.x - rigid_vt) / vt, 0.01) << deg;
    EXPECT_LT(std::fabs(r.w.y - rigid_w) / rigid_w, 0.01) << deg;
  }
}

// The interface functions against hand formulas: stored energy 1/2 k_n d^2 + 1/2 k_t |xi|^2
// (k_t = k_n), the normal force k_n d - gamma_n v_n, and the contact time pi/omega.
TEST(Hooke, EnergyForceAndContactTimeMatchHandFormulas) {
  const Effective eff = sphere_on_rigid_plane();
  const double e = 0.5, char_vel = 2.0;
  PairInputs in{};
  in.e_star = eff.e_star;
  in.g_star = eff.g_star;
  in.restitution = e;
  in.friction = 0.3;
  in.characteristic_velocity = char_vel;
  const PairParams pp = PairParams::make(in);
  const Linear l = linear_oscillator(eff, e, char_vel);
  const double d = 1e-6, v_n = -0.7;
  const Vec3 xi{2e-7, -1e-7, 0.0};
  using Law = ModelPair<HookeNormal, NoRolling>;
  const double energy =
      contact_elastic_energy<Law>(d, eff.r_eff, eff.m_eff, pp, xi, Vec3{0.0, 0.0, 0.0});
  EXPECT_NEAR(energy / (0.5 * l.k_n * d * d + 0.5 * l.k_n * dot(xi, xi)), 1.0, 1e-12);
  const NormalForce f = HookeNormal::force(pp, d, v_n, eff.r_eff, eff.m_eff);
  EXPECT_NEAR(f.fn / (l.k_n * d - l.gamma_n * v_n), 1.0, 1e-12);
  EXPECT_NEAR(f.k_t / l.k_n, 1.0, 1e-12);
  EXPECT_NEAR(f.gamma_t / l.gamma_n, 1.0, 1e-12);
  EXPECT_NEAR(HookeNormal::contact_time(pp, eff.m_eff, eff.r_eff, 1.0) / l.contact_time, 1.0,
              1e-12);
  EXPECT_TRUE(std::isinf(HookeNormal::contact_time(pp, eff.m_eff, eff.r_eff, 0.0)));
}

// The dt check of a hooke case (host/engine/timestep_check.cpp): its contact-time bound is the
// linear spring's pi/omega, the smaller of sphere-wall and sphere-sphere, named as such where it
// limits dt (V = 20 m/s: t_c / 20 below 0.2 of the Rayleigh time).
TEST(Hooke, TimeStepCheckUsesTheLinearContactTime) {
  const double e = 0.8, char_vel = 20.0;
  SimulationConfig c = hooke_on_plane({e, 0.0, 0.0}, {0, 0, -1.0}, char_vel, 1e-7);
  const TimeStepLimits limits = compute_time_step_limits(c);
  const double t_c = std::min(
      linear_oscillator(sphere_on_rigid_plane(), e, char_vel).contact_time,
      linear_oscillator(effective(alumina(), kRadius, alumina(), kRadius), e, char_vel)
          .contact_time);
  std::printf("[ hooke ] dt check: contact time %.6e s (pi/omega %.6e s); %s\n",
              limits.hertz_time, t_c, limits.limiting.c_str());
  EXPECT_NEAR(limits.hertz_time / t_c, 1.0, 1e-9);
  EXPECT_NE(limits.limiting.find("Hooke contact time"), std::string::npos) << limits.limiting;
}

}  // namespace
}  // namespace odem::test
