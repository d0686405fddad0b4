// Hertz-Mindlin contact with tangential history and viscous damping, as LIGGGHTS'
// `model hertz tangential history` (LIGGGHTS-PUBLIC 3.8, normal_model_hertz.h and
// tangential_model_history.h; Di Renzo & Di Maio, Chem. Eng. Sci. 59 (2004) 525; Tsuji et al.,
// Powder Technol. 71 (1992) 239):
//
//   S_n = 2 E* sqrt(R* d),  k_n = 4/3 E* sqrt(R* d)     (F_n,el = k_n d = 4/3 E* sqrt(R*) d^1.5)
//   S_t = 8 G* sqrt(R* d),  k_t = S_t
//   gamma_n = -2 sqrt(5/6) beta sqrt(S_n m*),  gamma_t = -2 sqrt(5/6) beta sqrt(S_t m*)
//     (evaluated as prefactor * sqrt(m* sqrt(R* d)), prefactors in PairParams)
//   F_n = k_n d - gamma_n v_n                              (along n, from j to i)
//   xi += v_t dt (xi kept in the tangent plane);  F_t = -k_t xi - gamma_t v_t
//   Coulomb: if k_t |xi| > mu |F_n|, xi is scaled to |xi| = mu |F_n| / k_t and F_t = -k_t xi.
//
// The same function serves particle-particle and particle-wall contacts (a wall has infinite
// radius and mass: R* = r_i, m* = m_i).
#pragma once
#include "kernels/contact/contact_params.h"
#include "kernels/core/vec3.h"

ODEM_DEVICE_BEGIN
namespace odem {

struct HertzMindlinResult {
  double fn;       // normal force along n (positive = repulsive)
  Vec3 ft;         // tangential force on particle i
  double k_t;      // tangential stiffness (needed by EPSD2 rolling resistance)
};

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

// n: unit normal from j to i; overlap > 0; v_rel: velocity of i's contact point relative to j's.
inline HertzMindlinResult hertz_mindlin_force(Vec3 n, double overlap, Vec3 v_rel,
                                              double r_eff, double m_eff, const PairParams& p,
                                              double dt, Vec3& shear) {
  const double sqrt_rd = std::sqrt(r_eff * overlap);
  const double k_n = (4.0 / 3.0) * p.e_star * sqrt_rd;
  const double k_t = 8.0 * p.g_star * sqrt_rd;
  const double sqrt_m_rd = std::sqrt(m_eff * sqrt_rd);
  const double gamma_n = p.damping_normal * sqrt_m_rd;
  const double gamma_t = p.damping_tangential * sqrt_m_rd;

  const double v_n = dot(v_rel, n);
  const double fn = k_n * overlap - gamma_n * v_n;
  const Vec3 v_t = v_rel - v_n * n;

  shear = rotate_into_plane(shear, n) + dt * v_t;
  Vec3 ft = -k_t * shear;
  const double ft_elastic = norm(ft);
  const double ft_max = p.friction * std::fabs(fn);
  if (ft_elastic > ft_max) {
    // Sliding: the spring stretches no further than the Coulomb limit.
    const double ratio = ft_max / ft_elastic;
    shear = ratio * shear;
    ft = ratio * ft;
  } else {
    ft -= gamma_t * v_t;
  }
  return {fn, ft, k_t};
}

}  // namespace odem
ODEM_DEVICE_END
