// Verlet neighbour list with skin, half (each pair once) and in CSR layout.
//
// A pair (i, j) is listed once, under the particle of lower storage index ("owner"), when the
// centre distance is below r_i + r_j + skin, unless both are ghosts (kFlagGhost: copies of
// other MPI ranks' particles; their pair is that rank's). The list is valid until some particle has moved
// more than skin/2 since the build. The slots are stored in two regions: first the "near" slots
// of every owner (pairs touching at the build), then the "far" ones (the others), each region in
// owner order (start / far_start). So every partner lies after its owner, within about one
// layer of cells: the pair kernel's window of partners reaches forward only (perf/RESULTS.md:
// the 200k bed's pair kernel is faster than with the owner of lower global id). The contact
// history of a pair (tangential and rolling springs) is defined for the owner's side; when a
// re-sort makes the other particle the owner, the build carries it over negated (the same
// contact seen from the other side).
//
// Contact storage (history, "touching" flag, partner share) is held only where a contact can
// be: every near slot s has contact c = s; a far slot has none until it starts to touch, when
// claim_far_contacts() gives it one from a pool after the near contacts (c = near + 0, 1, ...,
// in slot order, so the assignment is deterministic). In a dense bed most far pairs never touch
// before the next build: the list holds a few bytes for each of them instead of a history and a
// share. The pool starts at a fraction of the near slots (pool_capacity) and grows when full.
//
// The reverse lists give, for every particle, the slots where it is the partner, in ascending
// slot order, one for each region: the force kernel writes the partner's share of near slot s
// at rev_pos[s], its place in the near list, so that the assembly sums each particle's near
// shares from one contiguous range rev_start[j] .. rev_start[j+1]; a far slot's share is at its
// contact, and the far list names the slots, or the contact itself once the slot has claimed
// one (rev_far_entry: the assembly then reads it in place, with no lookup in far_contact). No
// atomics, and the result does not depend on thread count or device.
//
// The views the kernels receive (NeighborView; CpuPairView, the CPU pair kernel's own part), the
// encodings of owns_far_contact (FarContact) and rev_far_entry, and the lookups the kernels
// share: kernels/neighbor/neighbor_view.h.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "kernels/neighbor/cell_sort.h"
#include "kernels/core/device_array.h"
#include "kernels/core/particles.h"
#include "kernels/core/scan.h"
#include "kernels/neighbor/neighbor_view.h"

namespace odem {

class PairHistory {
 public:
  static constexpr int kFields = 6;
  void resize(std::size_t n) { for (auto& a : f_) a.resize(n); }
  PairHistoryView view() {
    PairHistoryView v = view_of(f_);
    v.keep_ended = reset_ == HistoryReset::at_rebuild;
    return v;
  }
  void set_reset(HistoryReset r) { reset_ = r; }
  DeviceArray<double>& field(int k) { return f_[k]; }
  // The history fields in six other per-slot arrays (NeighborList::build).
  static PairHistoryView view_of(DeviceArray<double>* f) {
    return {f[0].data(), f[1].data(), f[2].data(), f[3].data(), f[4].data(), f[5].data()};
  }
  void swap(DeviceArray<double>* other) { for (int k = 0; k < kFields; ++k) f_[k].swap(other[k]); }
  template <class F>
  void for_each_array(const std::string& prefix, F&& f) {
    for (int k = 0; k < kFields; ++k) f(prefix + std::to_string(k), f_[k]);
  }
  std::size_t bytes() const {
    std::size_t b = 0;
    for (auto& a : f_) b += a.bytes();
    return b;
  }

 private:
  DeviceArray<double> f_[kFields];
  HistoryReset reset_ = HistoryReset::at_separation;
};

class NeighborList {
 public:
  // The pool at a build: pool_fraction of the near slots, at least kMinPool, at most the far
  // slots (claim_far_contacts grows it when the far slots start more contacts before the next).
  static constexpr long kMinPool = 64;
  static constexpr long kParallelClaims = 1024;  // fewer claims take one CPU thread
  static long pool_capacity(long near, long far, double pool_fraction) {
    const double wanted = std::ceil(pool_fraction * static_cast<double>(near));
    const long pool = wanted < static_cast<double>(far) ? static_cast<long>(wanted) : far;
    return std::min(far, std::max(kMinPool, pool));
  }

  // Builds the list for particles already sorted by cell (cell c holds storage indices
  // cell_start[c] .. cell_start[c+1]). `order` maps new storage index -> index at the previous
  // build (-1: none, a particle new to this MPI rank), and is used to carry the contact history
  // over. `spare` are six arrays the caller
  // does not need across the rebuild (the partner shares, rewritten by every force pass): the
  // new history is built in them and they get the old history's storage back, so no second
  // history is held. Returns the number of pairs.
  long build(const CellGrid& grid, const int32_t* cell_start, const ParticleView& p, double skin,
             const int32_t* order, bool carry_history, DeviceArray<double>* spare,
             double pool_fraction) {
    const int n = p.n;
    const int32_t near_pairs = build_slots(grid, cell_start, p, skin);
    const int32_t pairs = read_from_device(new_far_start_.data() + n);
    const long pool = pool_capacity(near_pairs, pairs - near_pairs, pool_fraction);
    const long contacts = near_pairs + pool;
    for (int k = 0; k < PairHistory::kFields; ++k) spare[k].resize(contacts);
    PairHistoryView nh = PairHistory::view_of(spare);
    // Only near slots carry a history: a far pair does not touch now, so a history it had
    // belongs to a contact that has just ended.
    if (carry_history && pairs_ > 0) {
      carry_history_over(n, order, nh);
    } else {
      zero_history(nh, 0, near_pairs);
    }
    zero_history(nh, near_pairs, contacts);  // the pool
    start_.swap(new_start_);
    far_start_.swap(new_far_start_);
    partner_.swap(new_partner_);
    history_.swap(spare);
    pairs_ = pairs;
    near_ = near_pairs;
    pool_ = pool;
    claimed_ = 0;
    far_contact_.resize(pairs - near_pairs);
    int32_t* fc = far_contact_.data();
    const long far = pairs - near_pairs;
    ODEM_FOR(fc)
    for (long f = 0; f < far; ++f) fc[f] = kNoContact;
    zero_claims(far);
    build_reverse(n);
    return pairs;
  }

  // Gives the far slots the pair kernel marked kStartsContact (in contact now, none yet) their
  // contacts from the pool, in slot order; a pool too small grows first (`shares` and
  // `touching`, the other per-contact arrays, grow with it). Returns the first new contact: the
  // new ones are those from it on (start_far_contacts, kernels/loops/pair_forces.h).
  int32_t claim_far_contacts(long wanted, DeviceArray<double>* shares, DeviceArray<uint8_t>& touching) {
    if (claimed_ + wanted > pool_) {
      const long pool = std::max(2 * pool_, claimed_ + wanted);
      const long old_contacts = near_ + pool_, contacts = near_ + pool;
      for (int k = 0; k < PairHistory::kFields; ++k) {
        grow_keeping(history_.field(k), old_contacts, contacts);
        grow_keeping(shares[k], old_contacts, contacts);
      }
      grow_keeping(touching, old_contacts, contacts);
      pool_ = pool;
    }
    // By chunks of far slots: the exclusive scan of their marks (counted by the pair kernel),
    // then the contacts.
    const long far = pairs_ - near_;
    const int chunks = static_cast<int>((far + kClaimChunk - 1) / kClaimChunk);
    const int32_t near = near_;
    chunk_offset_.resize(chunks + 1);
    int32_t* count = chunk_count_.data();
    int32_t* offset = chunk_offset_.data();
#if defined(ODEM_OFFLOAD_DEVICE)
    scan_(count, offset, chunks);
#else
    offset[0] = 0;  // host memory: a few entries
    for (int b = 0; b < chunks; ++b) offset[b + 1] = offset[b] + count[b];
#endif
    const int32_t first = near + static_cast<int32_t>(claimed_);
    const NeighborView nl = view();
    ODEM_FOR_IF(wanted > kParallelClaims, nl, count, offset)
    for (int b = 0; b < chunks; ++b) {
      if (count[b] == 0) continue;
      count[b] = 0;
      const long lo = b * kClaimChunk, hi = lo + kClaimChunk < far ? lo + kClaimChunk : far;
      int32_t c = first + offset[b];
      for (long f = lo; f < hi; ++f) {
        if (nl.far_contact[f] != kStartsContact) continue;
        const int j = nl.partner[near + f];
        for (int k = nl.rev_far_start[j]; k < nl.rev_far_start[j + 1]; ++k)
          if (nl.rev_far_entry[k] == far_entry_of_slot(static_cast<int32_t>(f))) {  // one is f's
            nl.rev_far_entry[k] = far_entry_of_contact(c);
            break;
          }
        nl.far_contact[f] = c++;
        ODEM_ATOMIC_WRITE  // a partner's slots may lie in several chunks
        nl.has_far_share[j] = 1;
      }
    }
    claimed_ += wanted;
    return first;
  }
  long pool() const { return pool_; }

  NeighborView view() {
    NeighborView v;
    v.start = start_.data();
    v.far_start = far_start_.data();
    v.partner = partner_.data();
    v.rev_start = rev_start_.data();
    v.rev_pos = rev_pos_.data();
    v.far_contact = far_contact_.data();
    v.rev_far_start = rev_far_start_.data();
    v.rev_far_entry = rev_far_entry_.data();
    v.has_far_share = has_far_share_.data();
    v.owns_far_contact = owns_far_contact_.data();
    v.direct_sum = direct_sum_.data();
    v.claims = chunk_count_.data();
    return v;
  }
  CpuPairView cpu_pair_view() const { return {owner_in_block_.data(), parts_}; }
  PairHistory& history() { return history_; }
  // The list and its history (checkpoints); adopt_sizes() after they were replaced rebuilds the
  // reverse lists and the flags, which follow from them. Earlier formats: a checkpoint
  // without far_start holds every slot in the near region (with_far = false); one without
  // far_contact holds a history for every slot (adopt_slot_history() first).
  template <class F>
  void for_each_array(F&& f) {
    f("neighbors.start", start_);
    f("neighbors.far_start", far_start_);
    f("neighbors.partner", partner_);
    f("neighbors.far_contact", far_contact_);
    history_.for_each_array("neighbors.history.", f);
  }
  void adopt_sizes(bool with_far) {
    pairs_ = static_cast<long>(partner_.size());
    const int n = static_cast<int>(start_.size()) - 1;
    if (!with_far) {
      far_start_.resize(n + 1);
      int32_t* far_start = far_start_.data();
      const int32_t pairs = static_cast<int32_t>(pairs_);
      ODEM_FOR(far_start)
      for (int i = 0; i <= n; ++i) far_start[i] = pairs;
      far_contact_.resize(0);
    }
    near_ = read_from_device(far_start_.data());
    pool_ = static_cast<long>(history_.field(0).size()) - near_;
    const long far = pairs_ - near_;
    const int32_t* fc = far_contact_.data();
    long claimed = 0;
    ODEM_FOR_REDUCE(+ : claimed, fc)
    for (long f = 0; f < far; ++f) claimed += fc[f] >= 0;
    claimed_ = claimed;
    zero_claims(far);
    build_reverse(n);
  }
  // A history of every slot and `touching` (slot order) from a checkpoint of the earlier
  // format become the contact storage: the far slots in contact claim contacts in slot order,
  // in a pool of the size a build would give.
  void adopt_slot_history(DeviceArray<uint8_t>& touching, double pool_fraction) {
    const long pairs = static_cast<long>(partner_.size());
    const int32_t near = read_from_device(far_start_.data());
    std::vector<uint8_t> t(pairs);
    touching.download(t.data(), pairs);
    std::vector<int32_t> fc(pairs - near, kNoContact);
    long claimed = 0;
    for (long f = 0; f < pairs - near; ++f)
      if (t[near + f]) fc[f] = near + static_cast<int32_t>(claimed++);
    const long contacts =
        near + std::max(claimed, pool_capacity(near, pairs - near, pool_fraction));
    std::vector<double> h(pairs), out(contacts);
    for (int k = 0; k < PairHistory::kFields; ++k) {  // the caller checked the lengths
      history_.field(k).download(h.data(), pairs);
      std::fill(out.begin(), out.end(), 0.0);
      std::copy(h.begin(), h.begin() + near, out.begin());
      for (long f = 0; f < pairs - near; ++f)
        if (fc[f] >= 0) out[fc[f]] = h[near + f];
      history_.field(k).resize(contacts);
      history_.field(k).upload(out.data(), contacts);
    }
    std::vector<uint8_t> tc(contacts, 0);
    std::copy(t.begin(), t.begin() + near, tc.begin());
    for (long f = 0; f < pairs - near; ++f)
      if (fc[f] >= 0) tc[fc[f]] = 1;
    touching.resize(contacts);
    touching.upload(tc.data(), contacts);
    far_contact_.resize(fc.size());
    far_contact_.upload(fc.data(), fc.size());
  }
  long pairs() const { return pairs_; }
  long direct_sums() const { return direct_sums_; }  // particles with direct_sum = 1
  std::size_t stored_slots() const { return partner_.size(); }  // before adopt_sizes()
  // Contact storage: the near slots, then the pool.
  long contacts() const { return near_ + pool_; }
  long near_pairs() const { return near_; }
  std::size_t bytes() const {
    return start_.bytes() + far_start_.bytes() + partner_.bytes() + rev_start_.bytes() +
           rev_pos_.bytes() + far_contact_.bytes() + rev_far_start_.bytes() +
           rev_far_entry_.bytes() + history_.bytes() + count_.bytes() + count_far_.bytes() +
           new_start_.bytes() + new_far_start_.bytes() + new_partner_.bytes() +
           chunk_count_.bytes() + chunk_offset_.bytes() + has_far_share_.bytes() +
           owns_far_contact_.bytes() + direct_sum_.bytes() + owner_in_block_.bytes() +
           scan_.bytes();
  }

 private:
  void zero_claims(long far) {
    const int chunks = static_cast<int>((far + kClaimChunk - 1) / kClaimChunk);
    chunk_count_.resize(chunks);
    int32_t* count = chunk_count_.data();
    ODEM_FOR(count)
    for (int b = 0; b < chunks; ++b) count[b] = 0;
  }

  // The slots of a build, into new_start_, new_far_start_ and new_partner_: the candidates of
  // each owner counted (near: touching now, far: the others), scanned into the two regions, then
  // placed. Returns the number of near slots.
  int32_t build_slots(const CellGrid& grid, const int32_t* cell_start, const ParticleView& p,
                      double skin) {
    const int n = p.n;
    count_.resize(n);
    count_far_.resize(n);
    new_start_.resize(n + 1);
    new_far_start_.resize(n + 1);
    int32_t* count = count_.data();
    int32_t* count_far = count_far_.data();
    int32_t* start = new_start_.data();
    int32_t* far_start = new_far_start_.data();

    ODEM_FOR(p, grid, cell_start, count, count_far)
    for (int i = 0; i < n; ++i) {
      int near = 0, far = 0;
      for_each_candidate(grid, cell_start, p, skin, i, [&](int, double rsq, double radsum) {
        const bool touching = pair_overlaps(rsq, radsum);
        near += touching;
        far += !touching;
      });
      count[i] = near;
      count_far[i] = far;
    }
    scan_(count, start, n);
    scan_(count_far, far_start, n);
    const int32_t near_pairs = read_from_device(start + n);
    ODEM_FOR(far_start)
    for (int i = 0; i <= n; ++i) far_start[i] += near_pairs;
    const int32_t pairs = read_from_device(far_start + n);
    new_partner_.resize(pairs);
    int32_t* partner = new_partner_.data();
    ODEM_FOR(p, grid, cell_start, start, far_start, partner)
    for (int i = 0; i < n; ++i) {
      int s = start[i], sf = far_start[i];
      for_each_candidate(grid, cell_start, p, skin, i, [&](int j, double rsq, double radsum) {
        partner[pair_overlaps(rsq, radsum) ? s++ : sf++] = j;
      });
    }
    return near_pairs;
  }

  // The history of the new near slots (new_start_, new_partner_) into nh: each pair's contact
  // in the current list (order: new storage index -> old), or zero if it had none.
  void carry_history_over(int n, const int32_t* order, const PairHistoryView& nh) {
    NeighborView nv;  // the new slots: start and partner are all the loop reads of them
    nv.start = new_start_.data();
    nv.partner = new_partner_.data();
    PairHistoryView oh = history_.view();
    const NeighborView ov = view();
    const int32_t old_near = near_;
    ODEM_FOR(nv, ov, order, nh, oh)
    for (int i = 0; i < n; ++i) {
      const int oi = order[i];
      for (int s = nv.start[i]; s < nv.start[i + 1]; ++s) {
        const int oj = order[nv.partner[s]];
        // The pair was listed under oi, or under oj (then its history is j's side: negated);
        // a particle new to this rank (old index -1) brings its history itself
        // (host/engine/rank_exchange.h).
        int found = oi < 0 || oj < 0 ? -1 : contact_of_pair(ov, old_near, oi, oj);
        double side = 1.0;
        if (found < 0 && oi >= 0 && oj >= 0) found = contact_of_pair(ov, old_near, oj, oi), side = -1.0;
        if (found >= 0) {
          nh.shear_x[s] = side * oh.shear_x[found]; nh.shear_y[s] = side * oh.shear_y[found];
          nh.shear_z[s] = side * oh.shear_z[found]; nh.roll_x[s] = side * oh.roll_x[found];
          nh.roll_y[s] = side * oh.roll_y[found]; nh.roll_z[s] = side * oh.roll_z[found];
        } else {
          nh.shear_x[s] = nh.shear_y[s] = nh.shear_z[s] = 0.0;
          nh.roll_x[s] = nh.roll_y[s] = nh.roll_z[s] = 0.0;
        }
      }
    }
  }

  // a of size from grows to size to, keeping its first `from` entries; the new ones are zero.
  template <class T>
  static void grow_keeping(DeviceArray<T>& a, long from, long to) {
    DeviceArray<T> grown(to);
    T* dst = grown.data();
    const T* src = a.data();
    ODEM_FOR(dst, src)
    for (long k = 0; k < to; ++k) dst[k] = k < from ? src[k] : T(0);
    a.swap(grown);
  }

  static void zero_history(const PairHistoryView& h, long from, long to) {
    ODEM_FOR(h)
    for (long c = from; c < to; ++c) {
      h.shear_x[c] = h.shear_y[c] = h.shear_z[c] = 0.0;
      h.roll_x[c] = h.roll_y[c] = h.roll_z[c] = 0.0;
    }
  }

  template <class F>
  static void for_each_candidate(const CellGrid& g, const int32_t* cell_start,
                                 const ParticleView& p, double skin, int i, F&& f) {
    const double xi = p.x[i], yi = p.y[i], zi = p.z[i], ri = p.radius[i];
    const bool ghost_i = (p.flags[i] & kFlagGhost) != 0;
    const int cx = cell_x(g, xi), cy = cell_y(g, yi), cz = cell_z(g, zi);
    for (int z = cz - 1; z <= cz + 1; ++z) {
      if (z < 0 || z >= g.nz) continue;
      for (int y = cy - 1; y <= cy + 1; ++y) {
        if (y < 0 || y >= g.ny) continue;
        const int row = (z * g.ny + y) * g.nx;
        const int x0 = cx > 0 ? cx - 1 : 0, x1 = cx + 1 < g.nx ? cx + 1 : g.nx - 1;
        // Cells x0..x1 of one row are contiguous in storage.
        const int first = cell_start[row + x0] > i ? cell_start[row + x0] : i + 1;
        for (int j = first; j < cell_start[row + x1 + 1]; ++j) {
          const double dx = xi - p.x[j], dy = yi - p.y[j], dz = zi - p.z[j];
          const double radsum = ri + p.radius[j], cut = radsum + skin;
          const double rsq = dx * dx + dy * dy + dz * dz;
          if (rsq < cut * cut && !(ghost_i && (p.flags[j] & kFlagGhost))) f(j, rsq, radsum);
        }
      }
    }
  }

  // The slots of one region as a reverse list: keys[k] (k < m) is the partner of the region's
  // k-th slot; afterwards the k of partner j are slot[rev_start[j]] .. slot[rev_start[j+1] - 1],
  // in ascending order (so force sums have a fixed order).
  void reverse_list(const int32_t* keys, long m, int n, DeviceArray<int32_t>& rev_start,
                    DeviceArray<int32_t>& slots) {
    count_far_.resize(n);  // free after the build's scans
    rev_start.resize(n + 1);
    slots.resize(m);
    int32_t* rc = count_far_.data();
    int32_t* rs = rev_start.data();
    int32_t* slot = slots.data();
    ODEM_FOR(rc)
    for (int j = 0; j < n; ++j) rc[j] = 0;
    ODEM_FOR(keys, rc)
    for (long k = 0; k < m; ++k) {
      ODEM_ATOMIC_UPDATE
      rc[keys[k]] += 1;
    }
    scan_(rc, rs, n);
    place_by_key(keys, m, rs, rc, n, slot);
    ODEM_FOR(rs, slot)
    for (int j = 0; j < n; ++j) {
      for (int a = rs[j] + 1; a < rs[j + 1]; ++a) {
        const int32_t v = slot[a];
        int b = a - 1;
        while (b >= rs[j] && slot[b] > v) {
          slot[b + 1] = slot[b];
          --b;
        }
        slot[b + 1] = v;
      }
    }
  }

  // direct_sum: the CPU pair kernel splits its owner blocks into one part per thread; it adds
  // the near partner shares of particle j into j's force itself when every owner of a near
  // slot with partner j is in j's part (one thread then writes them all, in owner order, into
  // a sum from zero: the order of the reverse list). The others (the particles at the start of
  // a part reached from the part before), and every particle in the device builds, have their
  // shares stored at rev_pos and summed by the assembly in the same order, so the results do
  // not depend on which way a particle goes (perf/RESULTS.md: the shares' round trip through
  // memory was the pair kernel's largest remaining cost on the 200k bed).
  void mark_direct_sums(int n) {
    direct_sum_.resize(n);
    uint8_t* direct = direct_sum_.data();
#if defined(ODEM_OFFLOAD_DEVICE)
    ODEM_FOR(direct)
    for (int j = 0; j < n; ++j) direct[j] = 0;
    direct_sums_ = 0;
#else
    parts_ = omp_get_max_threads();
    const int32_t* start = start_.data();
    const int32_t* partner = partner_.data();
    std::fill(direct, direct + n, uint8_t{1});
    for (int t = 0; t + 1 < parts_; ++t) {  // host memory; one pass over the near slots
      const int i0 = part_first_owner(n, parts_, t), i1 = part_first_owner(n, parts_, t + 1);
      for (int i = i0; i < i1; ++i)
        for (int s = start[i]; s < start[i + 1]; ++s)
          if (partner[s] >= i1) direct[partner[s]] = 0;
    }
    direct_sums_ = std::count(direct, direct + n, uint8_t{1});
#endif
  }

  // The reverse lists and the flags, from start_, far_start_, partner_, far_contact_ and
  // claimed_.
  void build_reverse(int n) {
    const long far = pairs_ - near_;
#if !defined(ODEM_OFFLOAD_DEVICE)
    owner_in_block_.resize(pairs_);
    const NeighborView ov = view();
    uint8_t* own = owner_in_block_.data();
    ODEM_FOR(ov, own)
    for (int i = 0; i < n; ++i)
      for (int r = 0; r < 2; ++r)
        for (int s = region_start(ov, r)[i]; s < region_start(ov, r)[i + 1]; ++s)
          own[s] = static_cast<uint8_t>(i % kOwnerBlock);
#endif
    // Near: the sorted slots (in scratch that is free after a build), inverted into rev_pos.
    reverse_list(partner_.data(), near_, n, rev_start_, new_partner_);
    rev_pos_.resize(near_);
    int32_t* rs = rev_start_.data();
    int32_t* slot = new_partner_.data();
    int32_t* pos = rev_pos_.data();
    ODEM_FOR(rs, slot, pos)
    for (int j = 0; j < n; ++j)
      for (int k = rs[j]; k < rs[j + 1]; ++k) pos[slot[k]] = k;
    // Far: the entries are the far slots f (far_entry_of_slot(f) = f) until those with a
    // contact are named by it below.
    reverse_list(partner_.data() + near_, far, n, rev_far_start_, rev_far_entry_);
    mark_direct_sums(n);
    has_far_share_.resize(n);
    owns_far_contact_.resize(n);
    const NeighborView nl = view();
    if (claimed_ == 0) {  // a build (or a checkpoint without far contacts): no flag is set
      ODEM_FOR(nl)
      for (int j = 0; j < n; ++j) {
        nl.has_far_share[j] = 0;
        nl.owns_far_contact[j] = FarContact::none;
      }
      return;
    }
    ODEM_FOR(nl)
    for (int j = 0; j < n; ++j) {
      uint8_t any = 0;
      for (int k = nl.rev_far_start[j]; k < nl.rev_far_start[j + 1]; ++k) {
        const int32_t c = nl.far_contact[slot_of_far_entry(nl.rev_far_entry[k])];
        if (c >= 0) nl.rev_far_entry[k] = far_entry_of_contact(c);
        any |= c >= 0;
      }
      nl.has_far_share[j] = any;
      uint8_t owns = 0;
      for (int s = nl.far_start[j]; s < nl.far_start[j + 1]; ++s)
        owns |= nl.far_contact[s - nl.far_start[0]] >= 0;
      nl.owns_far_contact[j] = owns ? FarContact::holds : FarContact::none;
    }
  }

  DeviceArray<int32_t> start_, far_start_, partner_, rev_start_, rev_pos_, far_contact_,
      rev_far_start_, rev_far_entry_;
  DeviceArray<int32_t> count_, count_far_, new_start_, new_far_start_, new_partner_;
  DeviceArray<int32_t> chunk_count_, chunk_offset_;
  DeviceArray<uint8_t> has_far_share_, direct_sum_, owner_in_block_;
  DeviceArray<FarContact> owns_far_contact_;
  PairHistory history_;
  ExclusiveScan scan_;
  long pairs_ = 0, near_ = 0, pool_ = 0, claimed_ = 0, direct_sums_ = 0;
  int parts_ = 1;
};

}  // namespace odem
