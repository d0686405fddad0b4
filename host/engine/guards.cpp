// The run guards and their messages (guards.h).
#include "host/engine/guards.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "kernels/loops/reductions.h"

namespace odem {
namespace {

// Writes "(x, y, z)".
std::ostream& write_vec3(std::ostream& o, Vec3 v) {
  return o << "(" << v.x << ", " << v.y << ", " << v.z << ")";
}

// A guard report of the current step.
GuardReport report(const DeviceState& s, long step, const char* guard, const char* quantity,
                   double value, double limit) {
  GuardReport r;
  r.guard = guard;
  r.step = step;
  r.time = step * s.cfg.dt;
  r.quantity = quantity;
  r.value = value;
  r.limit = limit;
  return r;
}

// The particle at storage index i, for a guard report (a few scalars from the device).
GuardParticle particle_at(DeviceState& s, int i) {
  GuardParticle g;
  s.particles.gid().download(&g.id, 1, i);
  auto value = [&](int field) {
    double v = 0.0;
    s.particles.field(field).download(&v, 1, i);
    return v;
  };
  g.position = {value(kPosX), value(kPosY), value(kPosZ)};
  g.velocity = {value(kVelX), value(kVelY), value(kVelZ)};
  g.radius = value(kRadius);
  return g;
}

[[noreturn]] void stop_for_particle(DeviceState& s, long step, const char* guard, const char* what,
                                    long count, int64_t first, const char* advice) {
  GuardReport r = report(s, step, guard, what, static_cast<double>(count), 0.0);
  r.particles.push_back(particle_at(s, storage_index(s.particles.view(), first)));
  const GuardParticle& g = r.particles.front();
  std::ostringstream m;
  m.precision(6);
  m << "step " << step << " (t = " << r.time << " s): " << what << ": " << count
    << "; first: particle " << first << " at ";
  write_vec3(m, g.position) << " m, velocity ";
  write_vec3(m, g.velocity) << " m/s; domain ";
  write_vec3(m, s.cfg.domain_min) << " .. ";
  write_vec3(m, s.cfg.domain_max) << advice;
  throw GuardError(m.str(), r);
}

// g.c for the domain corner c lowest along g: the datum of the guard's potential energy.
double lowest_corner_potential(const SimulationConfig& cfg) {
  const Vec3 g = cfg.gravity, lo = cfg.domain_min, hi = cfg.domain_max;
  return std::max(g.x * lo.x, g.x * hi.x) + std::max(g.y * lo.y, g.y * hi.y) +
         std::max(g.z * lo.z, g.z * hi.z);
}

}  // namespace

long check_particles(DeviceState& s, long step) {
  const ParticleCheck c = check_particle_states(s.particles.view(), s.domain());
  if (c.non_finite > 0)
    stop_for_particle(s, step, "non_finite", "particles with a non-finite position, velocity or spin",
                      c.non_finite, c.first_non_finite,
                      ". A non-finite state usually means dt is too large for the stiffest "
                      "contact (see the time-step check)");
  if (c.outside > 0 && s.cfg.outside_domain == OutsideDomain::stop)
    stop_for_particle(s, step, "outside_domain", "particles outside the domain", c.outside,
                      c.first_outside,
                      " (simulation.outside_domain = \"delete\" removes such particles instead)");
  return c.outside;
}

void check_overlaps(DeviceState& s, long step) {
  const SimulationConfig& cfg = s.cfg;
  const OverlapReport o = largest_overlap(s.particles.view(), s.neighbors.view(), s.walls.data(),
                                          static_cast<int>(s.walls.size()));
  if (o.ratio <= cfg.max_overlap) return;
  GuardReport r = report(s, step, "overlap", "overlap / smaller radius", o.ratio, cfg.max_overlap);
  r.particles.push_back(particle_at(s, o.where));
  if (o.with >= 0) r.particles.push_back(particle_at(s, o.with));
  else r.wall = cfg.walls[-o.with - 1].name;
  std::ostringstream m;
  m.precision(4);
  m << "step " << step << " (t = " << r.time << " s): particle " << r.particles[0].id
    << (o.with >= 0 ? " and particle " + std::to_string(r.particles[1].id) : " and " + r.wall)
    << " overlap by " << o.ratio << " of the smaller radius (limit simulation.max_overlap = "
    << cfg.max_overlap << "): the time step is too large for this impact speed and stiffness "
    << "(see the time-step check), or particles were placed inside each other";
  throw GuardError(m.str(), r);
}

double total_energy(DeviceState& s) {
  const MechanicalEnergy e = with_contact_law(s.cfg.normal, s.cfg.rolling, s.cfg.history_update, [&](auto law) {
    return particle_and_contact_energy<decltype(law)>(
        s.particles.view(), s.neighbors.view(), s.neighbors.history().view(),
        s.shares.view().touching, s.walls.data(), s.wall_list.view(), s.params.data(),
        s.n_materials, s.cfg.gravity, lowest_corner_potential(s.cfg));
  });
  const double bond_energy =
      s.has_bonds() ? bond_elastic_energy(s.particles.view(), s.bonds.view()) : 0.0;
  return e.kinetic + e.rotational + e.gravitational + e.elastic + bond_energy;
}

void check_energy(DeviceState& s, long step, GuardState& g) {
  const SimulationConfig& cfg = s.cfg;
  const double e = total_energy(s);
  if (!std::isfinite(e)) check_particles(s, step);  // names a non-finite particle if there is one
  if (std::isnan(g.energy_reference)) g.energy_at_start = g.energy_reference = e;
  if (e < g.energy_reference) g.energy_reference = e;
  const double limit =
      g.energy_reference * (1.0 + cfg.max_energy_growth) + 1e-12 * std::fabs(g.energy_at_start);
  if (e <= limit) return;
  const LargestKinetic k = largest_kinetic_energy(s.particles.view());
  GuardReport r = report(s, step, "energy_growth", "total energy (J)", e, limit);
  r.particles.push_back(particle_at(s, k.where));
  const GuardParticle& p = r.particles.front();
  std::ostringstream m;
  m.precision(6);
  m << "step " << step << " (t = " << r.time << " s): the total energy (kinetic, "
    << "gravitational, elastic) is " << e << " J, above its lowest value so far, "
    << g.energy_reference << " J, by more than simulation.max_energy_growth = "
    << cfg.max_energy_growth << " of it; particle " << p.id
    << " has the largest kinetic energy, " << k.energy << " J, velocity ";
  write_vec3(m, p.velocity) << " m/s at ";
  write_vec3(m, p.position) << " m. A scene without energy input cannot gain energy: dt is likely "
                            << "too large for the stiffest contact or bond (see the time-step check)";
  throw GuardError(m.str(), r);
}

}  // namespace odem
