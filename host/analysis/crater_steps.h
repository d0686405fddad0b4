// The steps of analyse_crater() (host/analysis/crater_analysis.cpp) and the helpers they share.
// Internal to host/analysis: the public interface is host/analysis/crater_analysis.h, whose
// header comment states the sign conventions; every quantity is defined in cases/README.md,
// "Crater analysis" (after Carvalho, Lima & Franklin, Phys. Rev. E 108, 054904 (2023)).
//   crater_surface.cpp     the bed surface: topography maps, smoothing, profiles, surface height
//   crater_rim.cpp         the crater: centre (depression centroid), rim crest, diameter, depth
//   circle_fit.cpp         the circle fitted to the rim crest
//   crater_projectile.cpp  the projectile: grain positions, fragments, distributions
//   packing_fraction.cpp   the packing fraction of the bottom cylinder
//   crater_outputs.cpp     summary.json's "crater" section and the CSV files
#pragma once
#include <cstdint>
#include <limits>
#include <unordered_map>
#include <vector>

#include "host/analysis/crater_analysis.h"

namespace odem::crater {

constexpr double kPi = 3.14159265358979323846;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool is_projectile(const ParticleState& s, std::size_t i);

// Throws InputError for a spec the analysis cannot use.
void check_spec(const CraterAnalysisSpec& spec);

// Azimuth in degrees, [0, 360).
double azimuth_deg(double dx, double dy);

// NaN-aware box mean of half-width k; cells that are NaN stay NaN.
TopographyMap smooth(const TopographyMap& m, int k);

// The distances analyse_crater() searches within (spec values, or their defaults).
struct CraterSearch {
  double search_radius = 0;  // crater centre and depth (no rim) within this of spec.center
  double rim_search = 0;     // rim crest rays end here
};

// Sets m.crater_found, m.lowest_x/y and m.center_x/y (the nominal centre when no crater):
// the lowest cell of the smoothed map within the search radius, and the centroid of the
// depression connected to it.
void find_crater_centre(const TopographyMap& smoothed, const CraterAnalysisSpec& spec,
                        const CraterSearch& search, CraterMetrics& m);

// The crest point of every ray from the crater centre that finds one (m.rim).
std::vector<RimPoint> rim_crest_points(const TopographyMap& map, const TopographyMap& smoothed,
                                       const CraterAnalysisSpec& spec, const CraterSearch& search,
                                       const CraterMetrics& m);

// From m.rim: the fitted circle, equivalent diameter, asymmetry, rim heights and D_c.
void measure_rim(const CraterAnalysisSpec& spec, CraterMetrics& m);

// m.depth, m.depth_bed_only, m.depression_equivalent_diameter and m.depth_at_center.
void measure_depth(const TopographyMap& map, const TopographyMap& bed_only,
                   const CraterSearch& search, CraterMetrics& m);

// m.grains (in id order), their centre of mass, penetration and deepest depths; returns the
// index in m.grains of each projectile grain's id.
std::unordered_map<int64_t, int64_t> collect_projectile_grains(const ParticleState& final_state,
                                                               const CraterAnalysisSpec& spec,
                                                               CraterMetrics& m);

// Bond counts and the fragments (connected components of intact bonds among projectile grains).
void find_fragments(const BondState& bonds, const std::unordered_map<int64_t, int64_t>& proj_index,
                    const CraterAnalysisSpec& spec, CraterMetrics& m);

// Histograms of the projectile grains' r, theta, depth and (r, theta); the most probable r, depth.
void projectile_distributions(const CraterAnalysisSpec& spec, CraterMetrics& m);

// The packing fraction of the bottom cylinder before and after the impact.
void measure_packing(const ParticleState& final_state, const ParticleState* before_impact,
                     const CraterAnalysisSpec& spec, CraterMetrics& m);

}  // namespace odem::crater
