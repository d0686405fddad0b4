// Parallel-bond model (Potyondy & Cundall, Int. J. Rock Mech. Min. Sci. 41 (2004) 1329), as in
// the LIGGGHTS bond model of Schramm et al. (2019), with the damping of Guo et al. (2013).
//
// A bond of radius r_b joins grains i and j (created at centre distance L0):
//   A = pi r_b^2, J = pi r_b^4 / 2, I = J / 2
//   K_n = E_b A / L0, K_t = G_b A / L0, K_tor = G_b J / L0, K_ben = E_b I / L0
// With n = (x_i - x_j)/L, lever arms c_i = L r_i/(r_i + r_j), c_j = L r_j/(r_i + r_j),
// v = v_i - v_j - (c_i w_i + c_j w_j) x n (split into v_n n + v_t) and w = w_i - w_j
// (split into twisting w_n n and bending w_t):
//   normal force  F_n = -K_n (L - L0) n                 (total stretch, elastic)
//   shear force   F_s <- rot(F_s) - K_t v_t dt          (incremental)
//   twisting      M_t <- rot(M_t) - K_tor w_n n dt
//   bending       M_b <- rot(M_b) - K_ben w_t dt
// rot() turns the stored vectors with the bond axis (kept along n, or in the plane normal to n).
// Damping (Guo et al. 2013), not accumulated into the stored vectors:
//   -2 beta sqrt(m* K_n) v_n n, -2 beta sqrt(m* K_t) v_t, -2 beta sqrt(J* K_tor) w_n n,
//   -2 beta sqrt(J* K_ben) w_t, with m* and J* the reduced mass and moment of inertia (J = 2/5 m r^2).
// Forces/moments act on i; j receives the opposite force and moments, and -c_j n x F_s.
// Breakage (elastic parts): sigma = F_tension/A + |M_b| r_b / I, tau = |F_s|/A + |M_t| r_b / J;
// the bond breaks when sigma >= sigma_c or tau >= tau_c. F_tension = max(K_n (L - L0), 0) by
// default (a bond under compression is held by the grains' contact, not the cement), or
// |K_n (L - L0)| with `tension_only = false`.
#pragma once
#include <cstdint>

#include "hertz_mindlin.h"
#include "particles.h"
#include "vec3.h"

namespace odem {

struct BondParams {
  double youngs_modulus;   // E_b (Pa)
  double shear_modulus;    // G_b = E_b / (2 (1 + nu_b)) (Pa)
  double radius_ratio;     // r_b = lambda min(r_i, r_j)
  double damping;          // beta of Guo et al. (2013)
  double tensile_strength; // sigma_c (Pa)
  double shear_strength;   // tau_c (Pa)
  int tension_only;        // 1: only tension counts in sigma
};

struct BondView {
  long n;
  int32_t *i, *j;               // storage indices of the grains (refreshed after every sort)
  int64_t *gid_i, *gid_j;       // global ids (fixed)
  double* length0;              // L0
  double* radius;               // r_b
  double *fs_x, *fs_y, *fs_z;   // shear force on i (N)
  double *mt_x, *mt_y, *mt_z;   // twisting moment on i (N m)
  double *mb_x, *mb_y, *mb_z;   // bending moment on i (N m)
  uint8_t* broken;
  int64_t* broken_step;         // step at which it broke, -1 while intact
  // Shares, per bond: force on i (j gets -f), torque on i, torque on j. Zero for broken bonds.
  double *f_x, *f_y, *f_z, *ti_x, *ti_y, *ti_z, *tj_x, *tj_y, *tj_z;
};

ODEM_DEVICE_BEGIN

// Turns a stored twisting moment onto the new bond axis, keeping its signed magnitude.
inline Vec3 rotate_onto_axis(Vec3 m, Vec3 n) { return dot(m, n) * n; }

inline void zero_bond_shares(const BondView& b, long k) {
  b.f_x[k] = b.f_y[k] = b.f_z[k] = 0.0;
  b.ti_x[k] = b.ti_y[k] = b.ti_z[k] = 0.0;
  b.tj_x[k] = b.tj_y[k] = b.tj_z[k] = 0.0;
}

ODEM_DEVICE_END

// Updates every intact bond, checks breakage, and writes its force/torque shares.
// Returns the number of bonds that broke in this step.
inline long compute_bond_forces(const ParticleView p, const BondView b, const BondParams bp,
                                double dt, int64_t step) {
  const long nb = b.n;
  long broke = 0;
  ODEM_FOR_CLAUSES(reduction(+ : broke) firstprivate(p, b, bp))
  for (long k = 0; k < nb; ++k) {
    if (b.broken[k]) {
      zero_bond_shares(b, k);
      continue;
    }
    const int i = b.i[k], j = b.j[k];
    const Vec3 d = load3(p.x, p.y, p.z, i) - load3(p.x, p.y, p.z, j);
    const double len = norm(d);
    const Vec3 nrm = (1.0 / len) * d;
    const double ri = p.radius[i], rj = p.radius[j];
    const double ci = len * ri / (ri + rj), cj = len * rj / (ri + rj);
    const Vec3 wi = load3(p.wx, p.wy, p.wz, i), wj = load3(p.wx, p.wy, p.wz, j);
    const Vec3 v = load3(p.vx, p.vy, p.vz, i) - load3(p.vx, p.vy, p.vz, j) -
                   cross(ci * wi + cj * wj, nrm);
    const double v_n = dot(v, nrm);
    const Vec3 v_t = v - v_n * nrm;
    const Vec3 w = wi - wj;
    const double w_n = dot(w, nrm);
    const Vec3 w_t = w - w_n * nrm;

    const double rb = b.radius[k], l0 = b.length0[k];
    const double area = M_PI * rb * rb;
    const double polar = 0.5 * M_PI * rb * rb * rb * rb;  // J
    const double inertia = 0.5 * polar;                   // I
    const double k_n = bp.youngs_modulus * area / l0;
    const double k_t = bp.shear_modulus * area / l0;
    const double k_tor = bp.shear_modulus * polar / l0;
    const double k_ben = bp.youngs_modulus * inertia / l0;

    const double stretch_force = k_n * (len - l0);  // > 0 in tension
    Vec3 fs = rotate_into_plane(Vec3{b.fs_x[k], b.fs_y[k], b.fs_z[k]}, nrm) - (k_t * dt) * v_t;
    Vec3 mt = rotate_onto_axis(Vec3{b.mt_x[k], b.mt_y[k], b.mt_z[k]}, nrm) -
              (k_tor * w_n * dt) * nrm;
    Vec3 mb = rotate_into_plane(Vec3{b.mb_x[k], b.mb_y[k], b.mb_z[k]}, nrm) - (k_ben * dt) * w_t;

    const double tension = bp.tension_only ? (stretch_force > 0.0 ? stretch_force : 0.0)
                                           : std::fabs(stretch_force);
    const double sigma = tension / area + norm(mb) * rb / inertia;
    const double tau = norm(fs) / area + norm(mt) * rb / polar;
    if (sigma >= bp.tensile_strength || tau >= bp.shear_strength) {
      b.broken[k] = 1;
      b.broken_step[k] = step;
      b.fs_x[k] = b.fs_y[k] = b.fs_z[k] = 0.0;
      b.mt_x[k] = b.mt_y[k] = b.mt_z[k] = 0.0;
      b.mb_x[k] = b.mb_y[k] = b.mb_z[k] = 0.0;
      zero_bond_shares(b, k);
      ++broke;
      continue;
    }
    b.fs_x[k] = fs.x; b.fs_y[k] = fs.y; b.fs_z[k] = fs.z;
    b.mt_x[k] = mt.x; b.mt_y[k] = mt.y; b.mt_z[k] = mt.z;
    b.mb_x[k] = mb.x; b.mb_y[k] = mb.y; b.mb_z[k] = mb.z;

    // Guo et al. (2013) damping with reduced mass and reduced moment of inertia.
    const double inv_mi = p.inv_mass[i], inv_mj = p.inv_mass[j];
    const double m_eff = 1.0 / (inv_mi + inv_mj);
    const double j_eff = 1.0 / (p.inv_inertia[i] + p.inv_inertia[j]);
    const double two_beta = 2.0 * bp.damping;
    const Vec3 f_damp = (-two_beta * std::sqrt(m_eff * k_n) * v_n) * nrm -
                        (two_beta * std::sqrt(m_eff * k_t)) * v_t;
    const Vec3 m_damp = (-two_beta * std::sqrt(j_eff * k_tor) * w_n) * nrm -
                        (two_beta * std::sqrt(j_eff * k_ben)) * w_t;

    const Vec3 f_shear = fs + (-two_beta * std::sqrt(m_eff * k_t)) * v_t;
    const Vec3 f = (-stretch_force) * nrm + fs + f_damp;
    const Vec3 moments = mt + mb + m_damp;
    const Vec3 n_x_fs = cross(nrm, f_shear);
    const Vec3 ti = moments - ci * n_x_fs;
    const Vec3 tj = -cj * n_x_fs - moments;
    b.f_x[k] = f.x; b.f_y[k] = f.y; b.f_z[k] = f.z;
    b.ti_x[k] = ti.x; b.ti_y[k] = ti.y; b.ti_z[k] = ti.z;
    b.tj_x[k] = tj.x; b.tj_y[k] = tj.y; b.tj_z[k] = tj.z;
  }
  return broke;
}

}  // namespace odem
