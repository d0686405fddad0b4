// Particle-particle contact forces over the half neighbour list.
//
// For every owner i and listed partner j in contact (centre distance below r_i + r_j):
//   n = (x_i - x_j)/|x_i - x_j|, overlap d = r_i + r_j - |x_i - x_j|,
//   R* = r_i r_j/(r_i + r_j), m* = m_i m_j/(m_i + m_j),
//   lever arms c_i = r_i - d/2, c_j = r_j - d/2 (centre to contact point),
//   contact-point relative velocity v = v_i - v_j - (c_i w_i + c_j w_j) x n,
//   force on i F = F_n n + F_t (kernels/hertz_mindlin.h), on j -F,
//   torque on i -c_i n x F_t + M_r, on j -c_j n x F_t - M_r (kernels/rolling_resistance.h).
// The owner's share goes straight into its force/torque; the partner's share is written at the
// slot's place in the reverse list (kernels/neighbor_list.h) and summed per particle in
// kernels/force_assembly.h; a slot not in contact holds a zero share there. Templated on the rolling model so a
// scene pays only for the model it uses, and on HasBonds: pairs joined by an intact bond get no
// contact force (the bond carries them, kernels/bonds.h); once it breaks they collide normally.
#pragma once
#include <cstdint>

#include "bonds.h"
#include "contact_params.h"
#include "hertz_mindlin.h"
#include "neighbor_list.h"
#include "particles.h"
#include "rolling_resistance.h"

namespace odem {

// Partner's share of each pair force, in reverse-list order (entry rev_pos[s] for slot s), zero
// for a slot not in contact; touching[s] (slot order) is 1 while slot s is in contact.
struct PartnerShareView {
  double *fx, *fy, *fz, *tx, *ty, *tz;
  uint8_t* touching;
};

template <RollingModel Rolling, bool HasBonds>
void compute_pair_forces(const ParticleView p, const NeighborView nl, const PairHistoryView h,
                         const PartnerShareView share, const PairParams* params, int n_materials,
                         const int32_t* bond_of_slot, const uint8_t* bond_broken, double dt) {
  const int n = p.n;
  ODEM_FOR(p, nl, h, share, params, bond_of_slot, bond_broken)
  for (int i = 0; i < n; ++i) {
    const Vec3 xi = load3(p.x, p.y, p.z, i);
    const Vec3 vi = load3(p.vx, p.vy, p.vz, i);
    const Vec3 wi = load3(p.wx, p.wy, p.wz, i);
    const double ri = p.radius[i];
    const double inv_mi = p.inv_mass[i];
    const int row = p.material[i] * n_materials;
    Vec3 f_i{0.0, 0.0, 0.0}, t_i{0.0, 0.0, 0.0};
    for (int s = nl.start[i]; s < nl.start[i + 1]; ++s) {
      const int j = nl.partner[s];
      const Vec3 d = xi - load3(p.x, p.y, p.z, j);
      const double rj = p.radius[j];
      const double radsum = ri + rj;
      const double rsq = dot(d, d);
      bool bonded = false;
      if constexpr (HasBonds) bonded = bond_of_slot[s] >= 0 && !bond_broken[bond_of_slot[s]];
      if (rsq >= radsum * radsum || bonded) {
        if (share.touching[s]) {  // contact just ended: forget its history, zero its share
          share.touching[s] = 0;
          h.shear_x[s] = h.shear_y[s] = h.shear_z[s] = 0.0;
          h.roll_x[s] = h.roll_y[s] = h.roll_z[s] = 0.0;
          const int q = nl.rev_pos[s];
          share.fx[q] = share.fy[q] = share.fz[q] = 0.0;
          share.tx[q] = share.ty[q] = share.tz[q] = 0.0;
        }
        continue;
      }
      const double dist = std::sqrt(rsq);
      const Vec3 nrm = (1.0 / dist) * d;
      const double overlap = radsum - dist;
      const double r_eff = ri * rj / radsum;
      const double inv_sum = inv_mi + p.inv_mass[j];
      const double m_eff = inv_sum > 0.0 ? 1.0 / inv_sum : 0.0;  // two fixed grains: no damping
      const double ci = ri - 0.5 * overlap, cj = rj - 0.5 * overlap;
      const Vec3 wj = load3(p.wx, p.wy, p.wz, j);
      const Vec3 v_rel =
          vi - load3(p.vx, p.vy, p.vz, j) - cross(ci * wi + cj * wj, nrm);
      const PairParams& pp = params[row + p.material[j]];

      Vec3 shear{h.shear_x[s], h.shear_y[s], h.shear_z[s]};
      const HertzMindlinResult c =
          hertz_mindlin_force(nrm, overlap, v_rel, r_eff, m_eff, pp, dt, shear);
      h.shear_x[s] = shear.x; h.shear_y[s] = shear.y; h.shear_z[s] = shear.z;

      Vec3 roll{h.roll_x[s], h.roll_y[s], h.roll_z[s]};
      const Vec3 m_r = rolling_resistance_torque<Rolling>(nrm, wi - wj, r_eff, c.fn, c.k_t,
                                                          pp.rolling_friction, dt, roll);
      if constexpr (Rolling == RollingModel::epsd2) {
        h.roll_x[s] = roll.x; h.roll_y[s] = roll.y; h.roll_z[s] = roll.z;
      }

      const Vec3 f = c.fn * nrm + c.ft;
      const Vec3 n_x_ft = cross(nrm, c.ft);
      f_i += f;
      t_i += m_r - ci * n_x_ft;
      const Vec3 t_j = -cj * n_x_ft - m_r;
      const int q = nl.rev_pos[s];
      share.fx[q] = -f.x; share.fy[q] = -f.y; share.fz[q] = -f.z;
      share.tx[q] = t_j.x; share.ty[q] = t_j.y; share.tz[q] = t_j.z;
      share.touching[s] = 1;
    }
    store3(p.fx, p.fy, p.fz, i, f_i);
    store3(p.tx, p.ty, p.tz, i, t_i);
  }
}

}  // namespace odem
