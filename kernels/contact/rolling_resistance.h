// Rolling resistance models (LIGGGHTS-PUBLIC 3.8 rolling_model_cdt.h / rolling_model_epsd2.h;
// Ai, Chen, Rotter & Ooi, Powder Technol. 206 (2011) 269). omega_r is the rolling part of the
// relative angular velocity, w_i - w_j with its component along n removed (twisting is not rolling).
//
//   cdt   (constant directional torque):  M_r = -mu_r R* |F_n| omega_r / |omega_r|
//   epsd2 (elastic-plastic spring):       M_r += -k_r omega_r dt,  k_r = k_t R*^2,
//                                         |M_r| <= mu_r R* |F_n|   (no viscous part)
//
// The returned torque acts on particle i; particle j receives its negative.
#pragma once
#include "kernels/contact/contact_params.h"
#include "kernels/contact/hertz_mindlin.h"
#include "kernels/core/vec3.h"

ODEM_DEVICE_BEGIN
namespace odem {

template <RollingModel Model>
inline Vec3 rolling_resistance_torque(Vec3 n, Vec3 omega_rel, double r_eff, double fn,
                                      double k_t, double mu_r, double dt, Vec3& spring) {
  if constexpr (Model == RollingModel::none) {
    (void)n, (void)omega_rel, (void)r_eff, (void)fn, (void)k_t, (void)mu_r, (void)dt, (void)spring;
    return Vec3{0.0, 0.0, 0.0};
  } else {
    const Vec3 omega_r = omega_rel - dot(omega_rel, n) * n;
    const double m_max = mu_r * r_eff * std::fabs(fn);
    if constexpr (Model == RollingModel::cdt) {
      (void)k_t, (void)dt, (void)spring;
      const double w = norm(omega_r);
      if (w == 0.0) return Vec3{0.0, 0.0, 0.0};
      return (-m_max / w) * omega_r;
    } else {
      const double k_r = k_t * r_eff * r_eff;
      spring = rotate_into_plane(spring, n) - (k_r * dt) * omega_r;
      const double m = norm(spring);
      if (m > m_max) spring = (m_max / m) * spring;
      return spring;
    }
  }
}

}  // namespace odem
ODEM_DEVICE_END
