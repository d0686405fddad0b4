// Rolling model `epsd2` (elastic-plastic spring), as LIGGGHTS-PUBLIC 3.8
// src/rolling_model_epsd2.h, RollingModel<ROLLING_EPSD2>::calcRollTorque (Ai, Chen, Rotter & Ooi,
// Powder Technol. 206 (2011) 269, model C without its viscous part). omega_r is the rolling part
// of the relative angular velocity, omega_rel with its component along n removed (twisting is
// not rolling):
//
//   M_r += -k_r omega_r dt,  k_r = k_t R*^2,  |M_r| <= mu_r R* |F_n| (scaled down to it)
//   (on particle i; j receives -M_r); stored energy |M_r|^2 / (2 k_r).
// The spring M_r comes as the history update left it (contact_law: kept as it is by default, as
// LIGGGHTS' calcRollTorque, or turned into the tangent plane; tangential_history.h).
// At a wall omega_rel is LIGGGHTS' contact-point spin (kernels/loops/wall_forces.h).
//
// The interface every rolling model has is described in kernels/contact/contact_models.h.
#pragma once
#include "kernels/contact/contact_params.h"

ODEM_DEVICE_BEGIN
namespace odem {

struct Epsd2Rolling {
  static constexpr bool has_spring = true;  // M_r is kept per contact
  struct Params {};
  static Params make_params(const PairInputs&) { return {}; }

  static double stiffness(const Params&, ContactStiffness k, double r_eff, double mu_r) {
    (void)mu_r;
    return k.k_t * r_eff * r_eff;
  }

  static Vec3 torque(const Params& p, const RollingContact& c, double dt, Vec3& spring) {
    const Vec3 omega_r = c.omega_rel - dot(c.omega_rel, c.n) * c.n;
    const double m_max = c.mu_r * c.r_eff * std::fabs(c.normal.fn);
    const double k_r = stiffness(p, {c.normal.k_n, c.normal.k_t}, c.r_eff, c.mu_r);
    spring = spring - (k_r * dt) * omega_r;
    const double m = norm(spring);
    if (m > m_max) spring = (m_max / m) * spring;
    return spring;
  }
};

}  // namespace odem
ODEM_DEVICE_END
