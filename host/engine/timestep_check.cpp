#include "host/engine/timestep_check.h"

#include <cmath>
#include <cstdio>
#include <limits>

#include "host/engine/materials.h"

namespace odem {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string format(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3g", x);
  return buffer;
}

double rayleigh_time(const Material& m, double radius) {
  const double shear_modulus = m.youngs_modulus / (2.0 * (1.0 + m.poisson_ratio));
  return M_PI * radius * std::sqrt(m.density / shear_modulus) / (0.1631 * m.poisson_ratio + 0.8766);
}

// The contact time of the case's normal model (kernels/contact/contact_models.h) between
// materials a and b, with the pair's coefficients where the case gives them.
double contact_time(const SimulationConfig& c, std::size_t a, std::size_t b, double m_eff,
                    double r_eff, double speed) {
  MaterialPair pair;
  for (const MaterialPair& q : c.pairs)
    if ((q.a == int(a) && q.b == int(b)) || (q.a == int(b) && q.b == int(a))) pair = q;
  const PairParams p = PairParams::make(pair_inputs(c, c.materials[a], c.materials[b], pair));
  return with_normal_model(c.normal, [&](auto model) {
    return decltype(model)::contact_time(p, m_eff, r_eff, speed);
  });
}

std::string contact_time_name(const SimulationConfig& c) {
  return with_normal_model(c.normal, [](auto model) {
    return std::string(decltype(model)::contact_time_name);
  });
}

// The largest speed at which a particle can hit something: its surface speed now plus what it
// gains falling across the domain.
double largest_particle_speed(const SimulationConfig& c) {
  double surface = 0.0;
  for (std::size_t i = 0; i < c.particles.size(); ++i)
    surface = std::max(surface, norm(c.particles.velocity[i]) +
                                    norm(c.particles.angular_velocity[i]) * c.particles.radius[i]);
  const Vec3 extent = c.domain_max - c.domain_min;
  const double fall = std::fabs(c.gravity.x) * extent.x + std::fabs(c.gravity.y) * extent.y +
                      std::fabs(c.gravity.z) * extent.z;
  return surface + std::sqrt(2.0 * fall);
}

// The smallest critical time step over the bonds' modes (Guo et al. 2013), and which it is.
double bond_critical_time(const SimulationConfig& c, std::string& which) {
  const BondModelSpec& b = c.bond_model;
  const double g = b.youngs_modulus / (2.0 * (1.0 + b.poisson_ratio));
  double smallest = kInf;
  for (std::size_t k = 0; k < c.bonds.size(); ++k) {
    const int64_t i = c.bonds[k].a, j = c.bonds[k].b;
    const double ri = c.particles.radius[i], rj = c.particles.radius[j];
    const InverseMass inv_i = particle_inverse_mass(c, i), inv_j = particle_inverse_mass(c, j);
    if (inv_i.mass + inv_j.mass == 0.0) continue;  // two fixed grains: nothing moves
    const double m_eff = reduced_mass(inv_i.mass, inv_j.mass);
    const double j_eff = reduced_mass(inv_i.inertia, inv_j.inertia);
    const double l0 = norm(c.particles.position[i] - c.particles.position[j]);
    const double rb = b.radius_ratio * std::min(ri, rj);
    const double area = M_PI * rb * rb, polar = 0.5 * M_PI * rb * rb * rb * rb;
    const struct { const char* mode; double inertia, stiffness; } modes[] = {
        {"stretching", m_eff, b.youngs_modulus * area / l0},
        {"shear", m_eff, g * area / l0},
        {"twisting", j_eff, g * polar / l0},
        {"bending", j_eff, b.youngs_modulus * 0.5 * polar / l0}};
    for (const auto& m : modes) {
      const double t = std::sqrt(m.inertia / m.stiffness) / (1.0 + 2.93 * b.damping);
      if (t < smallest) {
        smallest = t;
        which = std::string("bond critical time step (Guo et al. 2013) of the ") + m.mode +
                " mode of bond " + std::to_string(k) + ", " + format(t) + " s";
      }
    }
  }
  return smallest;
}

}  // namespace

TimeStepLimits compute_time_step_limits(const SimulationConfig& c) {
  // Smallest radius of each particle material (0: material not used by particles).
  std::vector<double> smallest(c.materials.size(), 0.0);
  for (std::size_t i = 0; i < c.particles.size(); ++i) {
    double& r = smallest[c.particles.material[i]];
    if (r == 0.0 || c.particles.radius[i] < r) r = c.particles.radius[i];
  }

  TimeStepLimits limits{kInf, kInf, kInf, kInf, "none (no particles)"};
  std::string rayleigh_from, hertz_from;
  const double v = largest_particle_speed(c);
  for (std::size_t a = 0; a < c.materials.size(); ++a) {
    if (smallest[a] == 0.0) continue;
    const Material& ma = c.materials[a];
    const double t_r = rayleigh_time(ma, smallest[a]);
    if (t_r < limits.rayleigh_time) {
      limits.rayleigh_time = t_r;
      rayleigh_from = "Rayleigh time " + format(t_r) + " s of '" + ma.name + "' at radius " +
                      format(smallest[a]) + " m";
    }
    const double mass_a = sphere_mass(smallest[a], ma.density);
    for (std::size_t b = a; b < c.materials.size(); ++b) {
      if (smallest[b] == 0.0) continue;
      const Material& mb = c.materials[b];
      const double mass_b = sphere_mass(smallest[b], mb.density);
      const double t_h = contact_time(c, a, b, mass_a * mass_b / (mass_a + mass_b),
                                      smallest[a] * smallest[b] / (smallest[a] + smallest[b]),
                                      2.0 * v);
      if (t_h < limits.hertz_time) {
        limits.hertz_time = t_h;
        hertz_from = contact_time_name(c) + " " + format(t_h) + " s of '" + ma.name + "' on '" +
                     mb.name + "' particles at " + format(2.0 * v) + " m/s";
      }
    }
    for (const WallSpec& w : c.walls) {
      const Material& mw = c.materials[w.wall.material];
      const double t_h = contact_time(c, a, w.wall.material, mass_a, smallest[a], v);
      if (t_h < limits.hertz_time) {
        limits.hertz_time = t_h;
        hertz_from = contact_time_name(c) + " " + format(t_h) + " s of '" + ma.name + "' on " + w.name +
                     " of '" + mw.name + "' at " + format(v) + " m/s";
      }
    }
  }

  std::string bond_from;
  limits.bond_time = bond_critical_time(c, bond_from);
  const double by_rayleigh = kRayleighFraction * limits.rayleigh_time;
  const double by_hertz = kHertzFraction * limits.hertz_time;
  const double by_bond = limits.bond_time;
  if (by_rayleigh <= by_hertz && by_rayleigh <= by_bond && by_rayleigh < kInf) {
    limits.dt_max_recommended = by_rayleigh;
    limits.limiting = format(kRayleighFraction) + " x " + rayleigh_from;
  } else if (by_hertz <= by_bond && by_hertz < kInf) {
    limits.dt_max_recommended = by_hertz;
    limits.limiting = "1/" + format(1.0 / kHertzFraction) + " of the " + hertz_from;
  } else if (by_bond < kInf) {
    limits.dt_max_recommended = by_bond;
    limits.limiting = bond_from;
  }
  return limits;
}

std::vector<std::string> check_time_step(const SimulationConfig& c) {
  const TimeStepLimits limits = compute_time_step_limits(c);
  if (c.dt <= limits.dt_max_recommended) return {};
  return {"simulation.dt = " + format(c.dt) + " s is above the recommended maximum " +
          format(limits.dt_max_recommended) + " s (" + limits.limiting + ")"};
}

}  // namespace odem
