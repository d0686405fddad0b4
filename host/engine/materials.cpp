#include "host/engine/materials.h"

#include <cmath>

#include "kernels/core/particle_flags.h"

namespace odem {

double sphere_mass(double radius, double density) {
  return 4.0 / 3.0 * M_PI * radius * radius * radius * density;
}

double effective_youngs_modulus(const Material& a, const Material& b) {
  return 1.0 / ((1.0 - a.poisson_ratio * a.poisson_ratio) / a.youngs_modulus +
                (1.0 - b.poisson_ratio * b.poisson_ratio) / b.youngs_modulus);
}

double effective_shear_modulus(const Material& a, const Material& b) {
  return 1.0 / (2.0 * (2.0 - a.poisson_ratio) * (1.0 + a.poisson_ratio) / a.youngs_modulus +
                2.0 * (2.0 - b.poisson_ratio) * (1.0 + b.poisson_ratio) / b.youngs_modulus);
}

InverseMass particle_inverse_mass(const SimulationConfig& c, std::size_t i) {
  const ParticleSpec& s = c.particles;
  if (s.flags[i] & kFlagFixed) return {0.0, 0.0};
  const double m = sphere_mass(s.radius[i], c.materials[s.material[i]].density);
  return {1.0 / m, 1.0 / (0.4 * m * s.radius[i] * s.radius[i])};
}

PairInputs pair_inputs(const SimulationConfig& config, const Material& a, const Material& b,
                       const MaterialPair& pair) {
  PairInputs in{};
  in.e_star = effective_youngs_modulus(a, b);
  in.g_star = effective_shear_modulus(a, b);
  in.restitution = pair.restitution;
  in.friction = pair.friction;
  in.rolling_friction = pair.rolling_friction;
  in.characteristic_velocity = config.characteristic_velocity;
  in.rolling_viscous_damping = pair.rolling_viscous_damping;
  in.rolling_stiffness = config.rolling_stiffness;
  return in;
}

std::vector<PairParams> build_pair_table(const SimulationConfig& config) {
  const std::size_t n = config.materials.size();
  std::vector<PairParams> table(n * n, PairParams{});
  for (const MaterialPair& pr : config.pairs) {
    const PairParams p = PairParams::make(
        pair_inputs(config, config.materials[pr.a], config.materials[pr.b], pr));
    table[pr.a * n + pr.b] = p;
    table[pr.b * n + pr.a] = p;
  }
  return table;
}

}  // namespace odem
