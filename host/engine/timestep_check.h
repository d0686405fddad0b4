// Time-step limits of the contact model, checked before a run.
//
//   Rayleigh time (Li, Xu & Thornton, Powder Technol. 160 (2005) 219; as in LIGGGHTS):
//     T_R = pi R sqrt(rho / G) / (0.1631 nu + 0.8766),  G = E / (2 (1 + nu)),
//     for the smallest grain of each particle material.
//   Contact duration t_H of the normal model (its contact_time, kernels/contact/contact_models.h;
//     for hertz the elastic impact, Johnson, Contact Mechanics, CUP 1985, ch. 11:
//     t_H = 2.87 (m*^2 / (R* E*^2 v))^(1/5)), for each material pair that can touch
//     (particle-particle and particle-wall, smallest grains), at the largest impact speed v expected: the fastest particle surface (|v| + |w| r) plus the
//     speed gained by falling across the domain, sqrt(2 sum_k |g_k| L_k); twice that between two
//     particles. Without gravity and with everything at rest there are no impacts: t_H = inf.
//   Bond critical time step (Guo et al. 2013, with their damping beta):
//     dt_c = sqrt(M / K) / (1 + 2.93 beta), for every bond and each of its four modes: M = m* with
//     K_n and K_t, M = J* (reduced moment of inertia, J = 2/5 m r^2) with K_tor and K_ben.
//   Recommended: dt <= kRayleighFraction T_R, dt <= kHertzFraction t_H and dt <= dt_c.
#pragma once
#include <string>
#include <vector>

#include "host/engine/config.h"

namespace odem {

constexpr double kRayleighFraction = 0.2;
constexpr double kHertzFraction = 1.0 / 20.0;

struct TimeStepLimits {
  double rayleigh_time;       // s, smallest over particle materials (inf without particles)
  double hertz_time;          // s, smallest contact time of the normal model over touching
                              // pairs (inf without impacts); the name is summary.json's key
  double bond_time;           // s, the smallest bond critical time step (inf without bonds)
  double dt_max_recommended;  // s, min(kRayleighFraction T_R, kHertzFraction t_H, dt_c)
  std::string limiting;       // which bound sets dt_max_recommended, for messages
};

TimeStepLimits compute_time_step_limits(const SimulationConfig& config);

// Warning lines, empty when dt is within the limits; with config.strict the caller turns them
// into errors.
std::vector<std::string> check_time_step(const SimulationConfig& config);

}  // namespace odem
