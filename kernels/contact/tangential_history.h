// The tangential part shared by the normal models: a linear spring on the accumulated tangential
// displacement with a viscous dashpot and a Coulomb limit, as LIGGGHTS' `tangential history`
// (LIGGGHTS-PUBLIC 3.8, src/tangential_model_history.h; Di Renzo & Di Maio, Chem. Eng. Sci. 59
// (2004) 525):
//
//   xi += v_t dt (xi first turned into the current tangent plane, keeping its length);
//   F_t = -k_t xi - gamma_t v_t;
//   Coulomb: if k_t |xi| > mu |F_n|, xi is scaled to |xi| = mu |F_n| / k_t and F_t = -k_t xi.
//
// k_t and gamma_t come from the normal model (kernels/contact/contact_models.h).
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

// The tangential force on particle i; advances the spring xi (shear). v_t: tangential part of the
// contact-point velocity of i relative to j; fn: the normal force; mu: Coulomb coefficient.
inline Vec3 tangential_history_force(Vec3 n, Vec3 v_t, double fn, double k_t, double gamma_t,
                                     double mu, double dt, Vec3& shear) {
  shear = rotate_into_plane(shear, n) + dt * v_t;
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
