// Random polydisperse grains for pouring a bed ([[random_grains]] in a case file).
//
// Diameters come from a Gaussian truncated to [diameter_min, diameter_max] (rejection sampling);
// positions from a jittered simple-cubic lattice of pitch a = 1.05 diameter_max inside a region
// (a z-axis cylinder or a box). Every site can hold the largest grain with 2 % of its radius to
// spare from the region boundary; sites are filled layer by layer from the bottom (z_min) up, and
// within a layer row by row (y, then x, ascending). Each grain is shifted at random inside the
// free space of its site: at most a/2 - r from the site along every axis (so no two grains
// overlap) and still clear of the region boundary by 2 % of its radius.
//
// Everything is deterministic for a seed and the same with every standard library and compiler:
// std::mt19937_64 (whose output sequence the C++ standard fixes) with our own transforms to
// uniform and normal numbers (std::*_distribution differ between libstdc++ and libc++).
#pragma once
#include <cstdint>
#include <random>
#include <vector>

#include "kernels/core/vec3.h"

namespace odem {

// Uniform and normal deviates from std::mt19937_64 with portable transforms.
class Random {
 public:
  explicit Random(uint64_t seed) : engine_(seed) {}
  // In [0, 1): the top 53 bits of one draw, times 2^-53.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  // In [a, b).
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  // Standard normal (Box–Muller, both values of a pair used in turn).
  double normal();

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

// A Gaussian (mean, std) truncated to [min, max] by rejection; std = 0 gives `mean`.
// Requires min <= mean <= max.
double truncated_gaussian(Random& random, double mean, double std, double min, double max);

struct RandomGrainsSpec {
  enum class Region { cylinder, box };

  int64_t count = 0;
  double diameter_mean = 0.0;  // m
  double diameter_std = 0.0;   // m; 0 = monodisperse
  double diameter_min = 0.0;   // m, > 0
  double diameter_max = 0.0;   // m, >= diameter_min
  Region region = Region::cylinder;
  double center_x = 0.0, center_y = 0.0;  // cylinder axis (parallel to z)
  double radius = 0.0;                    // cylinder radius
  double z_min = 0.0, z_max = 0.0;        // cylinder extent along z
  Vec3 box_min{0, 0, 0}, box_max{0, 0, 0};  // box corners
  uint64_t seed = 1;
};

// How the region's lattice holds grains.
struct GrainLattice {
  double pitch = 0.0;          // 1.05 diameter_max
  int64_t sites_per_layer = 0;
  int64_t layers = 0;
  int64_t capacity() const { return sites_per_layer * layers; }
};

struct GeneratedGrains {
  std::vector<Vec3> position;
  std::vector<double> radius;
  std::size_t size() const { return radius.size(); }
};

// Clearance of every grain from the region boundary, as a fraction of its radius.
constexpr double kGrainRegionClearance = 0.02;
// Lattice pitch over the largest diameter.
constexpr double kGrainLatticePitch = 1.05;

GrainLattice grain_lattice(const RandomGrainsSpec& spec);

// The grains, in fill order. Throws InputError for an inconsistent spec, and when the region
// cannot hold `count` grains (saying how many fit, and for a cylinder or box what z_max would be
// needed).
GeneratedGrains generate_random_grains(const RandomGrainsSpec& spec);

}  // namespace odem
