// Completes the force and torque on each particle after the pair and bond kernels: adds the
// partner shares of its pairs (one contiguous range of the reverse list, fixed order), its bond shares (HasBonds), the wall
// contacts (HasWalls) and gravity, then applies the
// second half-kick of velocity Verlet (kernels/integrator.h). dt advances the wall-contact
// history; dt_kick is the kick's step (0 when only the forces are wanted, as at start-up).
#pragma once
#include <cstdint>

#include "bonds.h"
#include "contact_params.h"
#include "hertz_mindlin.h"
#include "integrator.h"
#include "neighbor_list.h"
#include "pair_forces.h"
#include "particles.h"
#include "rolling_resistance.h"
#include "walls.h"

namespace odem {

// Per (wall, particle) contact history, index w * n + i.
struct WallHistoryView {
  double *shear_x, *shear_y, *shear_z;
  double *roll_x, *roll_y, *roll_z;
  uint8_t* touching;
};

// The bonds of each particle, by global id (kernels/bonds.h, BondArrays).
struct BondsOfParticle {
  const int32_t* start;
  const int32_t* entry;
};

ODEM_DEVICE_BEGIN
// Particle i: its force and torque completed, then its second half-kick.
template <RollingModel Rolling, bool HasWalls, bool HasBonds>
ODEM_ALWAYS_INLINE void assemble_particle(const ParticleView p, const NeighborView nl,
                                          const PartnerShareView share, const BondView bonds,
                                          const BondsOfParticle bonds_of, const Wall* walls,
                                          int n_walls, const WallHistoryView wh,
                                          const PairParams* params, int n_materials,
                                          Vec3 gravity, double dt, double dt_kick, int i) {
  const int n = p.n;
  Vec3 f = load3(p.fx, p.fy, p.fz, i);
  Vec3 t = load3(p.tx, p.ty, p.tz, i);
  for (int k = nl.rev_start[i]; k < nl.rev_start[i + 1]; ++k) {  // zero where not in contact
    f += Vec3{share.fx[k], share.fy[k], share.fz[k]};
    t += Vec3{share.tx[k], share.ty[k], share.tz[k]};
  }
  if constexpr (HasBonds) {
    const int64_t g = p.gid[i];
    for (int e = bonds_of.start[g]; e < bonds_of.start[g + 1]; ++e) {
      const int k = bonds_of.entry[e] >> 1;
      const Vec3 fk{bonds.f_x[k], bonds.f_y[k], bonds.f_z[k]};
      if (bonds_of.entry[e] & 1) {
        f -= fk;
        t += Vec3{bonds.tj_x[k], bonds.tj_y[k], bonds.tj_z[k]};
      } else {
        f += fk;
        t += Vec3{bonds.ti_x[k], bonds.ti_y[k], bonds.ti_z[k]};
      }
    }
  }
  const double inv_m = p.inv_mass[i];
  if constexpr (HasWalls) {
    const Vec3 xi = load3(p.x, p.y, p.z, i);
    const Vec3 vi = load3(p.vx, p.vy, p.vz, i);
    const Vec3 wi = load3(p.wx, p.wy, p.wz, i);
    const double ri = p.radius[i];
    const int row = p.material[i] * n_materials;
    for (int w = 0; w < n_walls; ++w) {
      const int hk = w * n + i;
      double dist;
      Vec3 nrm;
      if (!wall_may_touch(walls[w], xi, ri) || !wall_distance(walls[w], xi, dist, nrm) ||
          dist >= ri) {
        if (wh.touching[hk]) {
          wh.touching[hk] = 0;
          wh.shear_x[hk] = wh.shear_y[hk] = wh.shear_z[hk] = 0.0;
          wh.roll_x[hk] = wh.roll_y[hk] = wh.roll_z[hk] = 0.0;
        }
        continue;
      }
      const double overlap = ri - dist;
      const double ci = ri - 0.5 * overlap;
      const Vec3 v_rel = vi - ci * cross(wi, nrm);
      const PairParams& pp = params[row + walls[w].material];
      Vec3 shear{wh.shear_x[hk], wh.shear_y[hk], wh.shear_z[hk]};
      const HertzMindlinResult c =
          hertz_mindlin_force(nrm, overlap, v_rel, ri, inv_m > 0.0 ? 1.0 / inv_m : 0.0, pp, dt,
                              shear);
      wh.shear_x[hk] = shear.x; wh.shear_y[hk] = shear.y; wh.shear_z[hk] = shear.z;
      Vec3 roll{wh.roll_x[hk], wh.roll_y[hk], wh.roll_z[hk]};
      const Vec3 m_r = rolling_resistance_torque<Rolling>(nrm, wi, ri, c.fn, c.k_t,
                                                          pp.rolling_friction, dt, roll);
      if constexpr (Rolling == RollingModel::epsd2) {
        wh.roll_x[hk] = roll.x; wh.roll_y[hk] = roll.y; wh.roll_z[hk] = roll.z;
      }
      wh.touching[hk] = 1;
      f += c.fn * nrm + c.ft;
      t += m_r - ci * cross(nrm, c.ft);
    }
  }
  if (inv_m > 0.0) f += (1.0 / inv_m) * gravity;
  store3(p.fx, p.fy, p.fz, i, f);
  store3(p.tx, p.ty, p.tz, i, t);
  half_kick(p, i, f, t, dt_kick);
}
ODEM_DEVICE_END

#if !defined(ODEM_OFFLOAD_DEVICE)
constexpr int kAssemblyBlock = 1024;  // particles per block on the CPU

// CPU: particles i0 .. i1. A function of its own so that the views are locals, which the byte
// stores to the wall flags cannot alias (in the parallel loop's body they would be reloaded).
template <RollingModel Rolling, bool HasWalls, bool HasBonds>
void assemble_block(const ParticleView p, const NeighborView nl, const PartnerShareView share,
                    const BondView bonds, const BondsOfParticle bonds_of, const Wall* walls,
                    int n_walls, const WallHistoryView wh, const PairParams* params,
                    int n_materials, Vec3 gravity, double dt, double dt_kick, int i0, int i1) {
  for (int i = i0; i < i1; ++i)
    assemble_particle<Rolling, HasWalls, HasBonds>(p, nl, share, bonds, bonds_of, walls, n_walls,
                                                   wh, params, n_materials, gravity, dt, dt_kick,
                                                   i);
}
#endif

template <RollingModel Rolling, bool HasWalls, bool HasBonds>
void assemble_forces_and_kick(const ParticleView p, const NeighborView nl,
                              const PartnerShareView share, const BondView bonds,
                              const BondsOfParticle bonds_of, const Wall* walls, int n_walls,
                              const WallHistoryView wh, const PairParams* params, int n_materials,
                              Vec3 gravity, double dt, double dt_kick) {
  const int n = p.n;
#if defined(ODEM_OFFLOAD_DEVICE)
  ODEM_FOR(p, nl, share, bonds, bonds_of, walls, wh, params, gravity)
  for (int i = 0; i < n; ++i)
    assemble_particle<Rolling, HasWalls, HasBonds>(p, nl, share, bonds, bonds_of, walls, n_walls,
                                                   wh, params, n_materials, gravity, dt, dt_kick,
                                                   i);
#else
  const int n_blocks = (n + kAssemblyBlock - 1) / kAssemblyBlock;
#pragma omp parallel for schedule(static)
  for (int b = 0; b < n_blocks; ++b) {
    const int i0 = b * kAssemblyBlock, i1 = i0 + kAssemblyBlock < n ? i0 + kAssemblyBlock : n;
    assemble_block<Rolling, HasWalls, HasBonds>(p, nl, share, bonds, bonds_of, walls, n_walls, wh,
                                                params, n_materials, gravity, dt, dt_kick, i0, i1);
  }
#endif
}

}  // namespace odem
