// The views of the neighbour list (kernels/neighbor/neighbor_list.h, which builds and owns it)
// that the kernels receive, its encodings (the far-contact state of an owner, the entries of
// the far reverse list) and the lookups every kernel shares.
#pragma once
#include <cstdint>

#include "kernels/core/parallel.h"

namespace odem {

// The far-contact state of owner i (owns_far_contact[i]), one byte a particle.
enum class FarContact : uint8_t {
  none = 0,      // no far slot of i holds a contact (set by the build, build_reverse)
  holds = 1,     // some far slot of i holds a contact (build_reverse; the assembly, from started)
  starting = 2,  // a far slot of i starts to touch at this step: set by the pair kernel
                 // (mark_far_contact, kernels/loops/pair_forces.h) until start_far_contacts
  started = 3,   // start_far_contacts computed i's new contacts and added i's near partner
                 // shares; the assembly leaves those out and sets holds
                 // (kernels/loops/force_assembly.h)
};

// The view of the list that every kernel receives, device kernels included.
struct NeighborView {
  int32_t* start = nullptr;          // n + 1: near slots of owner i are start[i] .. start[i+1]
  int32_t* far_start = nullptr;      // n + 1: far slots of owner i; far_start[0] = near slots
  int32_t* partner = nullptr;        // storage index of the partner j of each slot
  int32_t* rev_start = nullptr;      // n + 1: near slots of partner j: rev_start[j] .. [j+1]
  int32_t* rev_pos = nullptr;        // near slot s: the place of its share in that list
  int32_t* far_contact = nullptr;    // far slot s: its contact at far_contact[s - near];
                                     // kNoContact, or kStartsContact from the pair kernel
                                     // until the claim
  int32_t* rev_far_start = nullptr;  // n + 1: far slots of partner j: rev_far_start[j] .. [j+1]
  int32_t* rev_far_entry = nullptr;  // that list: one entry a far slot (far_entry_* below)
  uint8_t* has_far_share = nullptr;  // n: 1 once a far slot with partner j holds a contact
  FarContact* owns_far_contact = nullptr;  // n: owner i's far contacts (FarContact)
  uint8_t* direct_sum = nullptr;     // n: 1 where the CPU pair kernel sums j's near partner
                                     // shares itself (mark_direct_sums); 0: they go through the
                                     // reverse list (always, in the device builds, whose
                                     // assembly and start_far_contacts read it too)
  int32_t* claims = nullptr;         // far slots marked kStartsContact in each chunk of
                                     // kClaimChunk
};

// What only the CPU pair kernel (kernels/loops/pair_forces.h, pair_forces_of_block) reads: kept
// out of NeighborView, which the device kernels receive. Empty in the device builds.
struct CpuPairView {
  const uint8_t* owner_in_block = nullptr;  // each slot's owner i as i % kOwnerBlock
  int parts = 1;  // its owners in this many parts (part_first_owner), one thread's work each
};

ODEM_DEVICE_BEGIN
constexpr long kClaimChunk = 1024;  // far slots per chunk (one device thread) when contacts are claimed
ODEM_DEVICE_END

// Owners per block of the CPU pair kernel (kernels/loops/pair_forces.h), which finds the owner of a
// slot from its block's first owner and owner_in_block.
constexpr int kOwnerBlock = 256;

// CPU pair kernel: the first owner of part t (n for t = parts) when the n owners, in blocks of
// kOwnerBlock, are split into `parts` contiguous runs of whole blocks, one thread's work each.
inline int part_first_owner(int n, int parts, int t) {
  const long n_blocks = (n + kOwnerBlock - 1) / kOwnerBlock;
  const int i = static_cast<int>(n_blocks * t / parts) * kOwnerBlock;
  return i < n ? i : n;
}

ODEM_DEVICE_BEGIN
constexpr int32_t kNoContact = -1, kStartsContact = -2;

// An entry of rev_far_entry names far slot f = s - near while the slot holds no contact, and
// contact c (as ~c < 0) once it holds one (far_contact[f] = c), so the assembly reads the
// share in place.
inline int32_t far_entry_of_slot(int32_t f) { return f; }
inline int32_t far_entry_of_contact(int32_t c) { return ~c; }
inline bool far_entry_is_contact(int32_t e) { return e < 0; }
inline int32_t contact_of_far_entry(int32_t e) { return ~e; }  // e a contact's entry
inline int32_t slot_of_far_entry(int32_t e) { return e; }      // e a slot's entry

// Whether a pair overlaps: centre distance^2 rsq below (r_i + r_j)^2.
inline bool pair_overlaps(double rsq, double radsum) { return rsq < radsum * radsum; }

// The slots of owner i are two ranges, near (region 0) then far (region 1):
//   for (int r = 0; r < 2; ++r)
//     for (int s = region_start(nl, r)[i]; s < region_start(nl, r)[i + 1]; ++s) ...
// (plain loops rather than a helper taking a lambda: GCC 12's nvptx compiler fails on those.)
inline const int32_t* region_start(const NeighborView& nl, int region) {
  return region ? nl.far_start : nl.start;
}

// The contact of slot s (history and touching flag at that index), -1 if it has none; near is
// the number of near slots (far_start[0]).
inline int contact_of_slot(const NeighborView& nl, int near, int s) {
  return s < near ? s : nl.far_contact[s - near];
}

// The contact of the slot of owner i with partner j, -1 if i lists no such slot or it has none.
inline int contact_of_pair(const NeighborView& nl, int near, int i, int j) {
  for (int r = 0; r < 2; ++r)
    for (int k = region_start(nl, r)[i]; k < region_start(nl, r)[i + 1]; ++k)
      if (nl.partner[k] == j) return contact_of_slot(nl, near, k);
  return -1;
}

// Whether an intact bond holds slot s (no contact force then, though the pair overlaps).
template <bool HasBonds>
inline bool held_by_bond(int s, const int32_t* bond_of_slot, const uint8_t* bond_broken) {
  if constexpr (HasBonds) return bond_of_slot[s] >= 0 && !bond_broken[bond_of_slot[s]];
  (void)s, (void)bond_of_slot, (void)bond_broken;
  return false;
}
ODEM_DEVICE_END

// When the springs of a pair contact that stopped touching are cleared ([contact] history_reset):
//   at_separation  (default) at once: a pair that touches again starts from zero springs.
//   at_rebuild     at the next neighbour-list build, as LIGGGHTS 3.8 does with its default
//                  contact distance factor 1 (pair_gran_base.h: surfacesClose, which clears the
//                  history, runs only for rsq < factor^2 radsum^2 when rsq >= radsum^2 - never
//                  with factor 1; neigh_gran.cpp carries a history at a build only for pairs that
//                  touch then). A pair that parts and touches again before the next build resumes
//                  its old springs: the result depends on when the lists are rebuilt (the skin),
//                  which is why it is not the default. Walls clear at separation in both (LIGGGHTS
//                  fix_wall_gran.cpp, post_force_primitive).
enum class HistoryReset { at_separation = 0, at_rebuild = 1 };
inline constexpr const char* kHistoryResetNames[] = {"at_separation", "at_rebuild"};

// History of a pair contact, one entry per contact. All zero while the pair does not touch,
// unless keep_ended (history_reset = at_rebuild) keeps an ended contact's until the next build.
struct PairHistoryView {
  double *shear_x, *shear_y, *shear_z;  // tangential spring xi (m), owner's side
  double *roll_x, *roll_y, *roll_z;     // rolling spring torque M_r (N m) on the owner (EPSD2)
  bool keep_ended = false;              // an ended contact keeps its springs (at_rebuild)
};

}  // namespace odem
