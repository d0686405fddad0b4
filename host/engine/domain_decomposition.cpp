// Recursive coordinate bisection of the cell lattice (domain_decomposition.h).
#include "host/engine/domain_decomposition.h"

#include <algorithm>
#include <numeric>
#include <sstream>

#include "host/common/errors.h"

namespace odem {
namespace {

// The axis to cut: the longest that has at least two cells (ties: x before y before z).
int cut_axis(const CellBox& box) {
  int best = -1;
  for (int a = 0; a < 3; ++a)
    if (box.extent(a) >= 2 && (best < 0 || box.extent(a) > box.extent(best))) best = a;
  return best;
}

// The cut (a cell index along the axis, strictly inside the box) whose lower side's count is
// closest to `fraction` of the total, among those `allowed` accepts; the lower cut on a tie; -1
// if none is allowed.
template <class Allowed>
int best_cut(const std::vector<long>& slabs, int lo, double fraction, Allowed&& allowed) {
  const long total = std::accumulate(slabs.begin(), slabs.end(), 0L);
  const double wanted = fraction * static_cast<double>(total);
  const int n = static_cast<int>(slabs.size());
  int best = -1;
  double best_miss = 0.0;
  long below = slabs[0];
  for (int c = 1; c < n; below += slabs[c], ++c) {
    const double miss = std::abs(static_cast<double>(below) - wanted);
    if ((best < 0 || miss < best_miss) && allowed(lo + c)) best = lo + c, best_miss = miss;
  }
  return best;
}

bool can_bisect(const CellBox& box, int ranks);

// `box` cut at `cut` across `axis`: the lower and the upper part.
std::array<CellBox, 2> split(const CellBox& box, int axis, int cut) {
  CellBox low = box, high = box;
  low.hi[axis] = cut;
  high.lo[axis] = cut;
  return {low, high};
}

// The cells from the first to the last slab that holds particles (0 if none does).
int occupied_span(const std::vector<long>& slabs) {
  int first = -1, last = -1;
  for (int k = 0; k < static_cast<int>(slabs.size()); ++k)
    if (slabs[k] > 0) last = k, first = first < 0 ? k : first;
  return first < 0 ? 0 : last - first + 1;
}

// Cuts `box` for two groups of ranks across the axis along which its particles spread the
// farthest (in cells; RCB cuts the particles' longest side), else the box's longest axis.
std::array<CellBox, 2> cut_for(const CellBox& box, int low_ranks, int high_ranks,
                               const SlabCounter& count) {
  auto allowed = [&](int axis) {
    return [&, axis](int c) {
      const auto parts = split(box, axis, c);
      return can_bisect(parts[0], low_ranks) && can_bisect(parts[1], high_ranks);
    };
  };
  const double fraction = static_cast<double>(low_ranks) / (low_ranks + high_ranks);
  std::vector<long> slabs[3];
  int order[3] = {0, 1, 2};
  int span[3] = {0, 0, 0};
  for (int a = 0; a < 3; ++a) {
    if (box.extent(a) < 2) continue;
    slabs[a] = count(box, a);
    span[a] = occupied_span(slabs[a]);
  }
  std::stable_sort(order, order + 3, [&](int a, int b) { return span[a] > span[b]; });
  for (int a : order) {
    if (box.extent(a) < 2 || span[a] == 0) continue;
    const int cut = best_cut(slabs[a], box.lo[a], fraction, allowed(a));
    if (cut >= 0) return split(box, a, cut);
  }
  const int axis = cut_axis(box);  // no particles, or no allowed cut across them
  if (slabs[axis].empty()) slabs[axis] = count(box, axis);
  return split(box, axis, best_cut(slabs[axis], box.lo[axis], fraction, allowed(axis)));
}

void bisect_into(const CellBox& box, int first_rank, int ranks, const SlabCounter& count,
                 std::vector<CellBox>& boxes) {
  if (ranks == 1) {
    boxes[first_rank] = box;
    return;
  }
  const int low_ranks = ranks / 2, high_ranks = ranks - low_ranks;
  const auto [low, high] = cut_for(box, low_ranks, high_ranks, count);  // can_bisect(box) held
  bisect_into(low, first_rank, low_ranks, count, boxes);
  bisect_into(high, first_rank + low_ranks, high_ranks, count, boxes);
}

// Whether `box` can be cut into `ranks` boxes of whole cells: some cut across its longest axis
// leaves each side enough for its group (the cut bisect_into makes is among those).
bool can_bisect(const CellBox& box, int ranks) {
  if (ranks == 1) return box.cells() >= 1;
  if (box.cells() < ranks) return false;
  const int axis = cut_axis(box);
  if (box.extent(axis) >= ranks) return true;  // one slab per rank at least
  const int low_ranks = ranks / 2, high_ranks = ranks - low_ranks;
  for (int c = box.lo[axis] + 1; c < box.hi[axis]; ++c) {
    const auto parts = split(box, axis, c);
    if (can_bisect(parts[0], low_ranks) && can_bisect(parts[1], high_ranks)) return true;
  }
  return false;
}

}  // namespace

CellBox CellBox::grown(int layers, const CellBox& whole) const {
  CellBox g = *this;
  for (int a = 0; a < 3; ++a) {
    g.lo[a] = std::max(whole.lo[a], lo[a] - layers);
    g.hi[a] = std::min(whole.hi[a], hi[a] + layers);
  }
  return g;
}

std::vector<CellBox> bisect_domain(const CellBox& whole, int ranks, const SlabCounter& count) {
  if (ranks < 1) throw InputError("ranks: " + std::to_string(ranks) + ", need at least 1");
  if (!can_bisect(whole, ranks)) {
    std::ostringstream m;
    m << ranks << " MPI ranks: the domain has " << whole.extent(0) << " x " << whole.extent(1)
      << " x " << whole.extent(2) << " neighbour cells, too few to give each rank a box of "
      << "whole cells; run on fewer ranks (mpirun -np), or enlarge [domain]";
    throw InputError(m.str());
  }
  std::vector<CellBox> boxes(ranks);
  bisect_into(whole, 0, ranks, count, boxes);
  return boxes;
}

int owner_of_cell(const std::vector<CellBox>& boxes, int cx, int cy, int cz) {
  for (std::size_t r = 0; r < boxes.size(); ++r)
    if (boxes[r].contains(cx, cy, cz)) return static_cast<int>(r);
  return -1;
}

double imbalance(const std::vector<long>& per_rank) {
  if (per_rank.empty()) return 1.0;
  const long total = std::accumulate(per_rank.begin(), per_rank.end(), 0L);
  if (total == 0) return 1.0;
  const long most = *std::max_element(per_rank.begin(), per_rank.end());
  return static_cast<double>(most) * static_cast<double>(per_rank.size()) / static_cast<double>(total);
}

std::string describe(const CellBox& box) {
  std::ostringstream o;
  o << "x " << box.lo[0] << ".." << box.hi[0] << ", y " << box.lo[1] << ".." << box.hi[1]
    << ", z " << box.lo[2] << ".." << box.hi[2];
  return o.str();
}

}  // namespace odem
