// Uniform cell grid and counting sort of particles by cell (count -> prefix sum -> scatter, as
// Cabana's LinkedCellList). The cell edge is at least the largest diameter plus the skin, so all
// neighbours of a particle lie in its own and the 26 adjacent cells, whatever the size spread.
// Within a cell particles are ordered by global id, so the order (and every sum built on it) is
// deterministic whatever the thread count or device. Particles to be removed (outside the domain
// with simulation.outside_domain = "delete") go to one extra bin after the last cell, so that the
// sort leaves them at the end of storage, where the caller drops them.
#pragma once
#include <cstdint>

#include "kernels/core/device_array.h"
#include "kernels/core/particles.h"
#include "kernels/core/scan.h"

ODEM_DEVICE_BEGIN
namespace odem {

// The cells nx x ny x nz of a run, a box of the lattice of the whole domain (origin lo, edge
// 1 / inv_cell, lattice_n cells along each axis) that starts at lattice cell `offset`: the whole
// lattice on one MPI rank, one rank's cells and the layer around them on several
// (host/engine/rank_exchange.h). A particle's cell is found on the lattice, then in the box, so
// that every rank finds the same cell for it (the same arithmetic) and orders its particles as
// one rank would: cells in lattice order, (z, y, x), then global id.
struct CellGrid {
  double lo_x, lo_y, lo_z;
  double inv_cell;  // 1 / cell edge
  int nx, ny, nz;
  int offset_x = 0, offset_y = 0, offset_z = 0;
  int lattice_nx = 0, lattice_ny = 0, lattice_nz = 0;
};

inline int clamp_cell(double u, int n) {
  int c = static_cast<int>(u);
  return u < 0.0 ? 0 : (c >= n ? n - 1 : c);
}

// Coordinate u's cell along one axis of the grid: on the lattice (clamped to it), then in the box
// (clamped to it).
inline int cell_along(double u, double lo, double inv_cell, int lattice_n, int offset, int n) {
  const int c = clamp_cell((u - lo) * inv_cell, lattice_n) - offset;
  return c < 0 ? 0 : (c >= n ? n - 1 : c);
}

inline int cell_x(const CellGrid& g, double x) {
  return cell_along(x, g.lo_x, g.inv_cell, g.lattice_nx, g.offset_x, g.nx);
}
inline int cell_y(const CellGrid& g, double y) {
  return cell_along(y, g.lo_y, g.inv_cell, g.lattice_ny, g.offset_y, g.ny);
}
inline int cell_z(const CellGrid& g, double z) {
  return cell_along(z, g.lo_z, g.inv_cell, g.lattice_nz, g.offset_z, g.nz);
}

inline int cell_of(const CellGrid& g, double x, double y, double z) {
  return (cell_z(g, z) * g.ny + cell_y(g, y)) * g.nx + cell_x(g, x);
}

// The box particle centres must stay in ([domain]).
struct DomainBox {
  Vec3 lo, hi;
};

// Written so that NaN fails every comparison and counts as outside.
inline bool inside_domain(const DomainBox& b, double x, double y, double z) {
  return x >= b.lo.x && x <= b.hi.x && y >= b.lo.y && y <= b.hi.y && z >= b.lo.z && z <= b.hi.z;
}

}  // namespace odem
ODEM_DEVICE_END

namespace odem {

// The placement pass of a counting sort: out[start[key[k]] + m] = k for k < n, m counting up
// within each key (in no fixed order: callers sort each key's range afterwards); start is the
// exclusive scan of the key counts, count a scratch of n_keys entries.
inline void place_by_key(const int32_t* key, long n, const int32_t* start, int32_t* count,
                         int n_keys, int32_t* out) {
  ODEM_FOR(count)
  for (int c = 0; c < n_keys; ++c) count[c] = 0;
  ODEM_FOR(key, start, count, out)
  for (long k = 0; k < n; ++k) {
    const int c = key[k];
    int m;
    ODEM_ATOMIC_CAPTURE
    m = count[c]++;
    out[start[c] + m] = static_cast<int32_t>(k);
  }
}

class CellSort {
 public:
  // Sorts particles into cells. Afterwards order()[k] is the old storage index of the particle
  // that goes to position k, and cell_start()[c] .. cell_start()[c+1] the range of cell c. With
  // `removal`, the particles outside it go to the extra bin: positions cell_start()[ncells] .. n.
  void sort(const CellGrid& grid, const ParticleView& p, const DomainBox* removal = nullptr) {
    const int ncells = grid.nx * grid.ny * grid.nz;
    const int bins = ncells + 1;
    const int n = p.n;
    const bool remove = removal != nullptr;
    const DomainBox box = remove ? *removal : DomainBox{};
    cell_.resize(n);
    count_.resize(bins);
    start_.resize(bins + 1);
    order_.resize(n);
    int32_t* cell = cell_.data();
    int32_t* count = count_.data();
    int32_t* start = start_.data();
    int32_t* order = order_.data();

    ODEM_FOR(count)
    for (int c = 0; c < bins; ++c) count[c] = 0;
    ODEM_FOR(p, grid, box, cell, count)
    for (int i = 0; i < n; ++i) {
      const bool removed = remove && !inside_domain(box, p.x[i], p.y[i], p.z[i]);
      const int c = removed ? ncells : cell_of(grid, p.x[i], p.y[i], p.z[i]);
      cell[i] = c;
      ODEM_ATOMIC_UPDATE
      count[c] += 1;
    }
    scan_(count, start, bins);
    place_by_key(cell, n, start, count, bins, order);
    // Deterministic order inside each cell: insertion sort by global id (cells hold few grains).
    const int64_t* gid = p.gid;
    ODEM_FOR(start, order, gid)
    for (int c = 0; c < bins; ++c) {
      for (int a = start[c] + 1; a < start[c + 1]; ++a) {
        const int32_t v = order[a];
        int b = a - 1;
        while (b >= start[c] && gid[order[b]] > gid[v]) {
          order[b + 1] = order[b];
          --b;
        }
        order[b + 1] = v;
      }
    }
  }

  const int32_t* order() const { return order_.data(); }
  const int32_t* cell_start() const { return start_.data(); }
  std::size_t bytes() const {
    return cell_.bytes() + count_.bytes() + start_.bytes() + order_.bytes() + scan_.bytes();
  }

 private:
  DeviceArray<int32_t> cell_, count_, start_, order_;
  ExclusiveScan scan_;
};

// dst[k] = src[order[k]] on the device.
template <class T>
inline void gather_by_order(T* dst, const T* src, const int32_t* order, int n) {
  ODEM_FOR(dst, src, order)
  for (int k = 0; k < n; ++k) dst[k] = src[order[k]];
}

// index_of_gid[gid] = -1 for the particles at storage positions from .. to - 1 (those the sort put
// in the removal bin, before they are dropped).
inline void forget_particles(const int64_t* gid, int from, int to, int32_t* index_of_gid) {
  ODEM_FOR(gid, index_of_gid)
  for (int k = from; k < to; ++k) index_of_gid[gid[k]] = -1;
}

// Applies a permutation to every array of the particle state through one scratch buffer of
// doubles: a double array is gathered into it and traded for it; an integer array is gathered
// into its storage (untyped device memory, as omp_target_alloc returns it) and copied back.
class Permuter {
 public:
  void apply(DeviceArray<double>& a, const int32_t* order, int n) {
    scratch_.resize(a.size());
    gather_by_order(scratch_.data(), a.data(), order, n);
    a.swap(scratch_);
  }
  template <class T>
  void apply(DeviceArray<T>& a, const int32_t* order, int n) {
    static_assert(sizeof(T) <= sizeof(double), "the scratch holds one double per element");
    scratch_.resize(a.size());
    T* tmp = reinterpret_cast<T*>(scratch_.data());
    T* dst = a.data();
    gather_by_order(tmp, static_cast<const T*>(dst), order, n);
    ODEM_FOR(dst, tmp)
    for (int k = 0; k < n; ++k) dst[k] = tmp[k];
  }
  void apply(ParticleArrays& p, const int32_t* order) {
    const int n = p.size();
    for (int k = 0; k < kDoubleFields; ++k) apply(p.field(k), order, n);
    apply(p.material(), order, n);
    apply(p.flags(), order, n);
    apply(p.gid(), order, n);
  }
  std::size_t bytes() const { return scratch_.bytes(); }

 private:
  DeviceArray<double> scratch_;
};

}  // namespace odem
