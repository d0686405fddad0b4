// Rolling model `cdt` (constant directional torque), as LIGGGHTS-PUBLIC 3.8
// src/rolling_model_cdt.h, RollingModel<ROLLING_CDT>::surfacesIntersect (Ai, Chen, Rotter & Ooi,
// Powder Technol. 206 (2011) 269, model A). The torque's direction is that of the full relative
// spin omega_rel (twist included), its size comes from the elastic normal force k_n d (not
// |F_n|: the normal dashpot does not count), and its normal (twisting) part is removed last:
//
//   M = -mu_r R* k_n d omega_rel / |omega_rel|,   M_r = M - (M . n) n
//   (on particle i; j receives -M_r; zero while omega_rel = 0)
//
// So a contact that twists as it rolls gets less than mu_r R* k_n d. At a wall omega_rel is
// LIGGGHTS' contact-point spin (kernels/loops/wall_forces.h; its direction is w_i's).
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
    const double w = norm(c.omega_rel);
    if (w == 0.0) return Vec3{0.0, 0.0, 0.0};
    const Vec3 m = (-c.mu_r * c.normal.k_n * c.overlap * c.r_eff / w) * c.omega_rel;
    return m - dot(m, c.n) * c.n;
  }
  static double stiffness(const Params&, ContactStiffness, double, double) { return 0.0; }
};

}  // namespace odem
ODEM_DEVICE_END
