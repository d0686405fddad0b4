// What every contact model shares: the inputs its per-material-pair parameters are built from on
// the host (host/engine/materials.cpp), the shared parameters (Coulomb and rolling friction), and
// the results a normal model hands to the tangential and rolling parts. The models themselves and
// the table type are in kernels/contact/contact_models.h.
#pragma once
#include "kernels/core/vec3.h"

namespace odem {

// Built on the host from the two materials, the [[pair]] and the [contact] section of a case.
struct PairInputs {
  double e_star;                   // effective Young's modulus 1/E* = (1-v1^2)/E1 + (1-v2^2)/E2
  double g_star;                   // effective shear modulus 1/G* = 2(2-v1)(1+v1)/E1 + ...
  double restitution;              // [[pair]] restitution e, (0, 1]
  double friction;                 // [[pair]] friction, Coulomb mu
  double rolling_friction;         // [[pair]] rolling_friction, mu_r
  double characteristic_velocity;  // [contact] characteristic_velocity (m/s; hooke)
  double rolling_viscous_damping;  // [[pair]] rolling_viscous_damping, eta_r (epsd3)
  double rolling_stiffness;        // [contact] rolling_stiffness, k_rs (epsd3)
};

// The parameters every model combination uses: the shared tangential history (Coulomb limit,
// kernels/contact/tangential_history.h) and the rolling models' mu_r.
struct SharedPairParams {
  double friction;          // Coulomb sliding friction coefficient mu
  double rolling_friction;  // rolling friction coefficient mu_r
  static SharedPairParams make_params(const PairInputs& in) {
    return {in.friction, in.rolling_friction};
  }
};

// A normal model's result at one contact: the normal force along n (positive = repulsive) and
// the stiffnesses and damping the tangential and rolling parts use.
struct NormalForce {
  double fn;       // N
  double k_n;      // N/m, normal stiffness (EPSD3 rolling stiffness)
  double k_t;      // N/m, tangential stiffness (tangential spring, EPSD2 rolling stiffness)
  double gamma_t;  // kg/s, tangential damping coefficient
};

// The contact's spring stiffnesses at overlap d (elastic energy).
struct ContactStiffness {
  double k_n, k_t;
};

// What a rolling model sees of a contact. omega_rel = w_i - w_j (at a wall LIGGGHTS' contact-
// point spin c_i w_i / |x_i - wall|, kernels/loops/wall_forces.h);
// mr2_eff = 1 / (1/(m_i r_i^2) + 1/(m_j r_j^2)) (m_i r_i^2 at a wall; 0 if both are fixed).
struct RollingContact {
  Vec3 n;
  Vec3 omega_rel;
  double overlap;  // d (cdt's elastic normal force k_n d)
  double r_eff, mr2_eff;
  NormalForce normal;
  double mu_r;
};

// The time steps a contact's springs advance by: one step's dt for both in every step; in the
// start-up pass (StepPhases::StepPhases, as LIGGGHTS' setup with shearupdate = 0) the tangential
// spring does not advance (tangential_model_history.h adds v_t dt only with update_history) while
// the rolling torque includes one step's increment k_r dt w_r (rolling_model_epsd2.h / epsd3.h
// add it always and only the saving waits for update_history).
struct SpringSteps {
  double tangential, rolling;
  SpringSteps(double dt) : tangential(dt), rolling(dt) {}  // a step: both advance by dt
  SpringSteps(double t, double r) : tangential(t), rolling(r) {}
};

ODEM_DEVICE_BEGIN
// The reduced mass m* = 1 / (1/m_i + 1/m_j) from the inverse masses (0 if both are fixed).
inline double reduced_from_inverses(double inv_m_i, double inv_m_j) {
  return inv_m_i + inv_m_j > 0.0 ? 1.0 / (inv_m_i + inv_m_j) : 0.0;
}

// mr2_eff = 1 / (1/(m_i r_i^2) + 1/(m_j r_j^2)) from the inverse masses (0 if both are fixed).
inline double reduced_rolling_inertia(double inv_m_i, double r_i, double inv_m_j, double r_j) {
  const double inv = inv_m_i / (r_i * r_i) + inv_m_j / (r_j * r_j);
  return inv > 0.0 ? 1.0 / inv : 0.0;
}
ODEM_DEVICE_END

}  // namespace odem
