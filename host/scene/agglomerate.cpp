// No contraction to fused multiply-adds under clang's default -ffp-contract=on (GCC has no such
// pragma; the CPU builds pass -ffp-contract=off), placed before the includes so that it covers
// the inline Vec3 and Random code: the generated grains are then bitwise the same with g++ and
// clang, with or without FMA hardware.
#if defined(__clang__)
#pragma STDC FP_CONTRACT OFF
#endif

#include "host/scene/agglomerate.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>

#include "host/common/errors.h"
#include "host/scene/grain_generator.h"

namespace odem {
namespace {

std::string number(double x, const char* format = "%.6g") {
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, format, x);
  return buffer;
}

// A cubic cell grid over the points [lo, lo + n cell]^3 (points outside go to the edge cells),
// with the points of each cell in increasing index (a counting sort).
class PackingGrid {
 public:
  PackingGrid(Vec3 lo, double extent, double min_cell) : lo_(lo) {
    n_ = static_cast<int>(std::clamp(std::floor(extent / min_cell), 1.0, 256.0));
    cell_ = extent / n_;
    if (!(cell_ >= min_cell)) cell_ = min_cell;  // extent <= 0 or n_ capped
    start_.assign(static_cast<std::size_t>(n_) * n_ * n_ + 1, 0);
  }

  void build(const std::vector<Vec3>& x) {
    cell_of_.resize(x.size());
    std::fill(start_.begin(), start_.end(), 0);
    for (std::size_t i = 0; i < x.size(); ++i) {
      cell_of_[i] = index(x[i]);
      ++start_[cell_of_[i] + 1];
    }
    std::partial_sum(start_.begin(), start_.end(), start_.begin());
    members_.resize(x.size());
    std::vector<int> fill(start_.begin(), start_.end() - 1);
    for (std::size_t i = 0; i < x.size(); ++i) members_[fill[cell_of_[i]]++] = static_cast<int>(i);
  }

  // f(i, j) for every pair i < j in the same or neighbouring cells, i ascending, then by cell.
  template <class F>
  void for_pairs(F f) const {
    for (std::size_t i = 0; i < cell_of_.size(); ++i) {
      const int c = cell_of_[i];
      const int cx = c % n_, cy = (c / n_) % n_, cz = c / (n_ * n_);
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int x = cx + dx, y = cy + dy, z = cz + dz;
            if (x < 0 || y < 0 || z < 0 || x >= n_ || y >= n_ || z >= n_) continue;
            const int k = (z * n_ + y) * n_ + x;
            for (int m = start_[k]; m < start_[k + 1]; ++m) {
              const int j = members_[m];
              if (j > static_cast<int>(i)) f(static_cast<int>(i), j);
            }
          }
    }
  }

 private:
  int index(Vec3 p) const {
    auto axis = [&](double v, double lo) {
      const int k = static_cast<int>(std::floor((v - lo) / cell_));
      return std::clamp(k, 0, n_ - 1);
    };
    return (axis(p.z, lo_.z) * n_ + axis(p.y, lo_.y)) * n_ + axis(p.x, lo_.x);
  }

  Vec3 lo_;
  int n_ = 1;
  double cell_ = 1.0;
  std::vector<int> start_, members_, cell_of_;
};

// A point outside the ball |x| <= rc goes onto its surface.
void into_ball(Vec3& p, double rc) {
  const double d = norm(p);
  if (d > rc) p = (rc / d) * p;
}

void check_spec(const AgglomerateSpec& s) {
  if (s.grains < 1) throw InputError("grains must be >= 1");
  if (!(s.grain_radius > 0.0) || !std::isfinite(s.grain_radius))
    throw InputError("grain_radius must be > 0");
  if (!(s.diameter > 2.0 * s.grain_radius) || !std::isfinite(s.diameter))
    throw InputError("diameter must be > 2 grain_radius = " + number(2.0 * s.grain_radius));
  if (!(s.density > 0.0)) throw InputError("the grain density must be > 0");
  if (norm(s.spin_axis) == 0.0 || !std::isfinite(norm(s.spin_axis)))
    throw InputError("spin_axis must not be the zero vector");
  if (!(s.spin_energy_ratio >= 0.0) || !std::isfinite(s.spin_energy_ratio))
    throw InputError("spin_energy_ratio must be >= 0");
  if (s.spin_energy_ratio > 0.0 && norm(s.velocity) == 0.0)
    throw InputError("spin_energy_ratio > 0 needs a velocity: the spin is set from K_v");
  if (!(s.bond_gap > 0.0) || !(s.bond_gap < 1.0))
    throw InputError("bond_gap must be in (0, 1)");
  const double phi =
      static_cast<double>(s.grains) * std::pow(s.grain_radius / (0.5 * s.diameter), 3);
  if (phi > kAgglomerateMaxPackingFraction)
    throw InputError("packing fraction N r^3 / (D/2)^3 = " + number(phi) +
                     " is too high for a random packing (at most " +
                     number(kAgglomerateMaxPackingFraction) + ")");
}

// Random centres in the ball |x| <= rc, then overlap removal. Returns the sweeps taken and the
// largest overlap left (m).
int64_t pack(std::vector<Vec3>& x, double r, double rc, Random& random, double& largest) {
  for (Vec3& p : x) {
    do {
      p = Vec3{rc * (2.0 * random.uniform() - 1.0), rc * (2.0 * random.uniform() - 1.0),
               rc * (2.0 * random.uniform() - 1.0)};
    } while (dot(p, p) > rc * rc);
  }
  const double contact = 2.0 * r;
  const double target = contact * (1.0 + kAgglomerateOverlapTolerance);
  const double tolerance = 0.5 * kAgglomerateOverlapTolerance * r;  // margin for round-off
  // Candidate pairs: within contact + skin at the last rebuild, valid while no grain has moved
  // more than skin / 2 since.
  const double skin = 0.4 * r;
  const double cutoff = contact + skin;
  PackingGrid grid(Vec3{-rc, -rc, -rc}, 2.0 * rc, cutoff);
  std::vector<std::pair<int, int>> candidates, overlapping;
  std::vector<Vec3> reference;
  bool rebuild = true;
  for (int64_t sweep = 0;; ++sweep) {
    if (rebuild) {
      grid.build(x);
      candidates.clear();
      grid.for_pairs([&](int i, int j) {
        const Vec3 d = x[i] - x[j];
        if (dot(d, d) < cutoff * cutoff) candidates.emplace_back(i, j);
      });
      reference = x;
      rebuild = false;
    }
    overlapping.clear();
    largest = 0.0;
    for (const auto& [i, j] : candidates) {
      const Vec3 d = x[i] - x[j];
      const double d2 = dot(d, d);
      if (d2 >= contact * contact) continue;
      overlapping.emplace_back(i, j);
      largest = std::max(largest, contact - std::sqrt(d2));
    }
    if (largest < tolerance) return sweep;
    if (sweep == kAgglomerateMaxSweeps)
      throw InputError("could not remove the overlaps of the packing in " +
                       std::to_string(kAgglomerateMaxSweeps) + " sweeps (largest overlap " +
                       number(largest / r) + " r): lower the packing fraction");
    // Gauss-Seidel: each overlapping pair pushed apart to `target`, both halves equal.
    for (const auto& [i, j] : overlapping) {
      Vec3 d = x[i] - x[j];
      const double distance = norm(d);
      if (distance >= contact) continue;
      Vec3 n = (1.0 / distance) * d;
      if (distance == 0.0) {  // coincident centres: any direction will do; one from the indices
        const double angle = 2.39996322972865332 * static_cast<double>(i + j);  // golden angle
        n = Vec3{std::cos(angle), std::sin(angle), 0.0};
      }
      const Vec3 push = (0.5 * (target - distance)) * n;
      x[i] += push;
      x[j] -= push;
      into_ball(x[i], rc);
      into_ball(x[j], rc);
    }
    const double limit = 0.25 * skin * skin;
    for (std::size_t i = 0; i < x.size() && !rebuild; ++i) {
      const Vec3 moved = x[i] - reference[i];
      rebuild = dot(moved, moved) > limit;
    }
  }
}

// Connected components of the graph of n nodes with these edges: the lowest node of its
// component for every node.
std::vector<int32_t> component_roots(std::size_t n,
                                     const std::vector<std::pair<int32_t, int32_t>>& edges) {
  std::vector<int32_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  auto root = [&](int32_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  for (const auto& [a, b] : edges) {
    const int32_t ra = root(a), rb = root(b);
    if (ra != rb) parent[std::max(ra, rb)] = std::min(ra, rb);
  }
  for (std::size_t i = 0; i < n; ++i) parent[i] = root(static_cast<int32_t>(i));
  return parent;
}

int64_t count_components(const std::vector<int32_t>& roots) {
  int64_t count = 0;
  for (std::size_t i = 0; i < roots.size(); ++i) count += roots[i] == static_cast<int32_t>(i);
  return count;
}

// Pairs i < j closer than `reach`, sorted.
std::vector<std::pair<int32_t, int32_t>> close_pairs(const std::vector<Vec3>& x, Vec3 lo,
                                                     double extent, double reach) {
  std::vector<std::pair<int32_t, int32_t>> pairs;
  PackingGrid grid(lo, extent, reach);
  grid.build(x);
  grid.for_pairs([&](int i, int j) {
    const Vec3 d = x[i] - x[j];
    if (dot(d, d) < reach * reach) pairs.emplace_back(i, j);
  });
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

// The smallest t >= 0 at which |w + t u| = s (u a unit vector), or +inf.
double first_hit(Vec3 w, Vec3 u, double s) {
  const double b = dot(w, u), c = dot(w, w) - s * s;
  if (c <= 0.0) return 0.0;
  const double disc = b * b - c;
  if (disc < 0.0 || b >= 0.0) return std::numeric_limits<double>::infinity();
  return -b - std::sqrt(disc);
}

// Rattlers: a random packing below jamming leaves a few grains (or small groups) caged but not
// touching the rest. Each group not bonded to the largest component is translated, as a whole,
// towards the nearest grain outside it until it first touches a grain outside it (centre
// distance `contact_distance`); a move that would take a grain out of the ball |x| <= rc is not
// made and the group stays separate. Returns the number of grains moved.
int64_t settle_rattlers(std::vector<Vec3>& x, double rc, double reach, double contact_distance) {
  const std::size_t n = x.size();
  const Vec3 lo{-rc, -rc, -rc};
  std::vector<char> stuck(n, 0);
  int64_t moved = 0;
  for (std::size_t iteration = 0; iteration < n; ++iteration) {
    const std::vector<int32_t> roots = component_roots(n, close_pairs(x, lo, 2.0 * rc, reach));
    std::vector<int64_t> size(n, 0);
    for (int32_t root : roots) ++size[root];
    const int32_t main = static_cast<int32_t>(
        std::max_element(size.begin(), size.end()) - size.begin());  // first of the largest
    // The group of the lowest grain that is neither in the main component nor stuck.
    int32_t group = -1;
    for (std::size_t i = 0; i < n && group < 0; ++i)
      if (roots[i] != main && !stuck[roots[i]]) group = roots[i];
    if (group < 0) break;
    std::vector<std::size_t> members, others;
    for (std::size_t i = 0; i < n; ++i) (roots[i] == group ? members : others).push_back(i);
    // Direction: from the member to the nearest grain outside the group.
    double best = std::numeric_limits<double>::infinity();
    Vec3 u{0, 0, 0};
    for (std::size_t g : members)
      for (std::size_t k : others) {
        const Vec3 d = x[k] - x[g];
        const double d2 = dot(d, d);
        if (d2 < best) best = d2, u = d;
      }
    u = (1.0 / norm(u)) * u;
    double t = std::numeric_limits<double>::infinity();
    for (std::size_t g : members)
      for (std::size_t k : others) t = std::min(t, first_hit(x[g] - x[k], u, contact_distance));
    double t_ball = std::numeric_limits<double>::infinity();
    for (std::size_t g : members) {
      const double b = dot(x[g], u), c = dot(x[g], x[g]) - rc * rc;  // c <= 0: inside
      t_ball = std::min(t_ball, -b + std::sqrt(std::max(0.0, b * b - c)));
    }
    if (!(t <= t_ball) || t == 0.0) {
      stuck[group] = 1;
      continue;
    }
    for (std::size_t g : members) x[g] += t * u;
    moved += static_cast<int64_t>(members.size());
  }
  return moved;
}

}  // namespace

Agglomerate generate_agglomerate(const AgglomerateSpec& spec) {
  check_spec(spec);
  const std::size_t n = static_cast<std::size_t>(spec.grains);
  const double r = spec.grain_radius;
  const double rc = 0.5 * spec.diameter - r;  // the centres' ball
  Agglomerate out;
  out.grain_radius = r;
  AgglomerateReport& report = out.report;
  report.grains = spec.grains;
  report.packing_fraction = static_cast<double>(n) * std::pow(r / (0.5 * spec.diameter), 3);

  Random random(spec.seed);
  std::vector<Vec3> x(n);
  double largest = 0.0;
  report.relaxation_sweeps = pack(x, r, rc, random, largest);

  // Rattlers onto the body, then the bonds from the final positions.
  const double reach = 2.0 * r * (1.0 + spec.bond_gap);
  const double touch =
      2.0 * r * (1.0 + std::min(kAgglomerateOverlapTolerance, 0.5 * spec.bond_gap));
  report.settled_grains = settle_rattlers(x, rc, reach, touch);
  out.position.resize(n);
  for (std::size_t i = 0; i < n; ++i) out.position[i] = spec.center + x[i];
  const Vec3 lo = spec.center - Vec3{rc, rc, rc};
  out.bonds = close_pairs(out.position, lo, 2.0 * rc, reach);
  report.bonds = static_cast<int64_t>(out.bonds.size());
  report.coordination_number = 2.0 * static_cast<double>(out.bonds.size()) / static_cast<double>(n);
  report.components = count_components(component_roots(n, out.bonds));
  largest = 0.0;
  for (const auto& [i, j] : close_pairs(out.position, lo, 2.0 * rc, 2.0 * r))
    largest = std::max(largest, 2.0 * r - norm(out.position[i] - out.position[j]));
  report.largest_overlap = largest / r;

  // Mass properties (equal grains).
  const double m = 4.0 / 3.0 * M_PI * r * r * r * spec.density;
  report.mass = m * static_cast<double>(n);
  Vec3 sum{0, 0, 0};
  for (const Vec3& p : out.position) sum += p;
  const Vec3 com = (1.0 / static_cast<double>(n)) * sum;
  report.center_of_mass = com;
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Identity() *
                            (static_cast<double>(n) * 0.4 * m * r * r);
  for (const Vec3& p : out.position) {
    const Eigen::Vector3d d(p.x - com.x, p.y - com.y, p.z - com.z);
    inertia += m * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
  }
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) report.inertia[a][b] = inertia(a, b);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(inertia,
                                                            Eigen::EigenvaluesOnly);
  for (int a = 0; a < 3; ++a) report.principal_moments[a] = eigen.eigenvalues()(a);

  // Motion: rigid translation plus rotation about the COM with K_w = ratio K_v.
  const Vec3 axis = (1.0 / norm(spec.spin_axis)) * spec.spin_axis;
  const Eigen::Vector3d a(axis.x, axis.y, axis.z);
  const double k_v = 0.5 * report.mass * dot(spec.velocity, spec.velocity);
  const double rate = std::sqrt(2.0 * spec.spin_energy_ratio * k_v / a.dot(inertia * a));
  const Vec3 w = rate * axis;
  out.angular_velocity = w;
  out.velocity.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    out.velocity[i] = spec.velocity + cross(w, out.position[i] - com);
  report.angular_velocity = w;
  report.translational_energy = k_v;
  const Eigen::Vector3d we(w.x, w.y, w.z);
  report.rotational_energy = 0.5 * we.dot(inertia * we);
  return out;
}

std::string describe_agglomerate(const AgglomerateReport& r) {
  const Vec3 c = r.center_of_mass, w = r.angular_velocity;
  std::string s;
  s += "agglomerate: " + std::to_string(r.grains) + " grains (ids " +
       std::to_string(r.first_id) + " to " + std::to_string(r.first_id + r.grains - 1) + "), " +
       std::to_string(r.bonds) + " bonds, coordination number " +
       number(r.coordination_number, "%.3f") + ", " + std::to_string(r.components) +
       (r.components == 1 ? " connected component" : " connected components (not one body)") +
       "\n";
  s += "  packing fraction " + number(r.packing_fraction, "%.4f") + ", mass " +
       number(r.mass * 1e3, "%.4g") + " g, centre of mass (" + number(c.x) + ", " +
       number(c.y) + ", " + number(c.z) + ") m\n";
  s += "  principal moments of inertia " + number(r.principal_moments[0]) + ", " +
       number(r.principal_moments[1]) + ", " + number(r.principal_moments[2]) + " kg m^2\n";
  s += "  angular velocity (" + number(w.x) + ", " + number(w.y) + ", " + number(w.z) +
       ") rad/s, K_v " + number(r.translational_energy) + " J, K_w " +
       number(r.rotational_energy) + " J\n";
  return s;
}

std::optional<AgglomerateOverlap> find_agglomerate_overlap(const ParticleSpec& particles,
                                                           std::size_t count,
                                                           const Agglomerate& agglomerate,
                                                           Vec3 center, double diameter) {
  const double r = agglomerate.grain_radius;
  for (std::size_t j = 0; j < count && j < particles.size(); ++j) {
    const Vec3 xj = particles.position[j];
    const double bound = 0.5 * diameter + particles.radius[j];
    const Vec3 dc = xj - center;
    if (dot(dc, dc) >= bound * bound) continue;
    const double contact = r + particles.radius[j];
    for (std::size_t g = 0; g < agglomerate.size(); ++g) {
      const Vec3 d = xj - agglomerate.position[g];
      if (dot(d, d) < contact * contact)
        return AgglomerateOverlap{static_cast<int64_t>(j), static_cast<int64_t>(g), norm(d),
                                  contact};
    }
  }
  return std::nullopt;
}

}  // namespace odem
