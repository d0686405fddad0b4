#include "host/engine/start_state.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "host/common/errors.h"

namespace odem {

namespace {

// Open-addressing table of the occupied cells: cell key -> a dense cell number.
class CellTable {
 public:
  explicit CellTable(std::size_t particles) {
    std::size_t size = 16;
    while (size < 2 * particles) size *= 2;
    keys_.assign(size, kEmpty);
    numbers_.assign(size, -1);
  }
  // The number of the cell `key`, given the next free number when it is new.
  int64_t insert(uint64_t key) {
    const std::size_t s = slot(key);
    if (keys_[s] == kEmpty) {
      keys_[s] = key;
      numbers_[s] = count_++;
    }
    return numbers_[s];
  }
  // The number of the cell `key`, -1 when no particle is in it.
  int64_t find(uint64_t key) const {
    const std::size_t s = slot(key);
    return keys_[s] == key ? numbers_[s] : -1;
  }
  int64_t count() const { return count_; }

 private:
  static constexpr uint64_t kEmpty = ~uint64_t{0};
  std::size_t slot(uint64_t key) const {
    const std::size_t mask = keys_.size() - 1;
    std::size_t s = static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> 17) & mask;
    while (keys_[s] != kEmpty && keys_[s] != key) s = (s + 1) & mask;
    return s;
  }
  std::vector<uint64_t> keys_;
  std::vector<int64_t> numbers_;
  int64_t count_ = 0;
};

// 21 bits per axis; cells are counted from the lowest particle, so a bed of up to 2^21 cells
// along an axis fits.
constexpr int64_t kAxisCells = int64_t{1} << 21;

uint64_t cell_key(int64_t i, int64_t j, int64_t k) {
  return static_cast<uint64_t>(i) | static_cast<uint64_t>(j) << 21 | static_cast<uint64_t>(k) << 42;
}

std::string vector_text(Vec3 v) {
  std::ostringstream s;
  s.precision(6);
  s << "(" << v.x << ", " << v.y << ", " << v.z << ")";
  return s.str();
}

bool finite(Vec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// The particles sorted into cubic cells of the largest diameter: a pair that overlaps lies in
// one cell or in two neighbours. The cells are numbered densely over the particles' bounding box
// when it has at most 4 cells a particle (a bed), else through a hash of the occupied cells (a
// sparse scene). Counting sort by cell (ids ascending within a cell); positions and radii copied
// in that order, so that a cell's particles lie together in memory.
struct SortedCells {
  std::vector<int64_t> coords;  // cell (i, j, k) of particle id, 3 per particle
  int64_t extent[3] = {1, 1, 1};
  bool dense = true;
  CellTable table{0};
  int64_t cells = 0;
  std::vector<int64_t> start;   // cell c holds sorted entries start[c] .. start[c + 1] - 1
  std::vector<int64_t> order;   // particle id of each sorted entry
  std::vector<Vec3> x;          // position of each sorted entry
  std::vector<double> r;        // radius of each sorted entry

  // The number of cell (i, j, k), -1 when no particle can be in it.
  int64_t find(int64_t i, int64_t j, int64_t k) const {
    if (!dense) return table.find(cell_key(i, j, k));
    if (i >= extent[0] || j >= extent[1] || k >= extent[2]) return -1;
    return (k * extent[1] + j) * extent[0] + i;
  }
};

SortedCells sort_into_cells(const ParticleSpec& p) {
  SortedCells s;
  const std::size_t n = p.size();
  double r_max = 0.0;
  Vec3 lo = p.position[0];
  for (std::size_t i = 0; i < n; ++i) {
    r_max = std::max(r_max, p.radius[i]);
    lo = {std::min(lo.x, p.position[i].x), std::min(lo.y, p.position[i].y),
          std::min(lo.z, p.position[i].z)};
  }
  const double cell = 2.0 * r_max;
  auto index = [&](double x, double x0) {
    return std::min(kAxisCells - 2, static_cast<int64_t>((x - x0) / cell));
  };
  s.coords.resize(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    int64_t* c = &s.coords[3 * i];
    c[0] = index(p.position[i].x, lo.x);
    c[1] = index(p.position[i].y, lo.y);
    c[2] = index(p.position[i].z, lo.z);
    for (int a = 0; a < 3; ++a) s.extent[a] = std::max(s.extent[a], c[a] + 1);
  }
  s.dense = static_cast<double>(s.extent[0]) * s.extent[1] * s.extent[2] <= 4.0 * n + 64;
  if (!s.dense) s.table = CellTable(n);
  std::vector<int64_t> cell_of(n);
  for (std::size_t i = 0; i < n; ++i) {
    const int64_t* c = &s.coords[3 * i];
    cell_of[i] = s.dense ? s.find(c[0], c[1], c[2]) : s.table.insert(cell_key(c[0], c[1], c[2]));
  }
  s.cells = s.dense ? s.extent[0] * s.extent[1] * s.extent[2] : s.table.count();
  s.start.assign(s.cells + 1, 0);
  s.order.resize(n);
  for (std::size_t i = 0; i < n; ++i) ++s.start[cell_of[i] + 1];
  for (int64_t c = 0; c < s.cells; ++c) s.start[c + 1] += s.start[c];
  std::vector<int64_t> fill(s.start.begin(), s.start.end() - 1);
  for (std::size_t i = 0; i < n; ++i) s.order[fill[cell_of[i]]++] = static_cast<int64_t>(i);
  s.x.resize(n);
  s.r.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    s.x[k] = p.position[s.order[k]];
    s.r[k] = p.radius[s.order[k]];
  }
  return s;
}

// Sorted entries k and m: recorded in `found` when they overlap (the largest overlap and the
// first coincident pair, ties to the lowest ids; the count beyond `limit`).
void compare_pair(const SortedCells& s, int64_t k, int64_t m, double limit, StartOverlaps& found) {
  const Vec3 d = s.x[m] - s.x[k];
  const double contact = s.r[k] + s.r[m], d2 = dot(d, d);
  if (d2 >= contact * contact) return;
  const double distance = std::sqrt(d2);
  const int64_t a = std::min(s.order[k], s.order[m]), b = std::max(s.order[k], s.order[m]);
  const StartOverlap o{a, b, distance, (contact - distance) / std::min(s.r[k], s.r[m])};
  if (d2 == 0.0 && (!found.coincident || a < found.coincident->a ||
                    (a == found.coincident->a && b < found.coincident->b)))
    found.coincident = o;
  if (!found.largest || o.ratio > found.largest->ratio ||
      (o.ratio == found.largest->ratio && (a < found.largest->a ||
                                           (a == found.largest->a && b < found.largest->b))))
    found.largest = o;
  found.beyond_limit += o.ratio > limit;
}

}  // namespace

StartOverlaps find_start_overlaps(const ParticleSpec& p, double limit) {
  StartOverlaps found;
  if (p.size() < 2) return found;
  const SortedCells s = sort_into_cells(p);
  // Each cell with itself and with the 13 neighbours after it: every neighbouring pair of cells
  // once.
  for (int64_t c = 0; c < s.cells; ++c) {
    if (s.start[c] == s.start[c + 1]) continue;
    const int64_t* at = &s.coords[3 * s.order[s.start[c]]];
    for (int64_t k = s.start[c]; k < s.start[c + 1]; ++k)
      for (int64_t m = k + 1; m < s.start[c + 1]; ++m) compare_pair(s, k, m, limit, found);
    for (int64_t dk = -1; dk <= 1; ++dk)
      for (int64_t dj = -1; dj <= 1; ++dj)
        for (int64_t di = -1; di <= 1; ++di) {
          const int64_t offset = (dk * 3 + dj) * 3 + di;  // -13 .. 13
          if (offset <= 0 || at[0] + di < 0 || at[1] + dj < 0 || at[2] + dk < 0) continue;
          const int64_t other = s.find(at[0] + di, at[1] + dj, at[2] + dk);
          if (other < 0) continue;
          for (int64_t k = s.start[c]; k < s.start[c + 1]; ++k)
            for (int64_t m = s.start[other]; m < s.start[other + 1]; ++m)
              compare_pair(s, k, m, limit, found);
        }
  }
  return found;
}

void check_start_state(const SimulationConfig& c) {
  const std::string where = c.case_file.empty() ? "" : c.case_file + ": ";
  if (!(c.dt > 0.0) || !std::isfinite(c.dt))
    throw InputError(where + "simulation.dt = " + std::to_string(c.dt) + ": must be positive and finite");
  for (std::size_t m = 0; m < c.materials.size(); ++m) {
    const Material& mat = c.materials[m];
    const std::string material = where + "material " + std::to_string(m) + " ('" + mat.name + "')";
    auto positive = [&](double v, const char* what) {
      if (!(v > 0.0) || !std::isfinite(v))
        throw InputError(material + ": " + what + " " + std::to_string(v) +
                         ": must be positive and finite");
    };
    positive(mat.density, "density");
    positive(mat.youngs_modulus, "Young's modulus");
    if (!(mat.poisson_ratio >= 0.0 && mat.poisson_ratio < 0.5))
      throw InputError(material + ": Poisson's ratio " + std::to_string(mat.poisson_ratio) +
                       ": must be in [0, 0.5)");
  }
  const ParticleSpec& p = c.particles;
  const int materials = static_cast<int>(c.materials.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    const std::string particle = where + "particle " + std::to_string(i);
    if (!finite(p.position[i]) || !finite(p.velocity[i]) || !finite(p.angular_velocity[i]))
      throw InputError(particle + ": position " + vector_text(p.position[i]) + ", velocity " +
                       vector_text(p.velocity[i]) + ", angular velocity " +
                       vector_text(p.angular_velocity[i]) + ": every value must be finite");
    if (!(p.radius[i] > 0.0) || !std::isfinite(p.radius[i]))
      throw InputError(particle + ": radius " + std::to_string(p.radius[i]) +
                       ": must be positive and finite");
    if (p.material[i] < 0 || p.material[i] >= materials)
      throw InputError(particle + ": material index " + std::to_string(p.material[i]) +
                       " does not exist (the case has " + std::to_string(materials) + ")");
  }
  const StartOverlaps o = find_start_overlaps(p, c.max_start_overlap);
  if (o.coincident)
    throw InputError(where + "particles " + std::to_string(o.coincident->a) + " and " +
                     std::to_string(o.coincident->b) + " are both at " +
                     vector_text(p.position[o.coincident->a]) +
                     " m: coincident particles have no contact direction (the first step would "
                     "be non-finite)");
  if (o.beyond_limit > 0) {
    const StartOverlap& w = *o.largest;
    std::ostringstream m;
    m.precision(4);
    m << where << "particles " << w.a << " and " << w.b << " overlap by " << 100.0 * w.ratio
      << " % of the smaller radius at the start (centres " << w.distance << " m apart, radii "
      << p.radius[w.a] << " and " << p.radius[w.b] << " m); " << o.beyond_limit
      << (o.beyond_limit == 1 ? " pair overlaps" : " pairs overlap") << " more than "
      << "simulation.max_start_overlap = " << c.max_start_overlap
      << ": particles placed inside each other";
    throw InputError(m.str());
  }
}

}  // namespace odem
