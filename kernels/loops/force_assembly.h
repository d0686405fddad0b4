// Completes the force and torque on each particle after the pair, bond and wall kernels: adds
// the partner shares of its pairs (its near slots: one contiguous range of the reverse list,
// unless the CPU pair kernel or start_far_contacts added them; then its far slots that hold a
// contact; fixed order), its
// bond shares (HasBonds), its wall contacts (HasWalls, kernels/loops/wall_forces.h) and gravity, then
// applies the second half-kick of velocity Verlet (kernels/loops/integrator.h). dt_kick is the kick's
// step (0 when only the forces are wanted, as at start-up).
// dt_drift > 0 goes on with the next step's first half-kick and drift (kick_and_drift_particle,
// the same arithmetic as kick_and_drift: the results do not change) while the particle is in
// registers, and returns the largest squared displacement; the caller asks for it when nothing
// needs the state between the two steps (output, guards). The completed force and torque are
// stored only without it, at the end of a call's steps: with it, nothing reads them before the
// next pair kernel overwrites them (assembly 6 % faster on the 200k bed, perf/RESULTS.md).
#pragma once
#include <cstdint>

#include "kernels/loops/bonds.h"
#include "kernels/loops/integrator.h"
#include "kernels/neighbor/neighbor_list.h"
#include "kernels/loops/pair_forces.h"
#include "kernels/core/particles.h"
#include "kernels/neighbor/wall_list.h"

namespace odem {

// The bonds of each particle, by global id (kernels/loops/bonds.h, BondArrays).
struct BondsOfParticle {
  const int32_t* start;
  const int32_t* entry;
};

ODEM_DEVICE_BEGIN
// Particle i: its force and torque completed, then its second half-kick (and, with dt_drift,
// the next first half-kick and drift: returns its squared displacement, else 0).
template <bool HasWalls, bool HasBonds>
ODEM_ALWAYS_INLINE double assemble_particle(const ParticleView p, const NeighborView nl,
                                          const PartnerShareView share, const BondView bonds,
                                          const BondsOfParticle bonds_of, const WallListView wl,
                                          Vec3 gravity, double dt_kick, double dt_drift, int i) {
  Vec3 f = load3(p.fx, p.fy, p.fz, i);
  Vec3 t = load3(p.tx, p.ty, p.tz, i);
  // The near partner shares, unless the CPU pair kernel (direct_sum) or start_far_contacts
  // (FarContact::started) added them.
  const bool started = nl.owns_far_contact[i] == FarContact::started;
  const bool near_shares = !nl.direct_sum[i] && !started;
  if (started) nl.owns_far_contact[i] = FarContact::holds;
  const ForceAndTorque s = near_partner_shares(nl, share, i, near_shares);
  if (near_shares) {
    f = f + s.f;
    t = t + s.t;
  }
  for (int k = nl.rev_far_start[i]; nl.has_far_share[i] && k < nl.rev_far_start[i + 1]; ++k) {
    const int32_t e = nl.rev_far_entry[k];
    if (!far_entry_is_contact(e)) continue;  // a far slot without a contact: no share
    const int c = contact_of_far_entry(e);
    f += Vec3{share.fx[c], share.fy[c], share.fz[c]};
    t += Vec3{share.tx[c], share.ty[c], share.tz[c]};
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
  if constexpr (HasWalls) {
    for (int k = wl.start[i]; k < wl.start[i + 1]; ++k) {  // in wall order
      if (!wl.touching[k]) continue;
      f += load3(wl.fx, wl.fy, wl.fz, k);
      t += load3(wl.tx, wl.ty, wl.tz, k);
    }
  }
  const double inv_m = p.inv_mass[i];
  if (inv_m > 0.0) f += (1.0 / inv_m) * gravity;
  half_kick(p, i, f, t, dt_kick);
  if (dt_drift > 0.0) return kick_and_drift_particle(p, i, f, t, dt_drift);
  store3(p.fx, p.fy, p.fz, i, f);
  store3(p.tx, p.ty, p.tz, i, t);
  return 0.0;
}
ODEM_DEVICE_END

#if !defined(ODEM_OFFLOAD_DEVICE)
constexpr int kAssemblyBlock = 1024;  // particles per block on the CPU

// CPU: particles i0 .. i1. A function of its own so that the views are locals (in the parallel
// loop's body their pointers would be reloaded after every store).
template <bool HasWalls, bool HasBonds>
double assemble_block(const ParticleView p, const NeighborView nl, const PartnerShareView share,
                      const BondView bonds, const BondsOfParticle bonds_of, const WallListView wl,
                      Vec3 gravity, double dt_kick, double dt_drift, int i0, int i1) {
  double max_disp2 = 0.0;
  for (int i = i0; i < i1; ++i) {
    const double d2 = assemble_particle<HasWalls, HasBonds>(
        p, nl, share, bonds, bonds_of, wl, gravity, dt_kick, dt_drift, i);
    max_disp2 = d2 > max_disp2 ? d2 : max_disp2;
  }
  return max_disp2;
}
#endif

// Returns the largest squared displacement of the drift (dt_drift > 0), else 0.
template <bool HasWalls, bool HasBonds>
double assemble_forces_and_kick(const ParticleView p, const NeighborView nl,
                                const PartnerShareView share, const BondView bonds,
                                const BondsOfParticle bonds_of, const WallListView wl,
                                Vec3 gravity, double dt_kick, double dt_drift) {
  const int n = p.n;
  double max_disp2 = 0.0;
#if defined(ODEM_OFFLOAD_DEVICE)
  ODEM_FOR_REDUCE(max : max_disp2, p, nl, share, bonds, bonds_of, wl, gravity)
  for (int i = 0; i < n; ++i) {
    const double d2 = assemble_particle<HasWalls, HasBonds>(
        p, nl, share, bonds, bonds_of, wl, gravity, dt_kick, dt_drift, i);
    max_disp2 = d2 > max_disp2 ? d2 : max_disp2;
  }
#else
  const int n_blocks = (n + kAssemblyBlock - 1) / kAssemblyBlock;
#pragma omp parallel for schedule(static) reduction(max : max_disp2)
  for (int b = 0; b < n_blocks; ++b) {
    const int i0 = b * kAssemblyBlock, i1 = i0 + kAssemblyBlock < n ? i0 + kAssemblyBlock : n;
    const double d2 = assemble_block<HasWalls, HasBonds>(
        p, nl, share, bonds, bonds_of, wl, gravity, dt_kick, dt_drift, i0, i1);
    max_disp2 = d2 > max_disp2 ? d2 : max_disp2;
  }
#endif
  return max_disp2;
}

}  // namespace odem
