// Per-material-pair contact parameters, precomputed on the host (host/engine/materials.cpp) and read by
// the contact kernels as a small table indexed by material_a * n_materials + material_b.
#pragma once

namespace odem {

struct PairParams {
  double e_star;            // effective Young's modulus  1/E* = (1-v1^2)/E1 + (1-v2^2)/E2
  double g_star;            // effective shear modulus    1/G* = 2(2-v1)(1+v1)/E1 + 2(2-v2)(1+v2)/E2
  double beta;              // damping ratio from restitution: ln e / sqrt(ln^2 e + pi^2)  (<= 0)
  // Damping prefactors, so gamma = prefactor sqrt(m* sqrt(R* d)) needs one square root:
  double damping_normal;     // -2 sqrt(5/6) beta sqrt(2 E*)
  double damping_tangential; // -2 sqrt(5/6) beta sqrt(8 G*)
  double friction;          // Coulomb sliding friction coefficient mu
  double rolling_friction;  // rolling friction coefficient mu_r
};

enum class RollingModel { none = 0, cdt = 1, epsd2 = 2 };

}  // namespace odem
