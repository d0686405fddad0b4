// The scene of the rolling-resistance tests (test_physics_rolling.cpp, test_physics_rolling_epsd3.cpp):
// a soft solid sphere (R = 5 mm, E = 1e8 Pa, nu = 0.3, rho = 2500 kg/m^3) on a plane of the same
// material (mu = 0.5, mu_r = 0.1, e = 0.5), dt = 1e-5 s, g = 9.81 m/s^2, and a sampler of its
// motion.
#pragma once
#include <cmath>
#include <vector>

#include "physics_helpers.h"

namespace odem::test::rolling {

constexpr double kRadius = 0.005, kGravity = 9.81, kMuR = 0.1, kDt = 1e-5;

inline Material soft_solid() { return {"soft", 1.0e8, 0.3, 2500.0}; }

// The sphere resting on the plane z = 0 at its static equilibrium overlap, m g = 4/3 E* sqrt(R)
// d^1.5, rolling in +x without slip at speed v0: v = (v0, 0, 0), w = (0, v0 / c, 0), c = R - d/2
// (the contact point's velocity v - c w x n vanishes).
inline SimulationConfig rolling_sphere(RollingModel model, double v0) {
  SpherePlane s;
  s.sphere = s.plane = soft_solid();
  s.radius = kRadius;
  s.law = ContactLaw{0.5, 0.5, kMuR};
  s.dt = kDt;
  s.gravity = {0, 0, -kGravity};
  s.rolling = model;
  s.domain_half_width = 0.2;  // the sphere rolls ~3 cm
  const Effective e = effective(s.sphere, kRadius, s.plane, 0.0);
  const double overlap =
      std::pow(3.0 * e.m_eff * kGravity / (4.0 * e.e_star * std::sqrt(kRadius)), 2.0 / 3.0);
  s.gap = -overlap;
  s.velocity = {v0, 0, 0};
  s.angular_velocity = {0, v0 / (kRadius - 0.5 * overlap), 0};
  return sphere_plane_scene(s);
}

// Time, x, v_x and w_y of the sphere, every sample_every steps.
struct Trace {
  std::vector<double> t, x, v, w;
};

// Runs `seconds` of simulated time, sampling the sphere (one thread: one sphere).
inline Trace roll(Simulation& sim, double seconds, long sample_every) {
  const ScopedThreads one_thread(1);
  Trace tr;
  const long steps = static_cast<long>(std::lround(seconds / kDt));
  for (long k = 0; k <= steps; k += sample_every) {
    if (k > 0) sim.advance(sample_every);
    const ParticleState s = sim.download(std::vector<int64_t>{0});
    tr.t.push_back(sim.time());
    tr.x.push_back(s.position[0].x);
    tr.v.push_back(s.velocity[0].x);
    tr.w.push_back(s.angular_velocity[0].y);
  }
  return tr;
}

}  // namespace odem::test::rolling
