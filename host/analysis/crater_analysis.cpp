// analyse_crater(), step by step (host/analysis/crater_steps.h names the files of the steps),
// and the helpers the steps share. The method and every quantity: cases/README.md, "Crater
// analysis" (after Carvalho, Lima & Franklin, Phys. Rev. E 108, 054904 (2023)).
#include "host/analysis/crater_analysis.h"

#include <cmath>

#include "kernels/core/particle_flags.h"
#include "host/analysis/crater_steps.h"
#include "host/common/errors.h"

namespace odem {
namespace crater {

bool is_projectile(const ParticleState& s, std::size_t i) {
  return (s.flags[i] & kFlagProjectile) != 0;
}

void check_spec(const CraterAnalysisSpec& spec) {
  if (!(spec.container_radius > 0) || !std::isfinite(spec.container_radius))
    throw InputError("crater analysis: container_radius must be > 0");
  if (spec.cell < 0 || !std::isfinite(spec.cell))
    throw InputError("crater analysis: cell must be >= 0");
  if (!(spec.bottom_height > 0)) throw InputError("crater analysis: bottom_height must be > 0");
  if (spec.rays < 3) throw InputError("crater analysis: rays must be >= 3");
  if (spec.theta_bins < 1) throw InputError("crater analysis: theta_bins must be >= 1");
  if (spec.smooth_cells < 0) throw InputError("crater analysis: smooth_cells must be >= 0");
  if (!(spec.depression_fraction > 0 && spec.depression_fraction < 1))
    throw InputError("crater analysis: depression_fraction must be in (0, 1)");
}

double azimuth_deg(double dx, double dy) {
  double t = std::atan2(dy, dx) * 180.0 / kPi;
  if (t < 0) t += 360.0;
  if (t >= 360.0) t -= 360.0;
  return t;
}

}  // namespace crater

CraterMetrics analyse_crater(const ParticleState& final_state, const BondState& bonds,
                             const CraterAnalysisSpec& spec, const ParticleState* before_impact) {
  crater::check_spec(spec);
  if (final_state.size() == 0) throw InputError("crater analysis: empty particle state");
  CraterMetrics m;
  m.surface_z = spec.surface_z;
  m.container_radius = spec.container_radius;
  m.nominal_center = spec.center;
  m.metrics_include_projectile = spec.metrics_include_projectile;
  m.cell = resolve_cell(final_state, spec);
  CraterAnalysisSpec sp = spec;
  sp.cell = m.cell;
  const double R = spec.container_radius;
  crater::CraterSearch search;
  search.search_radius = spec.search_radius > 0 ? spec.search_radius : 0.5 * R;
  search.rim_search = spec.rim_search_radius > 0 ? spec.rim_search_radius : 0.9 * R;

  // The bed surface with and without the projectile grains; the crater metrics from one of them.
  const TopographyMap with = topography(final_state, sp, true);
  const TopographyMap without = topography(final_state, sp, false);
  const TopographyMap& M = spec.metrics_include_projectile ? with : without;
  const TopographyMap S = crater::smooth(M, spec.smooth_cells);

  crater::find_crater_centre(S, spec, search, m);
  m.rim = crater::rim_crest_points(M, S, spec, search, m);
  crater::measure_rim(spec, m);
  crater::measure_depth(M, without, search, m);

  const auto proj_index = crater::collect_projectile_grains(final_state, spec, m);
  crater::find_fragments(bonds, proj_index, spec, m);
  crater::projectile_distributions(spec, m);
  crater::measure_packing(final_state, before_impact, spec, m);
  return m;
}

}  // namespace odem
