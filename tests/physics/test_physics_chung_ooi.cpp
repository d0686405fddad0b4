// Particle-impact benchmarks of Chung & Ooi, "Benchmark tests for verifying discrete element
// modelling codes at particle impact level", Granular Matter 13 (2011) 643-656, run through the
// engine API, against Hertz theory, an independent integration of the damped normal equation, and
// the rigid-body impulse theory of oblique impacts (Maw, Barber & Fawcett, Wear 38 (1976) 101;
// Wu, Thornton & Li, Proc. R. Soc. A 465 (2009) 937; Chung & Ooi eqs. for Tests 4-6).
//
// Material and impact data are those of the benchmark (Table 1 of the paper, as reproduced in the
// Yade and Kratos implementations): see tests/physics_helpers.h. Where a value is this file's
// own choice it says so.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <vector>

#include "physics_helpers.h"

namespace odem::test {
namespace {

// One impact, stepped one step at a time until the bodies separate. `overlap_of` returns the
// current overlap of the contact (negative: gap) from a download of particles {0, 1} (or {0});
// `force_of` the contact force magnitude. Contact start and end are interpolated linearly
// between the steps that bracket the zero crossings of the overlap (the overlap is smooth there:
// the force, hence the acceleration, vanishes at zero overlap).
struct ImpactRecord {
  double contact_time = 0.0, max_overlap = 0.0, max_force = 0.0;
  long contact_steps = 0;
  ParticleState after;  // the first state after separation (velocities are final: no gravity)
};

ImpactRecord record_impact(Simulation& sim, const std::vector<int64_t>& ids,
                           const std::function<double(const ParticleState&)>& overlap_of,
                           const std::function<double(const ParticleState&)>& force_of,
                           long max_steps) {
  const ScopedThreads one_thread(1);  // one or two spheres
  ImpactRecord r;
  const double dt = sim.config().dt;
  double prev = overlap_of(sim.download(ids));
  double t_start = -1.0;
  for (long k = 1; k <= max_steps; ++k) {
    sim.advance(1);
    ParticleState s = sim.download(ids);
    const double o = overlap_of(s);
    const double t = sim.time();
    if (o > 0.0) {
      if (prev <= 0.0) t_start = t - dt * o / (o - prev);
      ++r.contact_steps;
      r.max_overlap = std::max(r.max_overlap, o);
      r.max_force = std::max(r.max_force, force_of(s));
    } else if (prev > 0.0 && t_start >= 0.0) {
      r.contact_time = (t - dt * (-o) / (prev - o)) - t_start;
      r.after = s;
      return r;
    }
    prev = o;
  }
  ADD_FAILURE() << "no separation within " << max_steps << " steps";
  return r;
}

double relative_error(double value, double reference) {
  return std::fabs(value - reference) / std::fabs(reference);
}

// A sphere (particle 0) striking the rigid plane z = 0 with velocity v (v.z < 0) and spin
// (0, w_y, 0), from 5.5 steps of normal travel away; recorded until it separates.
ImpactRecord impact_on_rigid_plane(const Material& m, double radius, const ContactLaw& law, Vec3 v,
                                   double w_y, double dt) {
  SpherePlane s;
  s.sphere = m;
  s.plane = rigid(m.poisson_ratio);
  s.radius = radius;
  s.law = law;
  s.velocity = v;
  s.angular_velocity = {0, w_y, 0};
  s.dt = dt;
  s.gap = 5.5 * (-v.z) * dt;
  Simulation sim(sphere_plane_scene(s));
  return record_impact(
      sim, {0}, [&](const ParticleState& p) { return radius - p.position[0].z; },
      [](const ParticleState& p) { return norm(p.force[0]); }, 1000000);
}

// Steps per contact: the benchmark's accuracy criterion asks >= 200; 1000 keeps the Verlet error
// on t_c, d_max and F_max (O((dt/t_c)^2)) and the sampling of the maxima below 1e-4, so the 1 %
// tolerance tests the model, not the time resolution. Tests 1 and 2 also run at the minimum, 200.
constexpr double kStepsPerContact = 1000.0;

// ----------------------------------------------------------------------------------------------
// Test 1: elastic normal impact of two identical spheres (R = 0.010 m, each at 10 m/s towards the
// other: relative speed 20 m/s), glass and limestone. Reference: Hertz theory (helpers:
// hertz_impact): t_c = 2.868 (m*^2/(R* E*^2 v))^(1/5), d_max = (15 m* v^2/(16 E* sqrt R*))^(2/5),
// F_max = 4/3 E* sqrt(R*) d_max^1.5, m* = m/2, R* = R/2. Within 1 %.
void check_two_sphere_impact(const Material& m, double steps_per_contact) {
  const double radius = 0.010, speed = 10.0, v_rel = 2.0 * speed;
  const HertzImpact th = hertz_impact(effective(m, radius, m, radius), v_rel);
  const double dt = th.contact_time / steps_per_contact;
  const SimulationConfig c =
      two_sphere_impact(m, radius, speed, ContactLaw{1.0, 0.0, 0.0}, dt, 5.5 * v_rel * dt);
  Simulation sim(c);
  const ImpactRecord r = record_impact(
      sim, {0, 1},
      [&](const ParticleState& s) { return 2.0 * radius - norm(s.position[1] - s.position[0]); },
      [](const ParticleState& s) { return norm(s.force[0]); }, 3 * steps_per_contact);
  std::printf(
      "[ Test 1 %-9s] t_c %.6e (Hertz %.6e)  d_max %.6e (%.6e)  F_max %.6e (%.6e)  "
      "steps in contact %ld\n",
      m.name.c_str(), r.contact_time, th.contact_time, r.max_overlap, th.max_overlap, r.max_force,
      th.max_force, r.contact_steps);
  EXPECT_GE(r.contact_steps, 200);
  EXPECT_LT(relative_error(r.contact_time, th.contact_time), 0.01);
  EXPECT_LT(relative_error(r.max_overlap, th.max_overlap), 0.01);
  EXPECT_LT(relative_error(r.max_force, th.max_force), 0.01);
  // e = 1: the elastic contact returns the impact speed (Verlet energy error O((dt/t_c)^2)).
  EXPECT_LT(relative_error(-r.after.velocity[0].x, speed), 1e-4);
  EXPECT_LT(relative_error(r.after.velocity[1].x, speed), 1e-4);
}

TEST(ChungOoi, Test1ElasticNormalImpactOfTwoSpheresGlass) {
  for (double steps : {200.0, kStepsPerContact}) check_two_sphere_impact(glass(), steps);
}
TEST(ChungOoi, Test1ElasticNormalImpactOfTwoSpheresLimestone) {
  for (double steps : {200.0, kStepsPerContact}) check_two_sphere_impact(limestone(), steps);
}

// ----------------------------------------------------------------------------------------------
// Test 2: elastic normal impact of a sphere (R = 0.10 m, 0.2 m/s) with a rigid plane, aluminium
// alloy and magnesium alloy. Reference: Hertz theory with R* = R, m* = m, E* = E/(1 - nu^2) (the
// wall is a particle of infinite radius and mass; rigid material). Within 1 %.
void check_sphere_plane_impact(const Material& m, double steps_per_contact) {
  const double radius = 0.10, speed = 0.2;
  const HertzImpact th = hertz_impact(effective(m, radius, rigid(m.poisson_ratio), 0.0), speed);
  const ImpactRecord r = impact_on_rigid_plane(m, radius, ContactLaw{1.0, 0.0, 0.0}, {0, 0, -speed},
                                               0.0, th.contact_time / steps_per_contact);
  std::printf("[ Test 2 %-15s] t_c %.6e (Hertz %.6e)  d_max %.6e (%.6e)  F_max %.6e (%.6e)\n",
              m.name.c_str(), r.contact_time, th.contact_time, r.max_overlap, th.max_overlap,
              r.max_force, th.max_force);
  EXPECT_GE(r.contact_steps, 200);
  EXPECT_LT(relative_error(r.contact_time, th.contact_time), 0.01);
  EXPECT_LT(relative_error(r.max_overlap, th.max_overlap), 0.01);
  EXPECT_LT(relative_error(r.max_force, th.max_force), 0.01);
  EXPECT_LT(relative_error(r.after.velocity[0].z, speed), 1e-4);
}

TEST(ChungOoi, Test2ElasticImpactOnRigidPlaneAluminiumAlloy) {
  for (double steps : {200.0, kStepsPerContact})
    check_sphere_plane_impact(aluminium_alloy(), steps);
}
TEST(ChungOoi, Test2ElasticImpactOnRigidPlaneMagnesiumAlloy) {
  for (double steps : {200.0, kStepsPerContact})
    check_sphere_plane_impact(magnesium_alloy(), steps);
}

// ----------------------------------------------------------------------------------------------
// Test 3: normal impact with damping (sphere R = 2.5 mm on a rigid plane; alumina and cast iron).
//
// Reference 1 (Tsuji, Tanaka & Ishida, Powder Technol. 71 (1992) 239): with
// gamma_n = -2 sqrt(5/6) beta sqrt(S_n m*), S_n = 2 E* sqrt(R* d), the damped Hertz equation is
// self-similar in the impact speed, so the restitution does not depend on it.
// Reference 2: an independent RK4 integration (1e5 substeps per elastic contact time) of the same
// 1-D equation m* d'' = -k_n d - gamma_n d', k_n = 4/3 E* sqrt(R* d), written out here from the
// formulas of kernels/contact/normal_hertz.h (beta = ln e / sqrt(ln^2 e + pi^2), recomputed here too).
// The beta(e) formula comes from the linear spring-dashpot; the ratio of the measured to the
// nominal e is printed (measured: RK4 gives e/e_nominal = 1 to 1e-7 for e = 0.2..0.98 - the tensile
// force at the end of the contact is kept, as in LIGGGHTS; the engine is within 1e-3 of nominal,
// its velocity Verlet evaluating the dashpot with half-step velocities, an O(dt/t_c) error).
// Tolerances: velocity independence 1e-3 absolute (measured spread <= 1.6e-4, from that O(dt/t_c)
// term as t_c/dt varies with the speed at fixed dt); engine vs RK4 0.5 % (measured <= 1e-3).
double rk4_restitution(const Effective& e, double nominal_e, double v0, double contact_time) {
  const double l = std::log(nominal_e);
  const double beta = l / std::sqrt(l * l + M_PI * M_PI);
  auto accel = [&](double d, double dv) {
    if (d <= 0.0) return 0.0;
    const double sqrt_rd = std::sqrt(e.r_eff * d);
    const double k_n = 4.0 / 3.0 * e.e_star * sqrt_rd;
    const double gamma_n =
        -2.0 * std::sqrt(5.0 / 6.0) * beta * std::sqrt(2.0 * e.e_star * sqrt_rd * e.m_eff);
    return (-k_n * d - gamma_n * dv) / e.m_eff;
  };
  const double h = contact_time / 1e5;
  double d = 0.0, v = v0;
  for (long k = 0; k < 1000000; ++k) {
    const double k1d = v, k1v = accel(d, v);
    const double k2d = v + 0.5 * h * k1v, k2v = accel(d + 0.5 * h * k1d, v + 0.5 * h * k1v);
    const double k3d = v + 0.5 * h * k2v, k3v = accel(d + 0.5 * h * k2d, v + 0.5 * h * k2v);
    const double k4d = v + h * k3v, k4v = accel(d + h * k3d, v + h * k3v);
    const double d1 = d + h / 6.0 * (k1d + 2 * k2d + 2 * k3d + k4d);
    const double v1 = v + h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
    if (k > 0 && d1 <= 0.0) {
      // Exit between the substeps: interpolate the speed at d = 0.
      const double f = d / (d - d1);
      return -(v + f * (v1 - v)) / v0;
    }
    d = d1;
    v = v1;
  }
  ADD_FAILURE() << "RK4: no separation";
  return 0.0;
}

// The engine's restitution of one impact: a fixed dt for all speeds, 1000 steps in the fastest
// (10 m/s) contact; slower impacts get more steps (t_c ~ v^(-1/5)).
double engine_restitution(const Material& m, double nominal_e, double v0, double dt) {
  const ImpactRecord r =
      impact_on_rigid_plane(m, 0.0025, ContactLaw{nominal_e, 0.0, 0.0}, {0, 0, -v0}, 0.0, dt);
  return r.after.velocity[0].z / v0;
}

void check_restitution(const Material& m, const std::vector<double>& nominal) {
  const double radius = 0.0025;
  const Effective eff = effective(m, radius, rigid(m.poisson_ratio), 0.0);
  const std::vector<double> speeds{0.1, 0.39, 3.9, 10.0};  // Chung & Ooi: 3.9 m/s; 0.1..10
  const double dt = hertz_impact(eff, speeds.back()).contact_time / kStepsPerContact;
  for (double e : nominal) {
    std::vector<double> measured;
    for (double v : speeds) {
      const double e_engine = engine_restitution(m, e, v, dt);
      const double e_rk4 = rk4_restitution(eff, e, v, hertz_impact(eff, v).contact_time);
      std::printf(
          "[ Test 3 %-9s] e_nominal %.2f  v %5.2f m/s  e_engine %.7f  e_RK4 %.7f  "
          "engine/RK4 - 1 = %+.2e  e_engine/e_nominal %.4f\n",
          m.name.c_str(), e, v, e_engine, e_rk4, e_engine / e_rk4 - 1.0, e_engine / e);
      EXPECT_LT(relative_error(e_engine, e_rk4), 0.005) << "e " << e << " v " << v;
      measured.push_back(e_engine);
    }
    const auto [lo, hi] = std::minmax_element(measured.begin(), measured.end());
    EXPECT_LT(*hi - *lo, 1e-3) << "restitution depends on the impact speed, nominal e " << e;
  }
}

TEST(ChungOoi, Test3RestitutionAlumina) { check_restitution(alumina(), {0.2, 0.5, 0.8, 0.98}); }
TEST(ChungOoi, Test3RestitutionCastIron) { check_restitution(cast_iron(), {0.5}); }

// ----------------------------------------------------------------------------------------------
// Oblique impacts of a sphere on a rigid plane with friction.
//
// Conventions: plane z = 0, normal +z; the sphere moves in +x with v = (v_t, 0, -v_n), so friction
// acts in -x and the spin it produces is w_y > 0; the contact-point slip is v_t - R w_y.
// Rigid-body impulse theory (Maw et al. 1976; Wu, Thornton & Li 2009; Chung & Ooi 2011), solid
// sphere, I = 2/5 m R^2, normal restitution e, Coulomb mu, initial slip s0 = v_t - R w0:
//   gross sliding throughout when |s0| >= 7/2 mu (1 + e) v_n:
//     v_t' = v_t - mu (1+e) v_n sgn(s0),   w' = w0 + 5 mu (1+e) v_n sgn(s0) / (2R);
//   otherwise the slip stops (rolling at separation):
//     v_t' = v_t - 2/7 s0,                 w' = w0 + 5 s0 / (7R).
// In every regime the angular momentum about the contact point, L = I w_y + m R v_x (for
// this geometry: d/dt(I w_y) = -c F_x, d/dt(m v_x) = F_x), is conserved exactly for rigid bodies;
// the engine's lever arm c = R - d/2 changes it by O(d_max/R) of R J_t.
struct ObliqueResult {
  double vt, vn, w;  // rebound: tangential (+x), normal (+z), spin (w_y)
  double e_n;        // measured normal restitution
  double d_max;      // largest overlap
};

ObliqueResult oblique_impact(const Material& m, double radius, const ContactLaw& law, Vec3 v,
                             double w_y) {
  const Effective eff = effective(m, radius, rigid(m.poisson_ratio), 0.0);
  const double dt = hertz_impact(eff, -v.z).contact_time / kStepsPerContact;
  const ImpactRecord r = impact_on_rigid_plane(m, radius, law, v, w_y, dt);
  const ParticleState& a = r.after;
  return {a.velocity[0].x, a.velocity[0].z, a.angular_velocity[0].y, a.velocity[0].z / -v.z,
          r.max_overlap};
}

// Checks shared by every oblique impact, in any regime: the Coulomb bound on the tangential
// impulse, and the angular momentum about the contact point (tolerance: the lever arm c = R - d/2
// differs from R by at most d_max/2, so |dL| <= (d_max/R) R |J_t|; twice that, floor 1e-3).
void check_impulse_consistency(const ObliqueResult& r, double radius, Vec3 v, double w0,
                               double mu) {
  const double vn = -v.z;
  const double jt = v.x - r.vt;          // tangential impulse / m
  const double jn = vn * (1.0 + r.e_n);  // normal impulse / m
  // Coulomb: |J_t| <= mu J_n. The stick branch adds the tangential dashpot to the elastic force
  // after the Coulomb check (as LIGGGHTS), so allow 1 % over.
  EXPECT_LE(std::fabs(jt), 1.01 * mu * jn);
  // L about the contact point, per unit mass: (2/5) R^2 w + R v_x.
  const double l0 = 0.4 * radius * radius * w0 + radius * v.x;
  const double l1 = 0.4 * radius * radius * r.w + radius * r.vt;
  const double tolerance = std::max(2.0 * r.d_max / radius, 1e-3) * radius * std::fabs(jt);
  EXPECT_LE(std::fabs(l1 - l0), tolerance + 1e-12) << "angular momentum about the contact point";
}

// Test 4 (constant resultant speed 3.9 m/s, incidence angles from the normal; alumina sphere
// R = 2.5 mm, mu = 0.092, e = 0.98 as in the benchmark, rigid plane).
//
// Sliding regime (tan(theta) >= 7/2 mu (1+e) = 0.638, theta >= 32.5 deg; tested 45..85 deg):
// Hertz-Mindlin follows the rigid sliding theory except for the short initial stick phase, which
// ends once k_t |xi| = mu F_n, i.e. after a tangential displacement ~ mu d E*/(6 G*) (~1e-7 m here)
// out of a slip distance ~ v_t t_c (~1e-5 m): asserted within 1 % using the measured e.
// Sticking regime (5..20 deg): tangential compliance makes the contact point oscillate while it
// sticks, and the rebound depends on the phase of that oscillation at separation (Maw et al.;
// Chung & Ooi Figs. for Test 4: the tangential restitution v_t'/v_t is near 1 at 5 deg, dips
// below the rigid 5/7 towards the transition, and the spin rises from ~0), so the rigid-body
// rolling result (v_t' = 5/7 v_t, w' = 5 v_t/(7R)) is a reference only. Asserted, for every
// angle: the Coulomb bound |J_t| <= mu J_n and angular momentum about the contact point (shared
// checks); v_t' strictly between the gross-sliding value v_t - mu (1+e) v_n (the most friction
// can remove) and v_t (friction cannot speed the sphere up); w' > 0 (friction's torque has the
// sign of the slip); and no slip gain, |slip'| <= |slip0|: the tangential spring can give back
// only the energy it took from the slip (its stiffness rises and falls with the overlap within
// one contact, the parametric exchange with the normal motion being second order; the tangential
// dashpot only removes energy). The measured ratios are printed.
TEST(ChungOoi, Test4ObliqueImpactAtConstantSpeedAlumina) {
  const Material m = alumina();
  const double radius = 0.0025, speed = 3.9, mu = 0.092, e = 0.98;
  const ContactLaw law{e, mu, 0.0};
  const double critical = std::atan(3.5 * mu * (1.0 + e)) * 180.0 / M_PI;
  std::printf("[ Test 4 ] critical incidence angle (rigid theory) %.2f deg\n", critical);
  for (double deg : {5.0, 10.0, 20.0, 45.0, 60.0, 75.0, 85.0}) {
    const double th = deg * M_PI / 180.0;
    const Vec3 v{speed * std::sin(th), 0.0, -speed * std::cos(th)};
    const ObliqueResult r = oblique_impact(m, radius, law, v, 0.0);
    const double vn = -v.z, vt = v.x;
    const double slip_after = r.vt - radius * r.w;
    const double rigid_vt = deg > critical ? vt - mu * (1.0 + r.e_n) * vn : 5.0 / 7.0 * vt;
    const double rigid_w =
        deg > critical ? 2.5 * mu * (1.0 + r.e_n) * vn / radius : 5.0 * vt / (7.0 * radius);
    std::printf(
        "[ Test 4 ] theta %4.1f deg  e_n %.5f  v_t'/v_t %.5f (rigid %.5f)  "
        "w' %.3f rad/s (rigid %.3f)  slip'/v_t %+.4f\n",
        deg, r.e_n, r.vt / vt, rigid_vt / vt, r.w, rigid_w, slip_after / vt);
    check_impulse_consistency(r, radius, v, 0.0, mu);
    if (deg > critical + 5.0) {
      EXPECT_LT(std::fabs(r.vt - rigid_vt) / vt, 0.01) << deg;
      EXPECT_LT(relative_error(r.w, rigid_w), 0.01) << deg;
    } else {
      EXPECT_GT(r.vt, vt - mu * (1.0 + r.e_n) * vn) << deg;
      EXPECT_LT(r.vt, vt) << deg;
      EXPECT_GT(r.w, 0.0) << deg;
      EXPECT_LE(std::fabs(slip_after), vt) << deg;
    }
  }
}

// Test 6 (constant normal speed 0.2 m/s, initial spin, no tangential velocity: a spinning sphere
// striking a rigid plane). This file's values: aluminium alloy sphere R = 0.1 m, mu = 0.4, e = 1
// (the impulse theory is for elastic spheres; no damping term), spins 0.175..21 rad/s as in the
// benchmark. Incoming slip s0 = -R w0 < 0: friction acts in +x.
// Sliding (R w0 >= 7/2 mu (1+e) v_n = 0.56 m/s; tested w0 = 10, 15, 21 rad/s):
//   v_x' = mu (1+e) v_n, w' = w0 - 5 mu (1+e) v_n / (2R), within 1 % (of w0 for the spin;
// the stick phase is as short as in Test 4).
// Sticking (w0 = 0.175, 1, 2 rad/s): rigid theory v_x' = 2/7 R w0, w' = 5/7 w0, a reference only
// (see Test 4); asserted the bounds of Test 4: friction direction (v_x' > 0, w' < w0), Coulomb,
// angular momentum, no slip gain.
TEST(ChungOoi, Test6ImpactWithInitialSpinAluminiumAlloy) {
  const Material m = aluminium_alloy();
  const double radius = 0.1, vn = 0.2, mu = 0.4, e = 1.0;
  const ContactLaw law{e, mu, 0.0};
  for (double w0 : {0.175, 1.0, 2.0, 10.0, 15.0, 21.0}) {
    const Vec3 v{0.0, 0.0, -vn};
    const ObliqueResult r = oblique_impact(m, radius, law, v, w0);
    const bool sliding = radius * w0 >= 3.5 * mu * (1.0 + e) * vn;
    const double rigid_vx = sliding ? mu * (1.0 + r.e_n) * vn : 2.0 / 7.0 * radius * w0;
    const double rigid_w = sliding ? w0 - 2.5 * mu * (1.0 + r.e_n) * vn / radius : 5.0 / 7.0 * w0;
    const double slip0 = -radius * w0, slip1 = r.vt - radius * r.w;
    std::printf(
        "[ Test 6 ] w0 %6.3f rad/s  %-8s e_n %.6f  v_x' %.5f m/s (rigid %.5f)  "
        "w' %.4f rad/s (rigid %.4f)  slip'/slip0 %+.4f\n",
        w0, sliding ? "sliding" : "sticking", r.e_n, r.vt, rigid_vx, r.w, rigid_w, slip1 / slip0);
    check_impulse_consistency(r, radius, v, w0, mu);
    EXPECT_LT(relative_error(r.e_n, 1.0), 1e-4);
    if (sliding) {
      EXPECT_LT(relative_error(r.vt, rigid_vx), 0.01) << w0;
      EXPECT_LT(std::fabs(r.w - rigid_w) / w0, 0.01) << w0;
    } else {
      EXPECT_GT(r.vt, 0.0) << w0;
      EXPECT_LT(r.w, w0) << w0;
      EXPECT_LE(std::fabs(slip1), std::fabs(slip0)) << w0;
    }
  }
}

}  // namespace
}  // namespace odem::test
