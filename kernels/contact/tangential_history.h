// The tangential part shared by the normal models: a linear spring on the accumulated tangential
// displacement with a viscous dashpot and a Coulomb limit, as LIGGGHTS' `tangential history`
// (LIGGGHTS-PUBLIC 3.8, src/tangential_model_history.h, TangentialModel<TANGENTIAL_HISTORY>::
// surfacesIntersect; Di Renzo & Di Maio, Chem. Eng. Sci. 59 (2004) 525):
//
//   xi advanced by the history update (below, [contact] history_update);
//   F_t = -k_t xi - gamma_t v_t;
//   Coulomb: if k_t |xi| > mu |F_n| (the spring alone, the dashpot not counted, as LIGGGHTS),
//   xi is scaled to |xi| = mu |F_n| / k_t and F_t = -k_t xi (no dashpot while sliding).
//
// k_t and gamma_t come from the normal model (kernels/contact/contact_models.h).
//
// How the stored springs follow the contact as it turns, one policy per `history_update`:
//   LiggghtsHistory  (default, "liggghts") LIGGGHTS 3.8 operation by operation:
//                    xi += v_t dt, then xi -= (xi . n) n: projected onto the tangent plane,
//                    which shortens it as the pair rolls (tangential_model_history.h, "rotate
//                    shear displacements"); the rolling springs (EPSD2, EPSD3) are kept as they
//                    are, with no projection at all (rolling_model_epsd2.h / epsd3.h,
//                    calcRollTorque).
//   ObjectiveHistory ("objective") each spring is first turned into the current tangent plane
//                    keeping its length, then xi += v_t dt (LAMMPS' granular `rotate` treatment,
//                    odem's own until issue 29): frame-indifferent, a spring does not lose
//                    stored force because the pair rolls. The reason to keep it: LIGGGHTS'
//                    projection drops the part of the spring that turned out of the plane, so a
//                    rolling contact's spring force decays by the rotation alone. The rolling
//                    models at a wall see the particle's spin w_i here, LIGGGHTS' contact-point
//                    spin c_i w_i / d_w there (wall_spin; kernels/loops/wall_forces.h). With
//                    "objective" odem computes what it did before issue 29 (old checkpoints
//                    resume to the same results).
#pragma once
#include "kernels/core/vec3.h"

ODEM_DEVICE_BEGIN
namespace odem {

// Rotate a stored history vector into the current tangent plane (normal n), keeping its length:
// the contact frame turns as the pair rolls (LAMMPS granular `rotate` treatment).
inline Vec3 rotate_into_plane(Vec3 h, Vec3 n) {
  const double h2 = dot(h, h);
  if (h2 == 0.0) return h;
  Vec3 p = h - dot(h, n) * n;
  const double p2 = dot(p, p);
  if (p2 == 0.0) return Vec3{0.0, 0.0, 0.0};
  return std::sqrt(h2 / p2) * p;
}

struct LiggghtsHistory {
  // xi += v_t dt; xi -= (xi . n) n (LIGGGHTS 3.8 tangential_model_history.h).
  static Vec3 advance_shear(Vec3 shear, Vec3 n, Vec3 v_t, double dt) {
    const Vec3 s = shear + dt * v_t;
    return s - dot(s, n) * n;
  }
  // The rolling spring as it is (LIGGGHTS 3.8 rolling_model_epsd2.h / epsd3.h).
  static Vec3 carry_rolling(Vec3 spring, Vec3) { return spring; }
  // The spin that drives the rolling models at a wall: LIGGGHTS' wr = (c_i w_i) / d_w, c_i the
  // lever arm, d_w the centre's distance to the wall (surface_model_default.h, wall branch).
  static Vec3 wall_spin(Vec3 w_i, double c_i, double inv_distance) {
    return inv_distance * (c_i * w_i);
  }
};

struct ObjectiveHistory {
  // xi turned into the plane keeping its length, then xi += v_t dt.
  static Vec3 advance_shear(Vec3 shear, Vec3 n, Vec3 v_t, double dt) {
    return rotate_into_plane(shear, n) + dt * v_t;
  }
  static Vec3 carry_rolling(Vec3 spring, Vec3 n) { return rotate_into_plane(spring, n); }
  // The particle's own spin, its rotation relative to the wall (the factor c_i / d_w of
  // LIGGGHTS has no meaning for a rolling spring).
  static Vec3 wall_spin(Vec3 w_i, double, double) { return w_i; }
};

// The tangential force on particle i; advances the spring xi (shear) by History. v_t: tangential
// part of the contact-point velocity of i relative to j; fn: the normal force; mu: Coulomb
// coefficient.
template <class History>
inline Vec3 tangential_history_force(Vec3 n, Vec3 v_t, double fn, double k_t, double gamma_t,
                                     double mu, double dt, Vec3& shear) {
  shear = History::advance_shear(shear, n, v_t, dt);
  Vec3 ft = -k_t * shear;
  const double ft_elastic = norm(ft);
  const double ft_max = mu * std::fabs(fn);
  if (ft_elastic > ft_max) {
    // Sliding: the spring stretches no further than the Coulomb limit.
    const double ratio = ft_max / ft_elastic;
    shear = ratio * shear;
    ft = ratio * ft;
  } else {
    ft -= gamma_t * v_t;
  }
  return ft;
}

}  // namespace odem
ODEM_DEVICE_END
