// Spatial domain decomposition for a run on several MPI ranks (issue 24): the neighbour-cell
// lattice of the whole domain (kernels/neighbor/cell_sort.h, CellGrid) is cut into one box of
// whole cells per rank by recursive coordinate bisection (as LAMMPS' `balance rcb` and Zoltan's
// RCB): the ranks are split into two groups of floor(R/2) and R - floor(R/2), the box is cut
// across its longest side where the particle counts on the two sides are closest to that ratio,
// and each side is cut again for its group, so any R works and the ranks hold about equal
// particle counts. A particle belongs to the rank whose box holds its cell (the lattice's
// clamped cell, so every particle has exactly one owner), and is a ghost on every other rank
// whose box, grown by one cell on each side, holds it: the cell edge is at least the largest
// diameter plus the skin, so the partners a rank's particles can have before the next
// neighbour build lie in that layer.
//
// Nothing here communicates: the particle counts per slab come from a callback (a sum over the
// ranks' own particles in a distributed run), called in the same order on every rank.
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace odem {

// Cells lo[a] .. hi[a] - 1 along each axis a (x, y, z) of the lattice.
struct CellBox {
  std::array<int, 3> lo{0, 0, 0}, hi{0, 0, 0};
  int extent(int axis) const { return hi[axis] - lo[axis]; }
  long cells() const { return static_cast<long>(extent(0)) * extent(1) * extent(2); }
  bool contains(int cx, int cy, int cz) const {
    return cx >= lo[0] && cx < hi[0] && cy >= lo[1] && cy < hi[1] && cz >= lo[2] && cz < hi[2];
  }
  // The box grown by `layers` cells on each side, clipped to `whole`.
  CellBox grown(int layers, const CellBox& whole) const;
  bool operator==(const CellBox& o) const { return lo == o.lo && hi == o.hi; }
};

// The particle count in each slab of `box` across `axis` (one entry per cell along it).
using SlabCounter = std::function<std::vector<long>(const CellBox& box, int axis)>;

// One box per rank, in rank order. Throws InputError when the lattice has fewer cells than
// ranks allow (every box holds at least one cell).
std::vector<CellBox> bisect_domain(const CellBox& whole, int ranks, const SlabCounter& count);

// The rank whose box holds cell (cx, cy, cz), -1 if none.
int owner_of_cell(const std::vector<CellBox>& boxes, int cx, int cy, int cz);

// The largest particle count of a rank over the mean (1 = perfect balance), from the counts per
// rank.
double imbalance(const std::vector<long>& per_rank);

// "x 0..12, y 0..40, z 3..9" (cells), for messages and logs.
std::string describe(const CellBox& box);

}  // namespace odem
