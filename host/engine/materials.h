// Material-pair parameters for the contact kernels (kernels/contact/contact_models.h).
#pragma once
#include <vector>

#include "host/engine/config.h"

namespace odem {

// Mass of a solid sphere, 4/3 pi r^3 rho.
double sphere_mass(double radius, double density);

// Effective moduli of two materials (Johnson 1985; Di Renzo & Di Maio 2004):
//   1/E* = (1-v1^2)/E1 + (1-v2^2)/E2,  1/G* = 2(2-v1)(1+v1)/E1 + 2(2-v2)(1+v2)/E2
double effective_youngs_modulus(const Material& a, const Material& b);
double effective_shear_modulus(const Material& a, const Material& b);

// 1/m and 1/I of particle i of a case, a solid sphere (I = 2/5 m r^2); zero for fixed particles.
struct InverseMass {
  double mass, inertia;
};
InverseMass particle_inverse_mass(const SimulationConfig& config, std::size_t i);

// The reduced mass (or moment of inertia) 1 / (1/a + 1/b) from the inverses; 0 if both are fixed.
inline double reduced_mass(double inverse_a, double inverse_b) {
  return inverse_a + inverse_b > 0.0 ? 1.0 / (inverse_a + inverse_b) : 0.0;
}

// What the contact models build their parameters of materials a and b from: the moduli of the
// two materials, the pair's coefficients (pair; a default MaterialPair where the case has none)
// and the [contact] section.
PairInputs pair_inputs(const SimulationConfig& config, const Material& a, const Material& b,
                       const MaterialPair& pair);

// n_materials^2 table, entry a * n + b (PairParams::make of pair_inputs); pairs absent from the
// case are left zero.
std::vector<PairParams> build_pair_table(const SimulationConfig& config);

}  // namespace odem
