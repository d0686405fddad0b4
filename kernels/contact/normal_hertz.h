// Normal model `hertz`: Hertz elastic contact with viscous damping, as LIGGGHTS' `model hertz`
// (LIGGGHTS-PUBLIC 3.8, src/normal_model_hertz.h, NormalModel<HERTZ>::surfacesIntersect; Tsuji
// et al., Powder Technol. 71 (1992) 239; Di Renzo & Di Maio, Chem. Eng. Sci. 59 (2004) 525):
//
//   S_n = 2 E* sqrt(R* d),  k_n = 4/3 E* sqrt(R* d)     (F_n,el = k_n d = 4/3 E* sqrt(R*) d^1.5)
//   S_t = 8 G* sqrt(R* d),  k_t = S_t
//   beta = ln e / sqrt(ln^2 e + pi^2)
//   gamma_n = -2 sqrt(5/6) beta sqrt(S_n m*),  gamma_t = -2 sqrt(5/6) beta sqrt(S_t m*)
//     (evaluated as prefactor * sqrt(m* sqrt(R* d)), prefactors in Params)
//   F_n = k_n d - gamma_n v_n                              (along n, from j to i)
//   stored energy  int_0^d 4/3 E* sqrt(R*) s^1.5 ds = 2/5 k_n d^2
//   contact time of an elastic impact at speed v (Johnson, Contact Mechanics, CUP 1985, ch. 11):
//     t_H = 2.87 (m*^2 / (R* E*^2 v))^(1/5)   (inf for v <= 0: no impacts)
//
// The interface every normal model has is described in kernels/contact/contact_models.h.
#pragma once
#include <limits>

#include "kernels/contact/contact_params.h"

ODEM_DEVICE_BEGIN
namespace odem {

// beta = ln e / sqrt(ln^2 e + pi^2) (LIGGGHTS, Tsuji et al. 1992); 0 for e = 1.
inline double damping_ratio_from_restitution(double e) {
  const double l = std::log(e);
  return l / std::sqrt(l * l + M_PI * M_PI);
}

struct HertzNormal {
  static constexpr const char* contact_time_name = "Hertz contact time";

  struct Params {
    double e_star;             // effective Young's modulus E*
    double g_star;             // effective shear modulus G*
    double beta;               // damping ratio from restitution (<= 0)
    double damping_normal;     // -2 sqrt(5/6) beta sqrt(2 E*)
    double damping_tangential; // -2 sqrt(5/6) beta sqrt(8 G*)
  };

  static Params make_params(const PairInputs& in) {
    constexpr double two_sqrt_five_sixths = 1.8257418583505538;  // 2 sqrt(5/6)
    const double beta = damping_ratio_from_restitution(in.restitution);
    return {in.e_star, in.g_star, beta, -two_sqrt_five_sixths * beta * std::sqrt(2.0 * in.e_star),
            -two_sqrt_five_sixths * beta * std::sqrt(8.0 * in.g_star)};
  }

  static ContactStiffness stiffness(const Params& p, double overlap, double r_eff, double m_eff) {
    (void)m_eff;
    const double sqrt_rd = std::sqrt(r_eff * overlap);
    return {(4.0 / 3.0) * p.e_star * sqrt_rd, 8.0 * p.g_star * sqrt_rd};
  }

  // v_n: normal part of the contact-point velocity of i relative to j (negative approaching).
  static NormalForce force(const Params& p, double overlap, double v_n, double r_eff,
                           double m_eff) {
    const ContactStiffness k = stiffness(p, overlap, r_eff, m_eff);
    const double sqrt_m_rd = std::sqrt(m_eff * std::sqrt(r_eff * overlap));
    const double gamma_n = p.damping_normal * sqrt_m_rd;
    const double gamma_t = p.damping_tangential * sqrt_m_rd;
    return {k.k_n * overlap - gamma_n * v_n, k.k_n, k.k_t, gamma_t};
  }

  static double normal_energy(ContactStiffness k, double overlap) {
    return 0.4 * k.k_n * overlap * overlap;
  }

  static double contact_time(const Params& p, double m_eff, double r_eff, double speed) {
    if (speed <= 0.0) return std::numeric_limits<double>::infinity();
    return 2.87 * std::pow(m_eff * m_eff / (r_eff * p.e_star * p.e_star * speed), 0.2);
  }
};

}  // namespace odem
ODEM_DEVICE_END
