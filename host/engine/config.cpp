#include "host/engine/config.h"

#include <cmath>

namespace odem {

long SimulationConfig::total_steps() const {
  if (steps > 0) return steps;
  if (dt <= 0.0 || end_time <= 0.0) return 0;
  // end_time / dt is rarely an exact integer in floating point (1e-3 / 1e-7 = 9999.999...):
  // take the nearest integer when within rounding error, else round up to cover end_time.
  const double n = end_time / dt;
  const double nearest = std::round(n);
  if (std::fabs(n - nearest) <= 1e-9 * nearest) return static_cast<long>(nearest);
  return static_cast<long>(std::ceil(n));
}

int SimulationConfig::material_index(const std::string& name) const {
  for (std::size_t i = 0; i < materials.size(); ++i)
    if (materials[i].name == name) return static_cast<int>(i);
  return -1;
}

}  // namespace odem
