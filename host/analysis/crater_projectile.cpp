// The projectile after the impact (crater analysis, host/analysis/crater_steps.h): the final
// position of every projectile grain relative to the crater centre (r, azimuth theta, depth =
// surface_z - z, the paper's y), the centre of mass (grains weighted by r^3) and the penetration
// depth delta = surface_z - z_com; the broken bonds and the fragments (connected components of
// intact bonds, union-find); the histograms of r, theta, depth and (r, theta). Defined in
// cases/README.md, "Crater analysis" (Carvalho, Lima & Franklin, PRE 108, 054904, 2023).
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <vector>

#include "host/analysis/crater_steps.h"

namespace odem::crater {
namespace {

// Union-find with path halving.
struct DisjointSets {
  std::vector<int64_t> parent, size;
  explicit DisjointSets(std::size_t n) : parent(n), size(n, 1) {
    std::iota(parent.begin(), parent.end(), int64_t{0});
  }
  int64_t find(int64_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(int64_t a, int64_t b) {
    a = find(a), b = find(b);
    if (a == b) return;
    if (size[a] < size[b]) std::swap(a, b);
    parent[b] = a;
    size[a] += size[b];
  }
};

Histogram1D histogram(const std::vector<double>& v, double lo, double width, std::size_t bins) {
  Histogram1D h;
  h.lo = lo;
  h.width = width;
  h.counts.assign(bins, 0);
  for (double x : v) {
    long k = static_cast<long>(std::floor((x - lo) / width));
    k = std::clamp(k, 0L, static_cast<long>(bins) - 1);
    ++h.counts[k];
  }
  return h;
}

double mode_of(const Histogram1D& h) {
  if (h.counts.empty()) return kNaN;
  const auto it = std::max_element(h.counts.begin(), h.counts.end());  // first of the ties
  if (*it == 0) return kNaN;
  return h.centre(static_cast<std::size_t>(it - h.counts.begin()));
}

}  // namespace

std::unordered_map<int64_t, int64_t> collect_projectile_grains(const ParticleState& final_state,
                                                               const CraterAnalysisSpec& spec,
                                                               CraterMetrics& m) {
  const double cx = m.center_x, cy = m.center_y;
  std::unordered_map<int64_t, int64_t> proj_index;  // global id -> index in m.grains
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < final_state.size(); ++i)
    if (is_projectile(final_state, i)) order.push_back(i);
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return final_state.id[a] < final_state.id[b]; });
  double w = 0;
  Vec3 com{0, 0, 0};
  for (std::size_t i : order) {
    ProjectileGrain g;
    g.id = final_state.id[i];
    g.position = final_state.position[i];
    g.radius = final_state.radius[i];
    g.r = std::hypot(g.position.x - cx, g.position.y - cy);
    g.theta = azimuth_deg(g.position.x - cx, g.position.y - cy);
    g.depth = spec.surface_z - g.position.z;
    proj_index[g.id] = static_cast<int64_t>(m.grains.size());
    m.grains.push_back(g);
    const double wi = g.radius * g.radius * g.radius;
    w += wi;
    com += wi * g.position;
  }
  m.projectile_grains = static_cast<int64_t>(m.grains.size());
  if (!m.grains.empty()) {
    m.projectile_com = (1.0 / w) * com;
    m.penetration_depth = spec.surface_z - m.projectile_com.z;
    m.deepest_grain_depth = -std::numeric_limits<double>::infinity();
    m.deepest_grain_bottom_depth = m.deepest_grain_depth;
    for (const ProjectileGrain& g : m.grains) {
      m.deepest_grain_depth = std::max(m.deepest_grain_depth, g.depth);
      m.deepest_grain_bottom_depth = std::max(m.deepest_grain_bottom_depth, g.depth + g.radius);
    }
  }
  return proj_index;
}

void find_fragments(const BondState& bonds, const std::unordered_map<int64_t, int64_t>& proj_index,
                    const CraterAnalysisSpec& spec, CraterMetrics& m) {
  const double cx = m.center_x, cy = m.center_y;
  m.bonds = static_cast<int64_t>(bonds.size());
  m.broken_bonds = static_cast<int64_t>(bonds.broken());
  if (m.bonds > 0) m.broken_bond_percent = 100.0 * m.broken_bonds / m.bonds;
  if (m.grains.empty()) return;
  DisjointSets ds(m.grains.size());
  for (std::size_t k = 0; k < bonds.size(); ++k) {
    if (k < bonds.broken_step.size() && bonds.broken_step[k] >= 0) continue;
    const auto ia = proj_index.find(bonds.a[k]), ib = proj_index.find(bonds.b[k]);
    if (ia == proj_index.end() || ib == proj_index.end()) continue;
    ds.unite(ia->second, ib->second);
  }
  std::unordered_map<int64_t, std::size_t> root_to_fragment;
  std::vector<double> wsum;
  for (std::size_t i = 0; i < m.grains.size(); ++i) {
    const int64_t root = ds.find(static_cast<int64_t>(i));
    auto [it, fresh] = root_to_fragment.emplace(root, m.fragments.size());
    if (fresh) m.fragments.emplace_back(), wsum.push_back(0.0);
    Fragment& f = m.fragments[it->second];
    const ProjectileGrain& g = m.grains[i];
    const double wi = g.radius * g.radius * g.radius;
    ++f.size;
    f.com += wi * g.position;
    wsum[it->second] += wi;
  }
  for (std::size_t k = 0; k < m.fragments.size(); ++k) {
    Fragment& f = m.fragments[k];
    f.com = (1.0 / wsum[k]) * f.com;
    f.r = std::hypot(f.com.x - cx, f.com.y - cy);
    f.theta = azimuth_deg(f.com.x - cx, f.com.y - cy);
    f.depth = spec.surface_z - f.com.z;
  }
  std::sort(m.fragments.begin(), m.fragments.end(), [](const Fragment& a, const Fragment& b) {
    if (a.size != b.size) return a.size > b.size;
    return a.com.z < b.com.z;
  });
  m.fragment_count = static_cast<int64_t>(m.fragments.size());
  m.largest_fragment = m.fragments.front().size;
  m.largest_fragment_fraction = static_cast<double>(m.largest_fragment) / m.projectile_grains;
  for (const Fragment& f : m.fragments) m.single_grains += f.size == 1;
}

void projectile_distributions(const CraterAnalysisSpec& spec, CraterMetrics& m) {
  if (m.grains.empty()) return;
  const double R = spec.container_radius;
  double mean_d = 0;
  std::vector<double> rs, ts, ds;
  for (const ProjectileGrain& g : m.grains) {
    mean_d += 2 * g.radius;
    rs.push_back(g.r);
    ts.push_back(g.theta);
    ds.push_back(g.depth);
  }
  mean_d /= m.grains.size();
  const double rbin = spec.r_bin > 0 ? spec.r_bin : 2 * mean_d;
  const double dbin = spec.depth_bin > 0 ? spec.depth_bin : mean_d;
  const double tbin = 360.0 / spec.theta_bins;
  const double rtop = std::max(R, *std::max_element(rs.begin(), rs.end()));
  const std::size_t nr = std::max<std::size_t>(1, static_cast<std::size_t>(std::floor(rtop / rbin)) + 1);
  m.hist_r = histogram(rs, 0.0, rbin, nr);
  m.hist_theta = histogram(ts, 0.0, tbin, spec.theta_bins);
  const double dlo = std::floor(*std::min_element(ds.begin(), ds.end()) / dbin) * dbin;
  const double dhi = *std::max_element(ds.begin(), ds.end());
  const std::size_t nd = static_cast<std::size_t>(std::floor((dhi - dlo) / dbin)) + 1;
  m.hist_depth = histogram(ds, dlo, dbin, nd);
  Histogram2D& h2 = m.hist_r_theta;
  h2.r_lo = 0;
  h2.r_width = rbin;
  h2.theta_lo = 0;
  h2.theta_width = tbin;
  h2.nr = static_cast<int>(nr);
  h2.ntheta = spec.theta_bins;
  h2.counts.assign(nr * spec.theta_bins, 0);
  for (const ProjectileGrain& g : m.grains) {
    const long ir = std::clamp(static_cast<long>(std::floor(g.r / rbin)), 0L, static_cast<long>(nr) - 1);
    const long it = std::clamp(static_cast<long>(std::floor(g.theta / tbin)), 0L,
                               static_cast<long>(spec.theta_bins) - 1);
    ++h2.counts[ir * spec.theta_bins + it];
  }
  m.most_probable_radius = mode_of(m.hist_r);
  m.most_probable_depth = mode_of(m.hist_depth);
}

}  // namespace odem::crater
