// Normal model `hooke`: linear spring-dashpot, as LIGGGHTS' `model hooke` with its defaults
// (LIGGGHTS-PUBLIC 3.8, src/normal_model_hooke.h, NormalModel<HOOKE>::surfacesIntersect:
// tangential_damping on, limitForce off, viscous off, ktToKnUser off), with the shared tangential
// history (kernels/contact/tangential_history.h). Per contact, with V the characteristic velocity
// ([contact] characteristic_velocity):
//
//   k_n = 16/15 sqrt(R*) E* (15 m* V^2 / (16 sqrt(R*) E*))^(1/5),   k_t = k_n
//   gamma_n = sqrt(4 m* k_n ln^2 e / (ln^2 e + pi^2))   (= sqrt(4 m* k_n / (1 + (pi / ln e)^2))),
//   gamma_t = gamma_n
//   F_n = k_n d - gamma_n v_n   (no clipping: F_n may pull at the end of a damped contact)
//   stored energy 1/2 k_n d^2
//   contact time of the damped linear oscillator m* d'' + gamma_n d' + k_n d = 0:
//     t_c = pi / omega,  omega = sqrt(k_n / m* - (gamma_n / (2 m*))^2),
//     independent of the impact speed (inf for v <= 0, no impacts, as for hertz); the
//     restitution v_out / v_in = exp(-gamma_n t_c / (2 m*)) is then exactly e.
//
// The interface every normal model has is described in kernels/contact/contact_models.h.
#pragma once
#include <limits>

#include "kernels/contact/contact_params.h"

ODEM_DEVICE_BEGIN
namespace odem {

struct HookeNormal {
  static constexpr const char* contact_time_name = "Hooke contact time";

  struct Params {
    double y_eff;                    // effective Young's modulus E* (LIGGGHTS Yeff)
    double characteristic_velocity;  // V (m/s; LIGGGHTS charVel)
    double log_restitution_sq;       // ln^2 e (LIGGGHTS coeffRestLog^2)
  };

  static Params make_params(const PairInputs& in) {
    const double l = std::log(in.restitution);
    return {in.e_star, in.characteristic_velocity, l * l};
  }

  // k_n as LIGGGHTS computes it (0 for a pair without parameters or two fixed grains).
  static ContactStiffness stiffness(const Params& p, double overlap, double r_eff, double m_eff) {
    (void)overlap;
    const double sqrtval = std::sqrt(r_eff);
    const double v = p.characteristic_velocity;
    const double k_n =
        p.y_eff > 0.0 ? 16. / 15. * sqrtval * p.y_eff *
                            std::pow(15. * m_eff * v * v / (16. * sqrtval * p.y_eff), 0.2)
                      : 0.0;
    return {k_n, k_n};
  }

  static double damping(const Params& p, double k_n, double m_eff) {
    const double l2 = p.log_restitution_sq;
    return std::sqrt(4. * m_eff * k_n * l2 / (l2 + M_PI * M_PI));
  }

  // v_n: normal part of the contact-point velocity of i relative to j (negative approaching).
  static NormalForce force(const Params& p, double overlap, double v_n, double r_eff,
                           double m_eff) {
    const ContactStiffness k = stiffness(p, overlap, r_eff, m_eff);
    const double gamma_n = damping(p, k.k_n, m_eff);
    return {k.k_n * overlap - gamma_n * v_n, k.k_n, k.k_t, gamma_n};
  }

  static double normal_energy(ContactStiffness k, double overlap) {
    return 0.5 * k.k_n * overlap * overlap;
  }

  static double contact_time(const Params& p, double m_eff, double r_eff, double speed) {
    if (speed <= 0.0) return std::numeric_limits<double>::infinity();
    const double k_n = stiffness(p, 0.0, r_eff, m_eff).k_n;
    const double decay = damping(p, k_n, m_eff) / (2.0 * m_eff);
    return M_PI / std::sqrt(k_n / m_eff - decay * decay);
  }
};

}  // namespace odem
ODEM_DEVICE_END
