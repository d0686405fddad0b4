// Particle-particle contact forces over the half neighbour list.
//
// For every owner i and listed partner j in contact (centre distance below r_i + r_j):
//   n = (x_i - x_j)/|x_i - x_j|, overlap d = r_i + r_j - |x_i - x_j|,
//   R* = r_i r_j/(r_i + r_j), m* = m_i m_j/(m_i + m_j),
//   lever arms c_i = r_i - d/2, c_j = r_j - d/2 (centre to contact point),
//   contact-point relative velocity v = v_i - v_j - (c_i w_i + c_j w_j) x n,
//   force on i F = F_n n + F_t, on j -F, torque on i -c_i n x F_t + M_r, on j -c_j n x F_t - M_r
//   (F_n, F_t, M_r: the contact law, kernels/contact/contact_models.h), as LIGGGHTS-PUBLIC 3.8
//   (pair_gran_base.h compute_force, the contact when rsq < (r_i + r_j)^2; surface_model_default.h
//   surfacesIntersect, the lever arms and the relative velocity).
// The owner's share goes straight into its force/torque; the partner's share is written at the
// slot's place in the reverse list (near slots) or at its contact (far slots that claimed one,
// kernels/neighbor/neighbor_list.h) and summed per particle in kernels/loops/force_assembly.h; a
// slot not in contact holds a zero share there. The CPU kernel adds a near slot's partner share
// straight into the partner's force instead, where one thread writes all of them (direct_sum).
// A far slot that starts to touch is only marked by the kernel (it has no contact storage yet);
// the contacts are claimed after it (NeighborList::claim_far_contacts) and start_far_contacts
// computes their forces. Templated on the rolling model so a scene pays only for the model it
// uses, and on HasBonds: pairs joined by an intact bond get no contact force (the bond carries
// them, kernels/loops/bonds.h); once it breaks they collide normally.
//
// Two loop shapes over the same contact law (pair_contact_force) and the same contact logic
// (contact_step: touch or not, a contact ended or a far one started), chosen per target; both
// are at the end of this file, side by side (compute_pair_forces' target region, pair_forces_of_block):
//   device builds  one thread per owner, its slots in turn (GPU threads hide the latency);
//   CPU build      per block of owners, the touching near slots are first gathered into a small
//                  batch, then the batch is computed in one `simd` loop (AVX lanes instead of a
//                  chain of dependent square roots and divisions per contact, no branch on "in
//                  contact"); then the block's far slots that hold a contact, batched the
//                  same way.
// Both sum each owner's forces in the same order (near slots, then far slots, each in slot
// order): the results agree bitwise.
#pragma once
#include <cstdint>

#include "kernels/loops/bonds.h"
#include "kernels/contact/contact_models.h"
#include "kernels/neighbor/neighbor_list.h"
#include "kernels/core/particles.h"

namespace odem {

// Partner's share of each pair force: a near slot s's at rev_pos[s], a far slot's at its contact;
// zero while not in contact. touching[c] is 1 while contact c (kernels/neighbor/neighbor_list.h) touches.
struct PartnerShareView {
  double *fx, *fy, *fz, *tx, *ty, *tz;
  uint8_t* touching;
};

ODEM_DEVICE_BEGIN

// Contact c stops touching: its history is forgotten (unless h.keep_ended: history_reset =
// at_rebuild, kernels/neighbor/neighbor_view.h) and its partner share (at q) zeroed.
inline void end_pair_contact(int c, int q, const PairHistoryView& h, const PartnerShareView& share) {
  if (!h.keep_ended) {
    h.shear_x[c] = h.shear_y[c] = h.shear_z[c] = 0.0;
    h.roll_x[c] = h.roll_y[c] = h.roll_z[c] = 0.0;
  }
  share.fx[q] = share.fy[q] = share.fz[q] = 0.0;
  share.tx[q] = share.ty[q] = share.tz[q] = 0.0;
}

struct PairContactResult {
  Vec3 f;    // force on i (j gets -f)
  Vec3 t_i;  // torque on i
  Vec3 t_j;  // torque on j
};

// The contact law of contact c (owner i, partner j, d = x_i - x_j, rsq = |d|^2 < (r_i + r_j)^2):
// advances its springs and returns the force and torques. Always inlined: the CPU batch
// loop vectorises only with the body in place.
template <class Law>
ODEM_ALWAYS_INLINE PairContactResult pair_contact_force(const ParticleView p, int i, int j,
                                                        int c, Vec3 d, double rsq,
                                                        const PairHistoryView h,
                                                        const PairParams* params,
                                                        int n_materials, SpringSteps dt) {
  const double ri = p.radius[i], rj = p.radius[j];
  const double radsum = ri + rj;
  const double dist = std::sqrt(rsq);
  const Vec3 nrm = (1.0 / dist) * d;
  const double overlap = radsum - dist;
  const double r_eff = ri * rj / radsum;
  const double inv_sum = p.inv_mass[i] + p.inv_mass[j];
  const double m_eff = inv_sum > 0.0 ? 1.0 / inv_sum : 0.0;  // two fixed grains: no damping
  const double ci = ri - 0.5 * overlap, cj = rj - 0.5 * overlap;
  const Vec3 wi = load3(p.wx, p.wy, p.wz, i), wj = load3(p.wx, p.wy, p.wz, j);
  const Vec3 v_rel = load3(p.vx, p.vy, p.vz, i) - load3(p.vx, p.vy, p.vz, j) -
                     cross(ci * wi + cj * wj, nrm);
  const PairParams& pp = params[p.material[i] * n_materials + p.material[j]];

  const double mr2_eff = reduced_rolling_inertia(p.inv_mass[i], ri, p.inv_mass[j], rj);

  Vec3 shear{h.shear_x[c], h.shear_y[c], h.shear_z[c]};
  Vec3 roll{h.roll_x[c], h.roll_y[c], h.roll_z[c]};
  const ContactForce cf = contact_law<Law>(nrm, overlap, v_rel, wi - wj, r_eff, m_eff, mr2_eff,
                                           pp, dt, shear, roll);
  h.shear_x[c] = shear.x; h.shear_y[c] = shear.y; h.shear_z[c] = shear.z;
  if constexpr (Law::Rolling::has_spring) {
    h.roll_x[c] = roll.x; h.roll_y[c] = roll.y; h.roll_z[c] = roll.z;
  }

  const Vec3 n_x_ft = cross(nrm, cf.ft);
  return {cf.fn * nrm + cf.ft, cf.m_r - ci * n_x_ft, -cj * n_x_ft - cf.m_r};
}

inline void store_partner_share(const PartnerShareView& share, int q, Vec3 f, Vec3 t_j) {
  share.fx[q] = -f.x; share.fy[q] = -f.y; share.fz[q] = -f.z;
  share.tx[q] = t_j.x; share.ty[q] = t_j.y; share.tz[q] = t_j.z;
}

struct ForceAndTorque {
  Vec3 f, t;
};

// The near partner shares of particle j (its reverse list, in owner order) summed from zero
// (if wanted, else zero): the order in which the CPU pair kernel sums them for the particles it
// takes itself (direct_sum), so that both ways agree bitwise once the sum is added to the
// force. `wanted` is a loop condition, not an `if` around the loop: GCC 12's nvptx compiler
// crashes on that in the assembly.
inline ForceAndTorque near_partner_shares(const NeighborView& nl, const PartnerShareView& share,
                                          int j, bool wanted) {
  ForceAndTorque s{{0.0, 0.0, 0.0}, {0.0, 0.0, 0.0}};
  for (int k = nl.rev_start[j]; wanted && k < nl.rev_start[j + 1]; ++k) {  // 0 if not touching
    s.f += Vec3{share.fx[k], share.fy[k], share.fz[k]};
    s.t += Vec3{share.tx[k], share.ty[k], share.tz[k]};
  }
  return s;
}

// Far slot f of owner i starts to touch: marked for claim_far_contacts and start_far_contacts.
inline void mark_far_contact(const NeighborView& nl, int f, int i) {
  nl.far_contact[f] = kStartsContact;
  nl.owns_far_contact[i] = FarContact::starting;
  ODEM_ATOMIC_UPDATE
  nl.claims[f / kClaimChunk] += 1;
}

// The place of slot s's partner share: share_place[s] for a near slot (share_place = rev_pos),
// its contact c for a far slot (share_place = nullptr).
inline int share_place_of(const int32_t* share_place, int s, int c) {
  return share_place ? share_place[s] : c;
}

// The contact logic of slot s (owner i), the one place for both loop shapes: the slot touches
// when its pair overlaps (`overlaps`) and no intact bond holds it (kernels/loops/bonds.h).
// With a contact c (its partner share at share_place_of): one that stopped touching is ended
// (history and share cleared), touching[c] = whether it touches, and the result says whether
// its force is due. A far slot without one (c < 0; only where MayLackContact) that touches is
// marked to start one (mark_far_contact, counted in `started`): no force yet, the result is
// false. Near slots mostly overlap: both tests without a branch; where far slots come
// (MayLackContact) most do not, and the bond is looked up only for those that do.
template <bool HasBonds, bool MayLackContact>
ODEM_ALWAYS_INLINE bool contact_step(const NeighborView& nl, const PairHistoryView& h,
                                     const PartnerShareView& share, const int32_t* bond_of_slot,
                                     const uint8_t* bond_broken, uint8_t overlaps, int s, int c,
                                     const int32_t* share_place, int i, int near,
                                     long& started) {
  const uint8_t touch =
      MayLackContact ? (overlaps && !held_by_bond<HasBonds>(s, bond_of_slot, bond_broken))
                     : (overlaps & !held_by_bond<HasBonds>(s, bond_of_slot, bond_broken));
  if constexpr (MayLackContact) {
    if (c < 0) {
      if (touch) {
        mark_far_contact(nl, s - near, i);
        ++started;
      }
      return false;
    }
  }
  if (share.touching[c] > touch)  // just ended
    end_pair_contact(c, share_place_of(share_place, s, c), h, share);
  share.touching[c] = touch;
  return touch;
}

// Slot s (owner i, partner j) one at a time (the device shape, start_far_contacts): its
// contact_step (c: its contact, c < 0 a far slot without one; share_place: as there), then the
// force of a contact that touches (pc) and its partner share stored. Returns whether pc holds
// a force.
template <class Law, bool HasBonds>
inline bool slot_contact(const ParticleView p, const NeighborView nl, const PairHistoryView h,
                         const PartnerShareView share, const PairParams* params, int n_materials,
                         const int32_t* bond_of_slot, const uint8_t* bond_broken, SpringSteps dt,
                         int i, int j, int s, int c, const int32_t* share_place,
                         long& started, PairContactResult& pc) {
  const Vec3 d = load3(p.x, p.y, p.z, i) - load3(p.x, p.y, p.z, j);
  const double rsq = dot(d, d);
  if (!contact_step<HasBonds, true>(nl, h, share, bond_of_slot, bond_broken,
                                    pair_overlaps(rsq, p.radius[i] + p.radius[j]), s, c,
                                    share_place, i, nl.far_start[0], started))
    return false;
  pc = pair_contact_force<Law>(p, i, j, c, d, rsq, h, params, n_materials, dt);
  store_partner_share(share, share_place_of(share_place, s, c), pc.f, pc.t_j);
  return true;
}

ODEM_DEVICE_END

#if !defined(ODEM_OFFLOAD_DEVICE)
constexpr int kPairBlock = kOwnerBlock;  // owners per block (one thread's unit of work)
constexpr int kPairBatch = 512;  // slots per window, touching slots per simd pass

// CPU: the rows of a batch's results, out[row][c] for its touching slot c (batch_contact), and
// of a block's owner sums, acc[row][i - i0] (the first owner_rows rows).
namespace batch_row {
enum : int {
  f_x, f_y, f_z,     // force on the owner (the partner's is its negative)
  ti_x, ti_y, ti_z,  // torque on the owner
  tj_x, tj_y, tj_z,  // torque on the partner (near slots; a far slot's share is stored at once)
  rows
};
constexpr int owner_rows = tj_x;  // f and t_i: the owner's share
}  // namespace batch_row

// CPU: touching slot s (owner i) of a batch; its owner's force and torque go to out[f_x ..
// ti_z][c]. A near slot's contact is s, and its partner torque goes to out[tj_x .. tj_z][c]
// (add_near_share after the simd loop); a far slot's (Far) contact and share are at its contact.
// A function of its own so that the simd loop calling it holds no local structs (GCC
// vectorises only then).
template <class Law, bool Far>
ODEM_ALWAYS_INLINE void batch_contact(const ParticleView p, const NeighborView nl,
                                      const PairHistoryView h, const PartnerShareView share,
                                      const PairParams* params, int n_materials, SpringSteps dt, int s,
                                      int i, int near, int c, double (*out)[kPairBatch]) {
  using namespace batch_row;
  const int j = nl.partner[s];
  const int contact = Far ? nl.far_contact[s - near] : s;
  const Vec3 d = load3(p.x, p.y, p.z, i) - load3(p.x, p.y, p.z, j);
  const PairContactResult pc =
      pair_contact_force<Law>(p, i, j, contact, d, dot(d, d), h, params, n_materials, dt);
  out[f_x][c] = pc.f.x; out[f_y][c] = pc.f.y; out[f_z][c] = pc.f.z;
  out[ti_x][c] = pc.t_i.x; out[ti_y][c] = pc.t_i.y; out[ti_z][c] = pc.t_i.z;
  if constexpr (Far) {
    store_partner_share(share, contact, pc.f, pc.t_j);
  } else {
    out[tj_x][c] = pc.t_j.x; out[tj_y][c] = pc.t_j.y; out[tj_z][c] = pc.t_j.z;
  }
}

// CPU: the partner's share of touching near slot s (force -out[f_*][c], torque out[tj_*][c]):
// added into the partner's force where the kernel sums its shares itself (direct_sum, from
// zero, in owner order: kernels/neighbor/neighbor_list.h), else stored in the reverse list.
ODEM_ALWAYS_INLINE void add_near_share(const ParticleView& p, const NeighborView& nl,
                                       const PartnerShareView& share, int s,
                                       const double (*out)[kPairBatch], int c) {
  using namespace batch_row;
  const int j = nl.partner[s];
  if (nl.direct_sum[j]) {
    p.fx[j] -= out[f_x][c]; p.fy[j] -= out[f_y][c]; p.fz[j] -= out[f_z][c];
    p.tx[j] += out[tj_x][c]; p.ty[j] += out[tj_y][c]; p.tz[j] += out[tj_z][c];
  } else {
    store_partner_share(share, nl.rev_pos[s], Vec3{out[f_x][c], out[f_y][c], out[f_z][c]},
                        Vec3{out[tj_x][c], out[tj_y][c], out[tj_z][c]});
  }
}

// CPU: overlaps[k] = whether the pair of slot w0 + k (k < m, owners of the block from i0, slot
// s's owner i0 + own[s]: CpuPairView::owner_in_block) overlaps, in one simd loop.
inline void window_overlaps(const ParticleView& p, const NeighborView& nl, const uint8_t* own,
                            int i0, int w0, int m, uint8_t* overlaps) {
#pragma omp simd
  for (int k = 0; k < m; ++k) {
    const int a = i0 + own[w0 + k], b = nl.partner[w0 + k];
    const double dx = p.x[a] - p.x[b], dy = p.y[a] - p.y[b], dz = p.z[a] - p.z[b];
    overlaps[k] = pair_overlaps(dx * dx + dy * dy + dz * dz, p.radius[a] + p.radius[b]);
  }
}

// CPU: the forces of a batch of touching slots (owners batch_owner) in one simd loop, then the
// owners' shares added to acc (owners from i0) in slot order, and the near slots' partner
// shares (add_near_share).
template <class Law, bool Far>
ODEM_ALWAYS_INLINE void batch_forces(const ParticleView& p, const NeighborView& nl,
                                     const PairHistoryView& h, const PartnerShareView& share,
                                     const PairParams* params, int n_materials, SpringSteps dt,
                                     const int32_t* batch, const int32_t* batch_owner, int count,
                                     int near, int i0, double (*acc)[kPairBlock]) {
  double out[batch_row::rows][kPairBatch];
#pragma omp simd
  for (int c = 0; c < count; ++c)
    batch_contact<Law, Far>(p, nl, h, share, params, n_materials, dt, batch[c],
                                batch_owner[c], near, c, out);
  for (int c = 0; c < count; ++c) {
    for (int k = 0; k < batch_row::owner_rows; ++k) acc[k][batch_owner[c] - i0] += out[k][c];
    if constexpr (!Far) add_near_share(p, nl, share, batch[c], out, c);
  }
}

// CPU: opens the partner window of block i0 .. i1: the particles it reaches first, from
// *fetched_to up to its highest partner (*fetched_to moves past them). Their partner state is
// prefetched into L1, and the force and torque of those in this part (below part_end) are
// zeroed: the near shares summed into them (add_near_share) start there. A thread's owners
// come in storage order and their partners lie within about one layer of cells after them, so
// this is the leading edge of the window: one stretch of storage per block. Without the
// prefetch a particle's state is first read as someone's partner, 12 scattered misses that go
// to memory once the bed is larger than the last-level cache (perf/RESULTS.md: the 200k bed's
// pair kernel 1.2x faster; the 50k bed, which fits, unchanged).
inline void open_partner_window(const ParticleView& p, const NeighborView& nl, int i0, int i1,
                                int part_end, int* fetched_to) {
  int hi = i1 - 1;
  for (int s = nl.start[i0]; s < nl.start[i1]; ++s) hi = nl.partner[s] > hi ? nl.partner[s] : hi;
  for (int s = nl.far_start[i0]; s < nl.far_start[i1]; ++s)
    hi = nl.partner[s] > hi ? nl.partner[s] : hi;
  const int from = *fetched_to > i0 ? *fetched_to : i0;
  for (int k = from & ~7; k <= hi; k += 8) {  // 8 doubles a cache line
    const double* fields[] = {p.x,  p.y,  p.z,  p.radius, p.vx,      p.vy,
                              p.vz, p.wx, p.wy, p.wz,     p.inv_mass};
    for (const double* a : fields) __builtin_prefetch(a + k, 0, 3);
    if ((k & 15) == 0) __builtin_prefetch(p.material + k, 0, 3);  // 16 int32 a line
    if ((k & 63) == 0) __builtin_prefetch(nl.direct_sum + k, 0, 3);
  }
  const int zero_to = hi + 1 < part_end ? hi + 1 : part_end;
  for (int k = from; k < zero_to; ++k) {
    p.fx[k] = p.fy[k] = p.fz[k] = 0.0;
    p.tx[k] = p.ty[k] = p.tz[k] = 0.0;
  }
  *fetched_to = hi + 1 > from ? hi + 1 : from;
}

// CPU: the owners' sums of block i0 .. i1 (acc, left zero) into their force and torque; where
// the kernel sums the near partner shares itself (direct_sum), after those (near partner
// shares + own = own + near partner shares, the order of the assembly).
inline void store_block_sums(const ParticleView& p, const NeighborView& nl, int i0, int i1,
                             double (*acc)[kPairBlock]) {
  using namespace batch_row;
  for (int k = i0; k < i1; ++k) {
    Vec3 f{acc[f_x][k - i0], acc[f_y][k - i0], acc[f_z][k - i0]};
    Vec3 t{acc[ti_x][k - i0], acc[ti_y][k - i0], acc[ti_z][k - i0]};
    for (int a = 0; a < owner_rows; ++a) acc[a][k - i0] = 0.0;
    if (nl.direct_sum[k]) {
      f = load3(p.fx, p.fy, p.fz, k) + f;
      t = load3(p.tx, p.ty, p.tz, k) + t;
    }
    store3(p.fx, p.fy, p.fz, k, f);
    store3(p.tx, p.ty, p.tz, k, t);
  }
}
#endif

// ---- The two loop shapes of the pair kernel, side by side ----
// Both visit each owner's near slots, then its far slots, each in slot order, decide each
// slot with contact_step (the same touch test, end and start of contacts) and compute a
// touching contact with pair_contact_force; they differ in how the work is laid out:
//   compute_pair_forces   device builds (its target region): one thread per owner, a slot at a time, the owner's
//                         sums in registers (GPU threads hide the memory latency);
//   pair_forces_of_block  CPU build: a block of kPairBlock owners, its slots in windows of
//                         kPairBatch: the overlap tests in a simd loop, contact_step per slot
//                         in order (gathering the touching ones, with prefetches), then the
//                         gathered contacts' forces in a simd loop (batch_forces).


#if !defined(ODEM_OFFLOAD_DEVICE)
// CPU: the owners i0 .. i1 (one block), their near slots (a contiguous range for the block,
// kernels/neighbor/neighbor_list.h) in windows of kPairBatch: (1) the overlap test of every slot
// of the window in a simd loop, (2) contact_step per slot, gathering the touching ones in order,
// (3) their forces in a simd loop, (4) the owners' shares added in slot order; then the far
// slots in windows the same way, where only slots with a contact enter the batch and a slot
// that starts to touch is marked; last, each owner's force is its shares plus, where the
// kernel sums them (direct_sum), its near partner shares (store_block_sums). The step is bound
// by memory latency: (2) prefetches the history of the window and the partner shares stored
// in the reverse list (measured: pair kernel ~1.4x faster on the 50k bed), and the partners'
// state is fetched ahead (open_partner_window). own: CpuPairView::owner_in_block. acc: the
// owners' sums, zero on entry and left zero (cleared as they are read, not by a memset per
// block: 3 % of the kernel). Returns how many far slots it marked.
// Views by value: locals that the byte stores to `touching` cannot alias.
template <class Law, bool HasBonds>
long pair_forces_of_block(const ParticleView p, const NeighborView nl, const uint8_t* own,
                          const PairHistoryView h, const PartnerShareView share,
                          const PairParams* params, int n_materials, const int32_t* bond_of_slot,
                          const uint8_t* bond_broken, SpringSteps dt, int i0, int i1, int part_end,
                          int* fetched_to, double (*acc)[kPairBlock]) {
  open_partner_window(p, nl, i0, i1, part_end, fetched_to);
  int32_t batch[kPairBatch], batch_owner[kPairBatch];
  uint8_t overlaps[kPairBatch];
  const int end = nl.start[i1];
  long wanted = 0;
  for (int w0 = nl.start[i0]; w0 < end; w0 += kPairBatch) {
    const int m = end - w0 < kPairBatch ? end - w0 : kPairBatch;
    window_overlaps(p, nl, own, i0, w0, m, overlaps);
    int count = 0;
    for (int k = 0; k < m; k += 8) {  // near slots mostly touch: all their history
      const int s = w0 + k;
      __builtin_prefetch(h.shear_x + s, 1); __builtin_prefetch(h.shear_y + s, 1);
      __builtin_prefetch(h.shear_z + s, 1); __builtin_prefetch(h.roll_x + s, 1);
      __builtin_prefetch(h.roll_y + s, 1); __builtin_prefetch(h.roll_z + s, 1);
    }
    for (int k = 0; k < m; ++k) {
      const int s = w0 + k;  // a near slot's contact is s
      const bool touch = contact_step<HasBonds, false>(
          nl, h, share, bond_of_slot, bond_broken, overlaps[k], s, s, nl.rev_pos, 0, 0, wanted);
      if (touch && !nl.direct_sum[nl.partner[s]]) {
        const int q = nl.rev_pos[s];
        __builtin_prefetch(share.fx + q, 1); __builtin_prefetch(share.fy + q, 1);
        __builtin_prefetch(share.fz + q, 1); __builtin_prefetch(share.tx + q, 1);
        __builtin_prefetch(share.ty + q, 1); __builtin_prefetch(share.tz + q, 1);
      }
      batch[count] = s;  // kept only if touching
      batch_owner[count] = i0 + own[s];
      count += touch;
    }
    batch_forces<Law, false>(p, nl, h, share, params, n_materials, dt, batch, batch_owner,
                                 count, 0, i0, acc);
  }
  const int near = nl.far_start[0], far_end = nl.far_start[i1];
  for (int w0 = nl.far_start[i0]; w0 < far_end; w0 += kPairBatch) {
    const int m = far_end - w0 < kPairBatch ? far_end - w0 : kPairBatch;
    window_overlaps(p, nl, own, i0, w0, m, overlaps);
    int count = 0;
    for (int k = 0; k < m; ++k) {
      const int s = w0 + k, c = nl.far_contact[s - near];
      if (c >= 0) {
        batch[count] = s;  // kept only if its contact touches
        batch_owner[count] = i0 + own[s];
      }
      count += contact_step<HasBonds, true>(nl, h, share, bond_of_slot, bond_broken, overlaps[k],
                                            s, c, nullptr, i0 + own[s], near, wanted);
    }
    batch_forces<Law, true>(p, nl, h, share, params, n_materials, dt, batch, batch_owner,
                                count, near, i0, acc);
  }
  store_block_sums(p, nl, i0, i1, acc);
  return wanted;
}
#endif

// Returns how many far slots start to touch (marked kStartsContact, kernels/neighbor/neighbor_list.h).
// cpu: the list's CPU-only part (NeighborList::cpu_pair_view; unused in the device builds).
template <class Law, bool HasBonds>
long compute_pair_forces(const ParticleView p, const NeighborView nl, const CpuPairView cpu,
                         const PairHistoryView h, const PartnerShareView share,
                         const PairParams* params, int n_materials, const int32_t* bond_of_slot,
                         const uint8_t* bond_broken, SpringSteps dt) {
  const int n = p.n;
  long wanted = 0;
#if defined(ODEM_OFFLOAD_DEVICE)
  (void)cpu;
  // Device: one thread per owner, its slots in turn, its sums in registers. (The body stays in
  // the target region: GCC 12's nvptx compiler crashes, ompdevlow, when it is a function.)
  ODEM_FOR_REDUCE(+ : wanted, p, nl, h, share, params, bond_of_slot, bond_broken)
  for (int i = 0; i < n; ++i) {
    const int near = nl.far_start[0];
    long started = 0;
    Vec3 f_i{0.0, 0.0, 0.0}, t_i{0.0, 0.0, 0.0};
    for (int r = 0; r < 2; ++r)
      for (int s = region_start(nl, r)[i]; s < region_start(nl, r)[i + 1]; ++s) {
        const int c = contact_of_slot(nl, near, s);
        PairContactResult pc;
        if (!slot_contact<Law, HasBonds>(p, nl, h, share, params, n_materials, bond_of_slot,
                                         bond_broken, dt, i, nl.partner[s], s, c,
                                         r == 0 ? nl.rev_pos : nullptr, started, pc))
          continue;
        f_i += pc.f;
        t_i += pc.t_i;
      }
    store3(p.fx, p.fy, p.fz, i, f_i);
    store3(p.tx, p.ty, p.tz, i, t_i);
    wanted += started;
  }
#else
  // The parts of direct_sum (kernels/neighbor/neighbor_list.h), each in block order by one thread.
#pragma omp parallel reduction(+ : wanted)
  for (int t = omp_get_thread_num(); t < cpu.parts; t += omp_get_num_threads()) {
    const int part_end = part_first_owner(n, cpu.parts, t + 1);
    int fetched_to = 0;  // this part's partner window has reached this storage index
    double acc[batch_row::owner_rows][kPairBlock] = {};
    for (int i0 = part_first_owner(n, cpu.parts, t); i0 < part_end; i0 += kPairBlock) {
      const int i1 = i0 + kPairBlock < n ? i0 + kPairBlock : n;
      wanted += pair_forces_of_block<Law, HasBonds>(
          p, nl, cpu.owner_in_block, h, share, params, n_materials, bond_of_slot, bond_broken,
          dt, i0, i1, part_end, &fetched_to, acc);
    }
  }
#endif
  return wanted;
}

// The contacts that far slots start at this step, after claim_far_contacts gave them storage
// (contacts `first` on): their forces, added to the owner's in slot order, after the kernel's
// and the owner's near partner shares (added here unless the kernel did, direct_sum; the
// assembly then leaves them out: FarContact::started).
template <class Law, bool HasBonds>
void start_far_contacts(const ParticleView p, const NeighborView nl, const PairHistoryView h,
                        const PartnerShareView share, const PairParams* params, int n_materials,
                        const int32_t* bond_of_slot, const uint8_t* bond_broken, int32_t first,
                        long started, SpringSteps dt) {
  const int n = p.n;
  ODEM_FOR_IF(started > NeighborList::kParallelClaims, p, nl, h, share, params, bond_of_slot,
              bond_broken)
  for (int i = 0; i < n; ++i) {
    if (nl.owns_far_contact[i] != FarContact::starting) continue;
    nl.owns_far_contact[i] = FarContact::started;
    const int near = nl.far_start[0];
    Vec3 f_i = load3(p.fx, p.fy, p.fz, i), t_i = load3(p.tx, p.ty, p.tz, i);
    const bool near_shares = !nl.direct_sum[i];
    const ForceAndTorque s = near_partner_shares(nl, share, i, near_shares);
    if (near_shares) {
      f_i = f_i + s.f;
      t_i = t_i + s.t;
    }
    long none = 0;  // these slots hold contacts: none starts
    for (int s = nl.far_start[i]; s < nl.far_start[i + 1]; ++s) {
      const int c = nl.far_contact[s - near];
      PairContactResult pc;
      if (c < first || !slot_contact<Law, HasBonds>(p, nl, h, share, params, n_materials,
                                                        bond_of_slot, bond_broken, dt, i,
                                                        nl.partner[s], s, c, nullptr, none,
                                                        pc))
        continue;
      f_i += pc.f;
      t_i += pc.t_i;
    }
    store3(p.fx, p.fy, p.fz, i, f_i);
    store3(p.tx, p.ty, p.tz, i, t_i);
  }
}

}  // namespace odem
