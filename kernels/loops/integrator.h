// Velocity Verlet for translation and rotation of spheres (as LIGGGHTS `fix nve/sphere`):
//   v(t+dt/2) = v(t) + dt/2 F(t)/m,  w(t+dt/2) = w(t) + dt/2 T(t)/I,  x(t+dt) = x(t) + dt v(t+dt/2)
//   forces at t+dt, then v(t+dt) = v(t+dt/2) + dt/2 F(t+dt)/m, and the same for w.
// Spheres need no orientation: torques only change w.
#pragma once
#include "kernels/core/particles.h"
#include "kernels/core/vec3.h"

ODEM_DEVICE_BEGIN
namespace odem {

inline void half_kick(const ParticleView& p, int i, Vec3 f, Vec3 t, double dt) {
  const double hm = 0.5 * dt * p.inv_mass[i];
  const double hi = 0.5 * dt * p.inv_inertia[i];
  p.vx[i] += hm * f.x; p.vy[i] += hm * f.y; p.vz[i] += hm * f.z;
  p.wx[i] += hi * t.x; p.wy[i] += hi * t.y; p.wz[i] += hi * t.z;
}

// First half-kick (force f, torque t) and drift of particle i. Returns its squared displacement
// since the last neighbour build; a non-finite position returns 1e300 (it forces a rebuild,
// where the guard names the particle). A ghost (kFlagGhost) returns 0: its owner counts it, and
// its state is overwritten by the owner's before the next force pass.
inline double kick_and_drift_particle(const ParticleView& p, int i, Vec3 f, Vec3 t, double dt) {
  half_kick(p, i, f, t, dt);
  p.x[i] += dt * p.vx[i];
  p.y[i] += dt * p.vy[i];
  p.z[i] += dt * p.vz[i];
  const double dx = p.x[i] - p.x_ref[i], dy = p.y[i] - p.y_ref[i], dz = p.z[i] - p.z_ref[i];
  const double d2 = dx * dx + dy * dy + dz * dz;
  if (p.flags[i] & kFlagGhost) return 0.0;
  return d2 == d2 ? d2 : 1e300;
}

}  // namespace odem
ODEM_DEVICE_END

namespace odem {

// First half-kick and drift of every particle, from the stored forces. Returns the largest
// squared displacement since the last neighbour build, so the caller can decide on a rebuild
// without another pass. (The force assembly does the same for the next step when it may:
// kernels/loops/force_assembly.h, dt_drift.)
inline double kick_and_drift(const ParticleView p, double dt) {
  const int n = p.n;
  double max_disp2 = 0.0;
  ODEM_FOR_REDUCE(max : max_disp2, p)
  for (int i = 0; i < n; ++i) {
    const double d2 =
        kick_and_drift_particle(p, i, load3(p.fx, p.fy, p.fz, i), load3(p.tx, p.ty, p.tz, i), dt);
    max_disp2 = d2 > max_disp2 ? d2 : max_disp2;
  }
  return max_disp2;
}

}  // namespace odem
