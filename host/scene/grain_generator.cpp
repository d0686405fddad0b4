// No contraction to fused multiply-adds under clang's default -ffp-contract=on (GCC has no such
// pragma; the CPU builds pass -ffp-contract=off), placed before the includes so that it covers
// the inline Vec3 and Random code: the generated grains are then bitwise the same with g++ and
// clang, with or without FMA hardware.
#if defined(__clang__)
#pragma STDC FP_CONTRACT OFF
#endif

#include "host/scene/grain_generator.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "host/common/errors.h"

namespace odem {
namespace {

std::string number(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", x);
  return buffer;
}

// Positions of the sites of one layer, (x, y), in fill order (rows of increasing y, each of
// increasing x).
struct LayerSites {
  std::vector<double> x, y;
};

// Lattice of pitch a whose sites hold a grain of radius r_max clear of the region by c r_max.
LayerSites layer_sites(const RandomGrainsSpec& s, double a, double clear) {
  LayerSites sites;
  if (s.region == RandomGrainsSpec::Region::cylinder) {
    const double reach = s.radius - clear;  // largest distance of a site from the axis
    if (reach < 0.0) return sites;
    const long n = static_cast<long>(std::floor(reach / a));
    for (long j = -n; j <= n; ++j)
      for (long i = -n; i <= n; ++i) {
        const double dx = static_cast<double>(i) * a, dy = static_cast<double>(j) * a;
        if (dx * dx + dy * dy > reach * reach) continue;
        sites.x.push_back(s.center_x + dx);
        sites.y.push_back(s.center_y + dy);
      }
    return sites;
  }
  // Box: as many sites as fit along x and y, the lattice centred between the faces.
  auto axis = [&](double lo, double hi, std::vector<double>& out) {
    const double span = hi - lo;
    if (span < 2.0 * clear) return;
    const long n = static_cast<long>(std::floor((span - 2.0 * clear) / a)) + 1;
    const double first = lo + 0.5 * (span - static_cast<double>(n - 1) * a);
    for (long i = 0; i < n; ++i) out.push_back(first + static_cast<double>(i) * a);
  };
  std::vector<double> xs, ys;
  axis(s.box_min.x, s.box_max.x, xs);
  axis(s.box_min.y, s.box_max.y, ys);
  for (double y : ys)
    for (double x : xs) {
      sites.x.push_back(x);
      sites.y.push_back(y);
    }
  return sites;
}

void region_z(const RandomGrainsSpec& s, double& z_min, double& z_max) {
  if (s.region == RandomGrainsSpec::Region::cylinder) {
    z_min = s.z_min;
    z_max = s.z_max;
  } else {
    z_min = s.box_min.z;
    z_max = s.box_max.z;
  }
}

int64_t layer_count(double z_min, double z_max, double a, double clear) {
  const double span = z_max - z_min;
  if (span < 2.0 * clear) return 0;
  return static_cast<int64_t>(std::floor((span - 2.0 * clear) / a)) + 1;
}

void check_spec(const RandomGrainsSpec& s) {
  if (s.count < 1) throw InputError("count must be >= 1");
  if (!(s.diameter_min > 0.0) || !(s.diameter_max >= s.diameter_min) ||
      !std::isfinite(s.diameter_max))
    throw InputError("need 0 < diameter_min <= diameter_max");
  if (!(s.diameter_mean >= s.diameter_min && s.diameter_mean <= s.diameter_max))
    throw InputError("diameter_mean must be in [diameter_min, diameter_max]");
  if (!(s.diameter_std >= 0.0) || !std::isfinite(s.diameter_std))
    throw InputError("diameter_std must be >= 0");
  if (s.region == RandomGrainsSpec::Region::cylinder) {
    if (!(s.radius > 0.0)) throw InputError("the cylinder radius must be > 0");
    if (!(s.z_min < s.z_max) || !std::isfinite(s.z_min) || !std::isfinite(s.z_max))
      throw InputError("need finite z_min < z_max");
  } else if (!(s.box_min.x < s.box_max.x && s.box_min.y < s.box_max.y &&
               s.box_min.z < s.box_max.z)) {
    throw InputError("the box max must be greater than its min in every component");
  }
}

}  // namespace

double Random::normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  const double u1 = 1.0 - uniform();  // (0, 1]: the logarithm stays finite
  const double u2 = uniform();
  const double rho = std::sqrt(-2.0 * std::log(u1));
  const double theta = 2.0 * M_PI * u2;
  spare_ = rho * std::sin(theta);
  has_spare_ = true;
  return rho * std::cos(theta);
}

double truncated_gaussian(Random& random, double mean, double std, double min, double max) {
  if (std == 0.0) return mean;
  for (;;) {
    const double x = mean + std * random.normal();
    if (x >= min && x <= max) return x;
  }
}

GrainLattice grain_lattice(const RandomGrainsSpec& spec) {
  check_spec(spec);
  GrainLattice lattice;
  const double a = kGrainLatticePitch * spec.diameter_max;
  const double clear = (1.0 + kGrainRegionClearance) * 0.5 * spec.diameter_max;
  lattice.pitch = a;
  lattice.sites_per_layer = static_cast<int64_t>(layer_sites(spec, a, clear).x.size());
  double z_min = 0.0, z_max = 0.0;
  region_z(spec, z_min, z_max);
  lattice.layers = layer_count(z_min, z_max, a, clear);
  return lattice;
}

GeneratedGrains generate_random_grains(const RandomGrainsSpec& spec) {
  check_spec(spec);
  const double a = kGrainLatticePitch * spec.diameter_max;
  const double c = 1.0 + kGrainRegionClearance;
  const double clear = c * 0.5 * spec.diameter_max;
  const LayerSites sites = layer_sites(spec, a, clear);
  double z_min = 0.0, z_max = 0.0;
  region_z(spec, z_min, z_max);
  const int64_t per_layer = static_cast<int64_t>(sites.x.size());
  const int64_t layers = layer_count(z_min, z_max, a, clear);
  const std::string lattice_text =
      "lattice pitch 1.05 diameter_max = " + number(a) + " m, sites clear of the region by " +
      number(100 * kGrainRegionClearance) + " % of the largest radius";

  if (per_layer == 0)
    throw InputError("the region is too narrow to hold one grain of diameter_max = " +
                     number(spec.diameter_max) + " m (" + lattice_text + ")");
  if (layers == 0)
    throw InputError("the region is too low to hold one grain of diameter_max = " +
                     number(spec.diameter_max) + " m: its height must be >= " +
                     number(2.0 * clear) + " m");
  if (per_layer * layers < spec.count) {
    const int64_t needed_layers = (spec.count + per_layer - 1) / per_layer;
    const double needed_z_max =
        z_min + 2.0 * clear + static_cast<double>(needed_layers - 1) * a;
    throw InputError("the region holds only " + std::to_string(per_layer * layers) +
                     " grains (" + std::to_string(per_layer) + " per layer x " +
                     std::to_string(layers) + " layers; " + lattice_text + "); count = " +
                     std::to_string(spec.count) + " needs " + std::to_string(needed_layers) +
                     " layers, i.e. z_max >= " + number(needed_z_max) + " m");
  }

  Random random(spec.seed);
  GeneratedGrains out;
  const std::size_t n = static_cast<std::size_t>(spec.count);
  out.radius.resize(n);
  out.position.resize(n);
  // All diameters first, so that the size sequence of a seed does not depend on the region.
  for (std::size_t k = 0; k < n; ++k)
    out.radius[k] = 0.5 * truncated_gaussian(random, spec.diameter_mean, spec.diameter_std,
                                             spec.diameter_min, spec.diameter_max);

  const bool cylinder = spec.region == RandomGrainsSpec::Region::cylinder;
  // A jitter along one axis: within the site's free space [-h, h] and the region [lo, hi].
  auto jitter = [&](double site, double h, double lo, double hi) {
    const double from = std::max(-h, lo - site), to = std::min(h, hi - site);
    return site + random.uniform(from, to);
  };
  for (std::size_t k = 0; k < n; ++k) {
    const double r = out.radius[k];
    const double h = 0.5 * a - r;  // > 0: a > diameter_max >= 2 r
    const std::size_t site = k % static_cast<std::size_t>(per_layer);
    const double zs = z_min + clear + static_cast<double>(k / per_layer) * a;
    const double xs = sites.x[site], ys = sites.y[site];
    Vec3 x{xs, ys, zs};
    if (cylinder) {
      // Uniform in the site's square, kept inside the cylinder (radius - 1.02 r) by rejection;
      // the site itself is always inside, so after 16 misses (rare) the grain stays on it.
      const double reach = spec.radius - c * r;
      for (int attempt = 0; attempt < 16; ++attempt) {
        const double px = xs + random.uniform(-h, h), py = ys + random.uniform(-h, h);
        const double dx = px - spec.center_x, dy = py - spec.center_y;
        if (dx * dx + dy * dy <= reach * reach) {
          x.x = px;
          x.y = py;
          break;
        }
      }
    } else {
      x.x = jitter(xs, h, spec.box_min.x + c * r, spec.box_max.x - c * r);
      x.y = jitter(ys, h, spec.box_min.y + c * r, spec.box_max.y - c * r);
    }
    x.z = jitter(zs, h, z_min + c * r, z_max - c * r);
    out.position[k] = x;
  }
  return out;
}

}  // namespace odem
