// The recursive coordinate bisection of the cell lattice (host/engine/domain_decomposition.h):
// the boxes tile the lattice exactly once, any rank count works, the particle counts are about
// equal (reference: RCB, Berger and Bokhari 1987, as LAMMPS' `balance rcb`), and too many ranks
// for the cells is refused with a message.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "host/common/errors.h"
#include "host/engine/domain_decomposition.h"

namespace odem {
namespace {

struct Cell {
  int c[3];
};

// Slab counts of a set of particle cells.
SlabCounter counter_of(const std::vector<Cell>& cells) {
  return [&cells](const CellBox& box, int axis) {
    std::vector<long> slabs(box.extent(axis), 0);
    for (const Cell& p : cells)
      if (box.contains(p.c[0], p.c[1], p.c[2])) ++slabs[p.c[axis] - box.lo[axis]];
    return slabs;
  };
}

std::vector<long> counts_per_rank(const std::vector<CellBox>& boxes, const std::vector<Cell>& cells) {
  std::vector<long> n(boxes.size(), 0);
  for (const Cell& p : cells) {
    const int r = owner_of_cell(boxes, p.c[0], p.c[1], p.c[2]);
    EXPECT_GE(r, 0);
    if (r >= 0) ++n[r];
  }
  return n;
}

// A bed: dense at the bottom (z), as the crater beds are.
std::vector<Cell> bed_cells(const CellBox& whole, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<Cell> cells;
  for (int k = 0; k < n; ++k) {
    Cell p;
    for (int a = 0; a < 3; ++a)
      p.c[a] = whole.lo[a] + static_cast<int>(rng() % static_cast<unsigned>(whole.extent(a)));
    p.c[2] = whole.lo[2] + static_cast<int>(rng() % static_cast<unsigned>(whole.extent(2) / 3 + 1));
    cells.push_back(p);
  }
  return cells;
}

TEST(DomainDecomposition, BoxesTileTheLatticeOnceForAnyRankCount) {
  CellBox whole;
  whole.hi = {20, 17, 30};
  const std::vector<Cell> cells = bed_cells(whole, 20000, 1);
  for (int ranks : {1, 2, 3, 5, 7, 8, 12}) {
    const std::vector<CellBox> boxes = bisect_domain(whole, ranks, counter_of(cells));
    ASSERT_EQ(static_cast<int>(boxes.size()), ranks);
    long covered = 0;
    for (const CellBox& b : boxes) covered += b.cells();
    EXPECT_EQ(covered, whole.cells()) << ranks << " ranks";
    for (int z = 0; z < whole.hi[2]; ++z)
      for (int y = 0; y < whole.hi[1]; ++y)
        for (int x = 0; x < whole.hi[0]; ++x) {
          int owners = 0;
          for (const CellBox& b : boxes) owners += b.contains(x, y, z);
          ASSERT_EQ(owners, 1) << "cell " << x << " " << y << " " << z << ", " << ranks << " ranks";
        }
  }
}

TEST(DomainDecomposition, RanksHoldAboutEqualCountsOfADenseBottomBed) {
  CellBox whole;
  whole.hi = {40, 40, 60};
  const std::vector<Cell> cells = bed_cells(whole, 200000, 2);
  for (int ranks : {2, 3, 4, 6}) {
    const std::vector<long> n = counts_per_rank(bisect_domain(whole, ranks, counter_of(cells)), cells);
    // Cuts fall on whole cells: a slab of 40 x 40 cells of this bed holds ~1/20 of its grains,
    // so each rank is within a few per cent of the mean.
    EXPECT_LT(imbalance(n), 1.05) << ranks << " ranks";
  }
}

TEST(DomainDecomposition, ARankMayHoldNoParticles) {
  CellBox whole;
  whole.hi = {4, 1, 1};
  const std::vector<Cell> cells = {{{0, 0, 0}}, {{0, 0, 0}}};
  const std::vector<CellBox> boxes = bisect_domain(whole, 4, counter_of(cells));
  const std::vector<long> n = counts_per_rank(boxes, cells);
  long empty = 0;
  for (long k : n) empty += k == 0;
  EXPECT_EQ(empty, 3);
}

TEST(DomainDecomposition, TooManyRanksForTheCellsIsRefusedWithTheCounts) {
  CellBox whole;
  whole.hi = {2, 1, 1};
  try {
    bisect_domain(whole, 3, counter_of({}));
    FAIL() << "3 ranks on 2 cells were accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("3 MPI ranks"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("2 x 1 x 1"), std::string::npos) << e.what();
  }
}

TEST(DomainDecomposition, GrownBoxIsClippedToTheLattice) {
  CellBox whole;
  whole.hi = {10, 10, 10};
  CellBox b;
  b.lo = {0, 3, 8};
  b.hi = {4, 6, 10};
  const CellBox g = b.grown(1, whole);
  EXPECT_EQ(g.lo, (std::array<int, 3>{0, 2, 7}));
  EXPECT_EQ(g.hi, (std::array<int, 3>{5, 7, 10}));
}

}  // namespace
}  // namespace odem
