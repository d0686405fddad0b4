// Rolling model `cdt` (constant directional torque), as LIGGGHTS-PUBLIC 3.8
// src/rolling_model_cdt.h (Ai, Chen, Rotter & Ooi, Powder Technol. 206 (2011) 269, model A).
// omega_r is the rolling part of the relative angular velocity, omega_rel with its component
// along n removed (twisting is not rolling):
//
//   M_r = -mu_r R* |F_n| omega_r / |omega_r|   (on particle i; j receives -M_r)
//
// The interface every rolling model has is described in kernels/contact/contact_models.h.
#pragma once
#include "kernels/contact/contact_params.h"

ODEM_DEVICE_BEGIN
namespace odem {

struct CdtRolling {
  static constexpr bool has_spring = false;  // keeps no rolling history
  struct Params {};
  static Params make_params(const PairInputs&) { return {}; }
  static Vec3 torque(const Params&, const RollingContact& c, double dt, Vec3& spring) {
    (void)dt, (void)spring;
    const Vec3 omega_r = c.omega_rel - dot(c.omega_rel, c.n) * c.n;
    const double m_max = c.mu_r * c.r_eff * std::fabs(c.normal.fn);
    const double w = norm(omega_r);
    if (w == 0.0) return Vec3{0.0, 0.0, 0.0};
    return (-m_max / w) * omega_r;
  }
  static double stiffness(const Params&, ContactStiffness, double, double) { return 0.0; }
};

}  // namespace odem
ODEM_DEVICE_END
