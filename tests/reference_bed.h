// The reference bed spec of the generator tests (tests/scene/test_unit_generators.cpp,
// tests/scene/test_unit_generator_case.cpp): 4000 grains of 1 +- 0.2 mm in [0.6, 1.4] mm, a cylinder of
// radius 9.5 mm up to 80 mm.
#pragma once
#include "host/scene/grain_generator.h"

namespace odem {

inline RandomGrainsSpec reference_bed_spec() {
  RandomGrainsSpec s;
  s.count = 4000;
  s.diameter_mean = 1.0e-3;
  s.diameter_std = 0.2e-3;
  s.diameter_min = 0.6e-3;
  s.diameter_max = 1.4e-3;
  s.region = RandomGrainsSpec::Region::cylinder;
  s.radius = 0.0095;
  s.z_min = 0.0;
  s.z_max = 0.08;
  s.seed = 1;
  return s;
}

}  // namespace odem
