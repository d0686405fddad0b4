// Rolling model `none`: no rolling resistance (M_r = 0). The interface every rolling model has is
// described in kernels/contact/contact_models.h.
#pragma once
#include "kernels/contact/contact_params.h"

ODEM_DEVICE_BEGIN
namespace odem {

struct NoRolling {
  static constexpr bool has_spring = false;  // keeps no rolling history
  struct Params {};
  static Params make_params(const PairInputs&) { return {}; }
  static Vec3 torque(const Params&, const RollingContact&, double, Vec3&) {
    return Vec3{0.0, 0.0, 0.0};
  }
  static double stiffness(const Params&, ContactStiffness, double, double) { return 0.0; }
};

}  // namespace odem
ODEM_DEVICE_END
