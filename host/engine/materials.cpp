#include "host/engine/materials.h"

#include <cmath>

#include "kernels/core/particle_flags.h"

namespace odem {

double sphere_mass(double radius, double density) {
  return 4.0 / 3.0 * M_PI * radius * radius * radius * density;
}

double damping_ratio_from_restitution(double e) {
  const double l = std::log(e);
  return l / std::sqrt(l * l + M_PI * M_PI);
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

std::vector<PairParams> build_pair_table(const SimulationConfig& config) {
  const std::size_t n = config.materials.size();
  constexpr double two_sqrt_five_sixths = 1.8257418583505538;  // 2 sqrt(5/6)
  std::vector<PairParams> table(n * n, PairParams{0, 0, 0, 0, 0, 0, 0});
  for (const MaterialPair& pr : config.pairs) {
    const Material& a = config.materials[pr.a];
    const Material& b = config.materials[pr.b];
    const double e_star = effective_youngs_modulus(a, b), g_star = effective_shear_modulus(a, b);
    const double beta = damping_ratio_from_restitution(pr.restitution);
    const PairParams p{e_star,
                       g_star,
                       beta,
                       -two_sqrt_five_sixths * beta * std::sqrt(2.0 * e_star),
                       -two_sqrt_five_sixths * beta * std::sqrt(8.0 * g_star),
                       pr.friction,
                       pr.rolling_friction};
    table[pr.a * n + pr.b] = p;
    table[pr.b * n + pr.a] = p;
  }
  return table;
}

}  // namespace odem
