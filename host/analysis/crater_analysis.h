// Crater analysis of a final bed state (host side): topography maps, profiles, crater centre,
// depth, rim, diameter (circle fit over the corona), penetration depth, broken bonds and
// fragments, final positions of the projectile grains, and the packing fraction of the bottom of
// the bed — the measurements of Carvalho, Lima & Franklin, Phys. Rev. E 108, 054904 (2023).
// Every quantity is defined in cases/README.md, "Crater analysis". The implementation:
// analyse_crater() in host/analysis/crater_analysis.cpp calls the steps that
// host/analysis/crater_steps.h declares (one file per step).
//
// Sign conventions. odem's z points up. The paper's vertical coordinate y points down with its
// origin on the undisturbed surface, so:
//   - TopographyMap::elevation is z-up: (top of the highest grain) - surface_z, > 0 above;
//   - every *depth* here (crater depth, penetration depth, grain depth, depth histogram) is in the
//     paper's convention: surface_z - z, > 0 below the undisturbed surface;
//   - rim heights are heights above the surface (> 0 for a raised rim; the paper's y = -height);
//   - the CSV files carry both, as `elevation` (up) and `y_paper` (= -elevation, down).
// Horizontal coordinates are odem's x, y; azimuths theta are degrees in [0, 360) measured from +x
// towards +y about the crater centre.
#pragma once
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "kernels/core/vec3.h"
#include "host/engine/particle_state.h"

namespace odem {

struct CraterAnalysisSpec {
  Vec3 center{0, 0, 0};        // nominal impact point (x, y; z ignored) and the container's axis
  double surface_z = 0;        // undisturbed free-surface height (z up), from the bed before impact
                               // (free_surface_height() measures it the same way the maps do)
  double container_radius = 0; // bed radius (m), > 0; the maps cover the square around it
  double cell = 0;             // topography grid spacing (m); 0 = 2 x mean bed-grain diameter
  double resting_speed = 0.05; // bed grains faster than this (m/s) are in flight, not part of
                               // the surface (ejecta still airborne when the run ends)
  double bottom_height = 0.02; // packing-fraction region: bottom cylinder of this height (m)
  double floor_z = std::numeric_limits<double>::quiet_NaN();  // container floor; NaN = lowest grain
                               // bottom min(z - r) of before_impact (else of the final state)
  double wall_margin = 0;      // packing region radius = container_radius - wall_margin;
                               // 0 = one largest grain diameter
  // Crater finding.
  bool metrics_include_projectile = true;  // crater metrics from the map with projectile grains
                                           // (the full free surface, as the paper's figures);
                                           // false = from the bed-only map
  int smooth_cells = 1;         // box smoothing half-width (cells) for centre and rim finding
  double search_radius = 0;     // crater searched within this distance of `center`; 0 = R/2
  double rim_search_radius = 0; // rim crest rays end here (from the crater centre); 0 = 0.9 R
  double depression_fraction = 0.3;  // depression = cells below this fraction of the lowest
                                     // smoothed elevation (connected to the lowest cell)
  int rays = 72;                // azimuthal directions for the rim crest
  bool geometric_refine = true; // Gauss-Newton refinement of the algebraic (Kasa) circle fit
  double asymmetry_limit = 1.3; // D_c = fitted diameter while asymmetry <= this, else equivalent
  // Projectile-grain histograms (0 = default).
  double r_bin = 0;             // radial bin (m); 0 = 2 x mean projectile-grain diameter
  int theta_bins = 36;          // azimuthal bins over 360 degrees
  double depth_bin = 0;         // depth bin (m); 0 = mean projectile-grain diameter
};

// Elevation of the free surface (top of the highest grain, z + r, whose centre lies in the cell)
// minus surface_z, on a regular grid; NaN where no grain centre lies in the cell or the cell's
// centre is outside the container. Cell (i, j) spans [x0 + i cell, x0 + (i+1) cell) x
// [y0 + j cell, ...); elevation[j * nx + i].
struct TopographyMap {
  double x0 = 0, y0 = 0, cell = 0;
  int nx = 0, ny = 0;
  std::vector<double> elevation;
  double at(int i, int j) const { return elevation[static_cast<std::size_t>(j) * nx + i]; }
  double cx(int i) const { return x0 + (i + 0.5) * cell; }  // cell centre
  double cy(int j) const { return y0 + (j + 0.5) * cell; }
  // Bilinear interpolation between cell centres, ignoring NaN corners (NaN if all four are).
  double sample(double x, double y) const;
};

// A vertical section of a map through (x_c, y_c) along x (axis 0) or y (axis 1).
struct CraterProfile {
  std::vector<double> s;          // signed horizontal distance from the crater centre (m)
  std::vector<double> elevation;  // z-up elevation above the undisturbed surface (m), NaN = none
};

struct Histogram1D {
  double lo = 0, width = 1;       // bin k spans [lo + k width, lo + (k+1) width)
  std::vector<int64_t> counts;
  double centre(std::size_t k) const { return lo + (k + 0.5) * width; }
};

struct Histogram2D {              // radius (rows) x azimuth (columns), counts[ir * ntheta + it]
  double r_lo = 0, r_width = 1, theta_lo = 0, theta_width = 10;
  int nr = 0, ntheta = 0;
  std::vector<int64_t> counts;
};

struct RimPoint {
  double theta = 0;      // azimuth of the ray (degrees)
  double r = 0;          // crest radius from the crater centre (m)
  double x = 0, y = 0;   // crest position
  double elevation = 0;  // map elevation at the crest (m, z up)
  double residual = 0;   // distance to the fitted circle (m), > 0 outside
};

struct ProjectileGrain {
  int64_t id = 0;
  Vec3 position{0, 0, 0};
  double radius = 0;     // grain radius
  double r = 0;          // horizontal distance from the crater centre
  double theta = 0;      // azimuth (degrees)
  double depth = 0;      // surface_z - z of the centre (paper's y, > 0 below the surface)
};

struct Fragment {        // a connected component of intact bonds among projectile grains
  int64_t size = 0;      // grains
  Vec3 com{0, 0, 0};     // centre of mass (grains weighted by r^3)
  double r = 0, theta = 0, depth = 0;  // of the COM, as for ProjectileGrain
};

struct CraterMetrics {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  // Set-up.
  double surface_z = 0, cell = 0, container_radius = 0;
  Vec3 nominal_center{0, 0, 0};
  bool metrics_include_projectile = true;
  // Crater (from the map with projectile grains unless metrics_include_projectile = false).
  bool crater_found = false;        // a depression below the surface was found
  double center_x = kNaN, center_y = kNaN;  // depression centroid (the crater centre)
  double lowest_x = kNaN, lowest_y = kNaN;  // lowest smoothed cell
  double depth = kNaN;              // -(lowest elevation) inside the rim, > 0 below the surface
  double depth_bed_only = kNaN;     // the same on the bed-only map
  double depth_at_center = kNaN;    // -(elevation at the crater centre)
  double rim_height = kNaN;         // max elevation of the rim crest points (corona), > 0 above
  double rim_height_mean = kNaN;    // their mean
  std::vector<RimPoint> rim;        // crest point of every ray that found one
  double fit_center_x = kNaN, fit_center_y = kNaN;
  double fit_diameter = kNaN;       // 2 x radius of the circle fitted to the crest points
  double fit_rms = kNaN;            // RMS distance of the crest points from that circle
  int fit_points = 0;
  double equivalent_diameter = kNaN;  // sqrt(4 A / pi), A = area inside the crest polygon
  double depression_equivalent_diameter = kNaN;  // same, A = cells inside it below the surface
  double asymmetry = kNaN;          // max / min crest radius
  double diameter = kNaN;           // D_c: fit_diameter, or equivalent_diameter when asymmetric
  std::string diameter_method;      // "circle_fit" | "equivalent" | "none"
  // Projectile.
  int64_t projectile_grains = 0;
  Vec3 projectile_com{kNaN, kNaN, kNaN};
  double penetration_depth = kNaN;  // delta = surface_z - z_com (> 0 below the surface)
  double deepest_grain_depth = kNaN;         // max(surface_z - z) over projectile grain centres
  double deepest_grain_bottom_depth = kNaN;  // max(surface_z - (z - r))
  std::vector<ProjectileGrain> grains;       // in id order
  // Bonds and fragments.
  int64_t bonds = 0, broken_bonds = 0;
  double broken_bond_percent = kNaN;  // 100 broken / bonds (NaN without bonds)
  std::vector<Fragment> fragments;    // by size, largest first (ties: lowest z of COM first)
  int64_t fragment_count = 0, largest_fragment = 0, single_grains = 0;
  double largest_fragment_fraction = kNaN;  // largest / projectile grains
  // Projectile-grain distributions.
  Histogram1D hist_r, hist_theta, hist_depth;
  Histogram2D hist_r_theta;
  double most_probable_radius = kNaN;  // centre of the fullest r bin (smallest r on ties)
  double most_probable_depth = kNaN;   // centre of the fullest depth bin
  // Packing fraction of the bottom cylinder.
  double floor_z = kNaN, packing_region_radius = kNaN, bottom_height = kNaN;
  double packing_before = kNaN, packing_after = kNaN;
  double packing_change_percent = kNaN;  // 100 (after - before) / before
};

// The undisturbed surface height of a bed (z up): median over the cells within 0.8 R of the
// container axis of the top of the highest non-projectile grain in the cell (the same cells as
// topography()). Pass the bed before impact; its result is CraterAnalysisSpec::surface_z.
double free_surface_height(const ParticleState& bed, const CraterAnalysisSpec& spec);

// The grid spacing a spec resolves to (spec.cell, or 2 x mean bed-grain diameter).
double resolve_cell(const ParticleState& state, const CraterAnalysisSpec& spec);

TopographyMap topography(const ParticleState& state, const CraterAnalysisSpec& spec,
                         bool include_projectile);

// Profile of `map` through (xc, yc) along x (axis 0) or y (axis 1), sampled at the map's cell
// centres along that axis (bilinear across the other).
CraterProfile profile(const TopographyMap& map, double xc, double yc, int axis);

// Volume fraction of solid in the cylinder of radius `radius` about (ax, ay), floor_z <= z <=
// floor_z + height, with every sphere's exact volume inside the slab (spherical caps) and the
// part inside the cylinder integrated exactly for spheres crossing its side (circle-circle lens
// areas integrated over the sphere's height by Gauss-Legendre quadrature).
double packing_fraction(const ParticleState& state, double ax, double ay, double radius,
                        double floor_z, double height);

// All metrics. Throws InputError for a spec without container_radius > 0 or an empty state.
CraterMetrics analyse_crater(const ParticleState& final_state, const BondState& bonds,
                             const CraterAnalysisSpec& spec,
                             const ParticleState* before_impact /* for packing before, may be null */);

// The summary.json "crater" section (NaN as null; histograms and per-grain lists left to the
// CSV files, the largest fragments listed).
nlohmann::json to_json(const CraterMetrics& m);

// Writes into `dir` (created if needed), each file atomically:
//   crater.json                      to_json(m)
//   topography_with_projectile.csv   x,y,elevation,y_paper      (cell centres, empty cells skipped)
//   topography_bed_only.csv          x,y,elevation,y_paper
//   profile_x.csv, profile_y.csv     r,elevation_with,elevation_bed_only,y_paper_with,y_paper_bed_only
//                                    (r signed along x or y from the crater centre)
//   rim_points.csv                   theta_deg,r,x,y,elevation,residual
//   projectile_grains.csv            id,x,y,z,radius,r,theta_deg,depth
//   fragments.csv                    rank,size,x,y,z,r,theta_deg,depth
//   projectile_hist_r.csv            r_lo,r_hi,count
//   projectile_hist_theta.csv        theta_lo,theta_hi,count
//   projectile_hist_depth.csv        depth_lo,depth_hi,count
//   projectile_hist_r_theta.csv      r_lo,r_hi,theta_lo,theta_hi,count
// Throws OutputError.
void write_crater_outputs(const std::string& dir, const CraterMetrics& m, const TopographyMap& with,
                          const TopographyMap& without);

}  // namespace odem
