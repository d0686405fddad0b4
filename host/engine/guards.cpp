// The run guards and their messages (guards.h).
#include "host/engine/guards.h"

#include <algorithm>
#include <climits>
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
GuardParticle particle_at(DeviceState& s, int i);

int64_t gid_at(DeviceState& s, int i) {
  int64_t g = 0;
  s.particles.gid().download(&g, 1, i);
  return g;
}

// The particle of global id `gid` from the rank that owns it (every rank gets it).
GuardParticle particle_with_gid(DeviceState& s, int64_t gid) {
  const int i = storage_index(s.particles.view(), gid);
  int32_t flags = kFlagGhost;
  if (i >= 0) s.particles.flags().download(&flags, 1, i);
  const bool mine = i >= 0 && !(flags & kFlagGhost);
  if (!s.ranks.active()) return particle_at(s, i);
  GuardParticle g = mine ? particle_at(s, i) : GuardParticle{};
  double v[8] = {static_cast<double>(g.id), g.position.x, g.position.y, g.position.z,
                 g.velocity.x, g.velocity.y, g.velocity.z, g.radius};
  s.ranks.sum(v, 8);
  return {static_cast<int64_t>(v[0]), {v[1], v[2], v[3]}, {v[4], v[5], v[6]}, v[7]};
}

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
  r.particles.push_back(particle_with_gid(s, first));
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
  ParticleCheck c = check_particle_states(s.particles.view(), s.domain());
  c.non_finite = s.ranks.sum(c.non_finite);  // over the ranks: every rank stops alike
  c.outside = s.ranks.sum(c.outside);
  c.first_non_finite = s.ranks.min(c.first_non_finite);
  c.first_outside = s.ranks.min(c.first_outside);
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
  OverlapReport o = largest_overlap(s.particles.view(), s.neighbors.view(), s.walls.data(),
                                    static_cast<int>(s.walls.size()));
  const double largest = s.ranks.max(o.ratio);  // over the ranks: every rank stops alike
  if (largest <= cfg.max_overlap) return;
  // The pair named: of the ranks' largest, the one of the lowest global ids, as
  // (particle gid) * 2^32 + (partner gid or -(wall + 1)) + 2^31.
  int64_t code = INT64_MAX;
  if (o.ratio == largest && o.where >= 0)
    code = gid_at(s, o.where) * (int64_t(1) << 32) + (o.with >= 0 ? gid_at(s, o.with) : o.with) +
           (int64_t(1) << 31);
  code = s.ranks.min(code);
  const int64_t with = (code & ((int64_t(1) << 32) - 1)) - (int64_t(1) << 31);
  o.ratio = largest;
  GuardReport r = report(s, step, "overlap", "overlap / smaller radius", o.ratio, cfg.max_overlap);
  r.particles.push_back(particle_with_gid(s, code >> 32));
  if (with >= 0) r.particles.push_back(particle_with_gid(s, with));
  else r.wall = cfg.walls[-with - 1].name;
  std::ostringstream m;
  m.precision(4);
  m << "step " << step << " (t = " << r.time << " s): particle " << r.particles[0].id
    << (o.with >= 0 ? " and particle " + std::to_string(r.particles[1].id) : " and " + r.wall)
    << " overlap by " << o.ratio << " of the smaller radius (limit simulation.max_overlap = "
    << cfg.max_overlap << "): the time step is too large for this impact speed and stiffness "
    << "(see the time-step check), or particles were placed inside each other";
  throw GuardError(m.str(), r);
}

// Kinetic, rotational, gravitational (above the lowest corner), contact and bond energy: the
// exact sum of their terms (kernels/loops/reductions.h), rounded once.
double total_energy(DeviceState& s) {
  const ParticleView p = s.particles.view();
  const std::size_t n = p.n;
  const long contacts = s.neighbors.contacts();
  TermSums& t = s.energy_terms;
  t.layout({n, n, n, static_cast<std::size_t>(contacts),
            static_cast<std::size_t>(s.wall_list.entries()),
            static_cast<std::size_t>(s.bonds.size())});
  kinetic_energy_terms(p, t.block(0), t.block(1));
  gravitational_energy_terms(p, s.cfg.gravity, lowest_corner_potential(s.cfg), t.block(2));
  with_contact_law(s.cfg.normal, s.cfg.rolling, s.cfg.history_update, [&](auto law) {
    contact_energy_terms<decltype(law)>(p, s.neighbors.view(), s.neighbors.history().view(),
                                        s.shares.view().touching, contacts, s.walls.data(),
                                        s.wall_list.view(), s.params.data(), s.n_materials,
                                        t.block(3), t.block(4));
  });
  if (s.has_bonds()) bond_elastic_energy_terms(p, s.bonds.view(), t.block(5));
  return exact_total(t.sum(s.ranks));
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
  LargestKinetic k = largest_kinetic_energy(s.particles.view());
  const double largest = s.ranks.max(k.energy);  // the particle named: the lowest gid among them
  const int64_t gid = s.ranks.min(k.energy == largest && k.where >= 0 ? gid_at(s, k.where) : INT64_MAX);
  k.energy = largest;
  GuardReport r = report(s, step, "energy_growth", "total energy (J)", e, limit);
  r.particles.push_back(particle_with_gid(s, gid));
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
