// Rolling model `epsd3` (elastic-plastic spring-dashpot), as LIGGGHTS-PUBLIC 3.8
// src/rolling_model_epsd3.h, RollingModel<ROLLING_EPSD3>::calcRollTorque (torsionTorque off, its
// default; Ai, Chen, Rotter & Ooi, Powder Technol. 206 (2011) 269, model C). omega_r is the
// rolling part of the relative angular velocity, omega_rel with its component along n removed
// (twisting is not rolling):
//
//   k_r = k_rs k_n mu_r^2 R*^2        (k_rs: [contact] rolling_stiffness, LIGGGHTS
//                                       rollingStiffness; k_n of the normal model)
//   M_r,k += -k_r omega_r dt          (M_r,k as the history update left it: kept as it is by
//                                       default, as LIGGGHTS; kernels/contact/tangential_history.h)
//   if |M_r,k| > M_m = mu_r R* |F_n|:  M_r,k scaled to |M_r,k| = M_m, M_r = M_r,k (no dashpot at
//                                       full mobilisation)
//   else:                              M_r = M_r,k - C_r omega_r,  C_r = 2 eta_r sqrt(I_r k_r),
//                                       I_r = 1.4 m* r^2 reduced: 1/I_r = 1/(1.4 m_i r_i^2) +
//                                       1/(1.4 m_j r_j^2) (1.4 m_i r_i^2 at a wall), eta_r:
//                                       [[pair]] rolling_viscous_damping (LIGGGHTS
//                                       coefficientRollingViscousDamping)
//   stored energy |M_r,k|^2 / (2 k_r)  (on particle i; j receives -M_r)
//
// The interface every rolling model has is described in kernels/contact/contact_models.h.
#pragma once
#include "kernels/contact/contact_params.h"

ODEM_DEVICE_BEGIN
namespace odem {

struct Epsd3Rolling {
  static constexpr bool has_spring = true;  // M_r,k is kept per contact
  struct Params {
    double rolling_viscous_damping;  // eta_r
    double rolling_stiffness;        // k_rs
  };
  static Params make_params(const PairInputs& in) {
    return {in.rolling_viscous_damping, in.rolling_stiffness};
  }

  static double stiffness(const Params& p, ContactStiffness k, double r_eff, double mu_r) {
    return p.rolling_stiffness * k.k_n * mu_r * mu_r * r_eff * r_eff;
  }

  static Vec3 torque(const Params& p, const RollingContact& c, double dt, Vec3& spring) {
    const Vec3 omega_r = c.omega_rel - dot(c.omega_rel, c.n) * c.n;
    const double k_r = stiffness(p, {c.normal.k_n, c.normal.k_t}, c.r_eff, c.mu_r);
    spring = spring - (dt * k_r) * omega_r;
    const double m = norm(spring);
    const double m_max = std::fabs(c.normal.fn) * c.r_eff * c.mu_r;
    const bool full = m > m_max;
    spring = full ? (m_max / m) * spring : spring;
    const double c_r = p.rolling_viscous_damping * 2.0 * std::sqrt(1.4 * c.mr2_eff * k_r);
    return full ? spring : spring - c_r * omega_r;
  }
};

}  // namespace odem
ODEM_DEVICE_END
