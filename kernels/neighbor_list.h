// Verlet neighbour list with skin, half (each pair once) and in CSR layout.
//
// A pair (i, j) is listed once, under the particle of lower global id ("owner"), when the centre
// distance is below r_i + r_j + skin. The list is valid until some particle has moved more than
// skin/2 since the build. The slots are stored in two regions: first the "near" slots of every
// owner (pairs touching at the build), then the "far" ones (the others), each region in owner
// order (start / far_start). In a dense bed most far pairs never touch before the next build, so
// the history of the far region is hardly ever read or written: the near region holds the
// history that every step uses, densely. Ownership by global id does not change when storage is re-sorted, so the
// contact history of a pair (tangential and rolling springs, defined for the owner's side) is
// carried over unchanged to the new list.
//
// The reverse list gives, for every particle, the slots where it is the partner, in ascending
// slot order: the force kernel writes the partner's share of slot s at rev_pos[s], the position
// of s in that list, so that a second pass sums each particle's shares from one contiguous range
// rev_start[j] .. rev_start[j+1], in a fixed order. No atomics, and the result does not depend on
// thread count or device.
#pragma once
#include <cstdint>
#include <string>

#include "cell_sort.h"
#include "device_array.h"
#include "particles.h"
#include "scan.h"

namespace odem {

struct NeighborView {
  int32_t* start;      // n + 1: near slots of owner i are start[i] .. start[i+1]
  int32_t* far_start;  // n + 1: far slots of owner i are far_start[i] .. far_start[i+1]
  int32_t* partner;    // storage index of the partner j of each slot
  int32_t* rev_start;  // n + 1: shares of partner j are at rev_start[j] .. rev_start[j+1]
  int32_t* rev_pos;    // where the share of each slot goes (ascending slot order per partner)
  int32_t* owner;      // the owner i of each slot
};

ODEM_DEVICE_BEGIN
// Whether a pair overlaps: centre distance^2 rsq below (r_i + r_j)^2.
inline bool pair_overlaps(double rsq, double radsum) { return rsq < radsum * radsum; }

// The slots of owner i are two ranges, near (region 0) then far (region 1):
//   for (int r = 0; r < 2; ++r)
//     for (int s = region_start(nl, r)[i]; s < region_start(nl, r)[i + 1]; ++s) ...
// (plain loops rather than a helper taking a lambda: GCC 12's nvptx compiler fails on those.)
inline const int32_t* region_start(const NeighborView& nl, int region) {
  return region ? nl.far_start : nl.start;
}
ODEM_DEVICE_END

// History of a pair contact, one entry per slot. All zero while the pair does not touch.
struct PairHistoryView {
  double *shear_x, *shear_y, *shear_z;  // tangential spring xi (m), owner's side
  double *roll_x, *roll_y, *roll_z;     // rolling spring torque M_r (N m) on the owner (EPSD2)
};

class PairHistory {
 public:
  static constexpr int kFields = 6;
  void resize(std::size_t n) { for (auto& a : f_) a.resize(n); }
  PairHistoryView view() { return view_of(f_); }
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
};

class NeighborList {
 public:
  // Builds the list for particles already sorted by cell (cell c holds storage indices
  // cell_start[c] .. cell_start[c+1]). `order` maps new storage index -> index at the previous
  // build, and is used to carry the contact history over. `spare` are six per-slot arrays the
  // caller does not need across the rebuild (the partner shares, rewritten by every force pass):
  // the new history is built in them and they get the old history's storage back, so no second
  // history is held. Returns the number of pairs.
  long build(const CellGrid& grid, const int32_t* cell_start, const ParticleView& p, double skin,
             const int32_t* order, bool carry_history, DeviceArray<double>* spare) {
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
      for_each_candidate(grid, cell_start, p, skin, i, [&](int, bool touching) {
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
      for_each_candidate(grid, cell_start, p, skin, i, [&](int j, bool touching) {
        partner[touching ? s++ : sf++] = j;
      });
    }
    const NeighborView nv{start, far_start, partner, nullptr, nullptr, nullptr};

    for (int k = 0; k < PairHistory::kFields; ++k) spare[k].resize(pairs);
    PairHistoryView nh = PairHistory::view_of(spare);
    if (carry_history && pairs_ > 0) {
      PairHistoryView oh = history_.view();
      const NeighborView ov = view();
      ODEM_FOR(nv, ov, order, nh, oh)
      for (int i = 0; i < n; ++i) {
        const int oi = order[i];
        for (int r = 0; r < 2; ++r)
          for (int s = region_start(nv, r)[i]; s < region_start(nv, r)[i + 1]; ++s) {
            const int oj = order[nv.partner[s]];
            int found = -1;
            for (int ro = 0; ro < 2; ++ro)
              for (int k = region_start(ov, ro)[oi]; k < region_start(ov, ro)[oi + 1]; ++k)
                if (ov.partner[k] == oj) found = k;
            if (found >= 0) {
              nh.shear_x[s] = oh.shear_x[found]; nh.shear_y[s] = oh.shear_y[found];
              nh.shear_z[s] = oh.shear_z[found]; nh.roll_x[s] = oh.roll_x[found];
              nh.roll_y[s] = oh.roll_y[found]; nh.roll_z[s] = oh.roll_z[found];
            } else {
              nh.shear_x[s] = nh.shear_y[s] = nh.shear_z[s] = 0.0;
              nh.roll_x[s] = nh.roll_y[s] = nh.roll_z[s] = 0.0;
            }
          }
      }
    } else {
      ODEM_FOR(nh)
      for (int s = 0; s < pairs; ++s) {
        nh.shear_x[s] = nh.shear_y[s] = nh.shear_z[s] = 0.0;
        nh.roll_x[s] = nh.roll_y[s] = nh.roll_z[s] = 0.0;
      }
    }
    start_.swap(new_start_);
    far_start_.swap(new_far_start_);
    partner_.swap(new_partner_);
    history_.swap(spare);
    pairs_ = pairs;
    build_reverse(n);
    return pairs;
  }

  NeighborView view() {
    return {start_.data(),     far_start_.data(), partner_.data(),
            rev_start_.data(), rev_pos_.data(),   owner_.data()};
  }
  PairHistory& history() { return history_; }
  // The list and its history (checkpoints); adopt_sizes() after they were replaced rebuilds the
  // reverse list and the slot owners, which follow from them. A checkpoint from before the far
  // region (no far_start) holds every slot in the near region: with_far = false.
  template <class F>
  void for_each_array(F&& f) {
    f("neighbors.start", start_);
    f("neighbors.far_start", far_start_);
    f("neighbors.partner", partner_);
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
    }
    build_reverse(n);
  }
  long pairs() const { return pairs_; }
  std::size_t bytes() const {
    return start_.bytes() + partner_.bytes() + rev_start_.bytes() + rev_pos_.bytes() +
           owner_.bytes() + history_.bytes() + count_.bytes() + new_start_.bytes() + new_partner_.bytes() +
           rev_count_.bytes() + scan_.bytes() + far_start_.bytes() + new_far_start_.bytes() +
           count_far_.bytes();
  }

 private:
  template <class F>
  static void for_each_candidate(const CellGrid& g, const int32_t* cell_start,
                                 const ParticleView& p, double skin, int i, F&& f) {
    const double xi = p.x[i], yi = p.y[i], zi = p.z[i], ri = p.radius[i];
    const int64_t gi = p.gid[i];
    const int cx = clamp_cell((xi - g.lo_x) * g.inv_cell, g.nx);
    const int cy = clamp_cell((yi - g.lo_y) * g.inv_cell, g.ny);
    const int cz = clamp_cell((zi - g.lo_z) * g.inv_cell, g.nz);
    for (int z = cz - 1; z <= cz + 1; ++z) {
      if (z < 0 || z >= g.nz) continue;
      for (int y = cy - 1; y <= cy + 1; ++y) {
        if (y < 0 || y >= g.ny) continue;
        const int row = (z * g.ny + y) * g.nx;
        const int x0 = cx > 0 ? cx - 1 : 0, x1 = cx + 1 < g.nx ? cx + 1 : g.nx - 1;
        // Cells x0..x1 of one row are contiguous in storage.
        for (int j = cell_start[row + x0]; j < cell_start[row + x1 + 1]; ++j) {
          if (p.gid[j] <= gi) continue;
          const double dx = xi - p.x[j], dy = yi - p.y[j], dz = zi - p.z[j];
          const double radsum = ri + p.radius[j], cut = radsum + skin;
          const double rsq = dx * dx + dy * dy + dz * dz;
          if (rsq < cut * cut) f(j, pair_overlaps(rsq, radsum));
        }
      }
    }
  }

  // The reverse list and the owner of each slot, from start_ and partner_.
  void build_reverse(int n) {
    owner_.resize(pairs_);
    int32_t* owner = owner_.data();
    const NeighborView nv = view();
    ODEM_FOR(nv, owner)
    for (int i = 0; i < n; ++i)
      for (int r = 0; r < 2; ++r)
        for (int s = region_start(nv, r)[i]; s < region_start(nv, r)[i + 1]; ++s) owner[s] = i;
    rev_count_.resize(n);
    rev_start_.resize(n + 1);
    rev_pos_.resize(pairs_);
    new_partner_.resize(pairs_);  // free after the build: the reverse slots, sorted, then inverted
    int32_t* rc = rev_count_.data();
    int32_t* rs = rev_start_.data();
    int32_t* slot = new_partner_.data();
    int32_t* pos = rev_pos_.data();
    const int32_t* partner = partner_.data();
    const long pairs = pairs_;
    ODEM_FOR(rc)
    for (int j = 0; j < n; ++j) rc[j] = 0;
    ODEM_FOR(partner, rc)
    for (long s = 0; s < pairs; ++s) {
      ODEM_ATOMIC_UPDATE
      rc[partner[s]] += 1;
    }
    scan_(rc, rs, n);
    place_by_key(partner, pairs, rs, rc, n, slot);
    // Ascending slot order per particle, so force sums have a fixed order.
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
    ODEM_FOR(rs, slot, pos)
    for (int j = 0; j < n; ++j)
      for (int k = rs[j]; k < rs[j + 1]; ++k) pos[slot[k]] = k;
  }

  DeviceArray<int32_t> start_, far_start_, partner_, rev_start_, rev_pos_, owner_, rev_count_;
  DeviceArray<int32_t> count_, count_far_, new_start_, new_far_start_, new_partner_;
  PairHistory history_;
  ExclusiveScan scan_;
  long pairs_ = 0;
};

}  // namespace odem
