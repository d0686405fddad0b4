// Engine: the device-resident state of one run and the phases of a step. Simulation
// (simulation.h) drives it step by step and adds checkpoints and downloads; the kernel
// micro-benchmarks (perf/micro_benchmarks.cpp) call its phases one at a time.
//
// A rebuild is sort_and_reorder() then build_lists(); the forces of a step are pair_forces(),
// bond_forces() (with bonds) and assemble() (partner and bond shares, walls, gravity, kick), each
// templated on the features the scene uses (compute_forces() picks the specialisation).
#pragma once
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <sstream>
#include <type_traits>

#include "kernels/loops/bonds.h"
#include "kernels/neighbor/cell_sort.h"
#include "kernels/loops/force_assembly.h"
#include "kernels/loops/integrator.h"
#include "kernels/neighbor/neighbor_list.h"
#include "kernels/loops/pair_forces.h"
#include "kernels/loops/reductions.h"
#include "kernels/loops/tracked_particles.h"
#include "kernels/loops/wall_forces.h"
#include "host/common/errors.h"
#include "host/engine/materials.h"
#include "host/engine/simulation.h"
#include "host/common/checkpoint_file.h"
#include "host/engine/start_state.h"

namespace odem {

namespace engine_detail {

constexpr int kMaxCells = 1 << 28;

// Partner shares of the pair forces and the contact flags, one entry per contact of the neighbour
// list (kernels/neighbor/neighbor_list.h, kernels/loops/pair_forces.h).
class PartnerShares {
 public:
  // After a rebuild every near slot counts as possibly touching: the pair kernel then clears
  // the slots not in contact (their history, already zero, and their shares) on its first pass.
  // The pool's contacts start cleared.
  void resize(long near, long contacts) {
    for (auto& a : f_) a.resize(contacts);
    touching_.resize(contacts);
    uint8_t* t = touching_.data();
    ODEM_FOR(t)
    for (long c = 0; c < contacts; ++c) t[c] = c < near;
    const PartnerShareView v = view();
    ODEM_FOR(v)
    for (long c = near; c < contacts; ++c) v.fx[c] = v.fy[c] = v.fz[c] = v.tx[c] = v.ty[c] = v.tz[c] = 0.0;
  }
  PartnerShareView view() {
    return {f_[0].data(), f_[1].data(), f_[2].data(), f_[3].data(),
            f_[4].data(), f_[5].data(), touching_.data()};
  }
  const uint8_t* touching() const { return touching_.data(); }
  DeviceArray<uint8_t>& touching_array() { return touching_; }
  // The six force and torque arrays: free between a force pass and the next rebuild, the
  // neighbour list builds the carried-over history in them (NeighborList::build).
  DeviceArray<double>* forces() { return f_; }
  // Checkpoints keep the contact flags; the shares are recomputed by every force pass, and
  // zero_forces() after a load restores "zero where not in contact".
  template <class F>
  void for_each_array(F&& f) {
    f("shares.touching", touching_);
  }
  void zero_forces(long contacts) {
    for (auto& a : f_) {
      a.resize(contacts);
      double* v = a.data();
      ODEM_FOR(v)
      for (long c = 0; c < contacts; ++c) v[c] = 0.0;
    }
  }
  std::size_t bytes() const {
    std::size_t b = touching_.bytes();
    for (auto& a : f_) b += a.bytes();
    return b;
  }

 private:
  DeviceArray<double> f_[6];
  DeviceArray<uint8_t> touching_;
};

inline double largest_radius(const ParticleSpec& p) {
  double r = 0.0;
  for (double x : p.radius) r = std::max(r, x);
  return r;
}

// Writes "(x, y, z)".
inline std::ostream& write_vec3(std::ostream& o, Vec3 v) {
  return o << "(" << v.x << ", " << v.y << ", " << v.z << ")";
}

// Host values as a checkpoint blob (raw bytes, like the device arrays) and back.
template <class T>
std::vector<uint8_t> blob_of(const std::vector<T>& values) {
  std::vector<uint8_t> blob(values.size() * sizeof(T));
  if (!blob.empty()) std::memcpy(blob.data(), values.data(), blob.size());
  return blob;
}

template <class T>
std::vector<T> values_of(const std::vector<uint8_t>& blob, const std::string& name,
                         const std::string& path) {
  if (blob.size() % sizeof(T) != 0)
    throw InputError("checkpoint " + path + ": array '" + name + "' has a broken length");
  std::vector<T> values(blob.size() / sizeof(T));
  if (!blob.empty()) std::memcpy(values.data(), blob.data(), blob.size());
  return values;
}

// The wall history in checkpoints before the wall list: one array per field, index w * n + i.
inline const std::string kDenseWallHistory = "walls.history.";

}  // namespace engine_detail

struct Engine {
  SimulationConfig cfg;
  long step = 0;
  double skin = 0.0;
  int n_materials = 0;
  bool rebuild_requested = false;
  RunCounters counters;

  ParticleArrays particles;
  DeviceArray<PairParams> params;
  DeviceArray<Wall> walls;
  WallList wall_list;
  CellGrid grid{};
  CellSort sorter;
  Permuter permuter;
  NeighborList neighbors;
  engine_detail::PartnerShares shares;
  DeviceArray<int32_t> index_of_gid;
  BondArrays bonds;
  BondParams bond_params{};
  DeviceArray<int32_t> bond_of_slot;
  DeviceArray<int64_t> tracked_ids;
  DeviceArray<double> tracked_values;
  // Guard state kept by checkpoints: the energy guard's reference and start value (J), and the
  // particles removed so far.
  double energy_reference = std::numeric_limits<double>::quiet_NaN();
  double energy_at_start = std::numeric_limits<double>::quiet_NaN();
  std::vector<RemovedParticle> removed;
  // The run's earlier processes (simulation.h), for the run driver; false after loading a
  // checkpoint that predates it.
  RunHistory history;
  bool history_known = true;

  explicit Engine(const SimulationConfig& c) : cfg(c) {
    const int n = static_cast<int>(cfg.particles.size());
    if (n == 0) throw InputError("the case has no particles");
    check_start_state(cfg);
    n_materials = static_cast<int>(cfg.materials.size());
    const double r_max = engine_detail::largest_radius(cfg.particles);
    skin = cfg.skin > 0.0 ? cfg.skin : 0.2 * r_max;
    setup_grid(r_max);
    upload_particles();
    const std::vector<PairParams> table = build_pair_table(cfg);
    params.resize(table.size());
    params.upload(table.data(), table.size());
    std::vector<Wall> w;
    for (const auto& spec : cfg.walls) w.push_back(spec.wall);
    walls.resize(w.size());
    walls.upload(w.data(), w.size());
    index_of_gid.resize(n);
    setup_bonds();
    rebuild(/*carry_history=*/false);
    compute_forces(/*dt=*/0.0, /*kick=*/false);  // F(t0) for the first half-kick; no history
    if (cfg.max_energy_growth > 0.0) check_energy();  // the reference: the energy at start
  }

  void setup_grid(double r_max) {
    const double cell = 2.0 * r_max + skin;
    const Vec3 lo = cfg.domain_min, hi = cfg.domain_max;
    auto cells_along = [&](double a, double b) {
      return std::max(1.0, std::ceil((b - a) / cell));  // a double: checked before the cast
    };
    grid.lo_x = lo.x; grid.lo_y = lo.y; grid.lo_z = lo.z;
    grid.inv_cell = 1.0 / cell;
    const double nx = cells_along(lo.x, hi.x), ny = cells_along(lo.y, hi.y),
                 nz = cells_along(lo.z, hi.z);
    if (nx * ny * nz > engine_detail::kMaxCells) {
      std::ostringstream m;
      m << "domain: " << nx << " x " << ny << " x " << nz << " neighbour cells of " << cell
        << " m exceed the limit of " << engine_detail::kMaxCells << "; shrink [domain] to the region grains reach";
      throw InputError(m.str());
    }
    grid.nx = static_cast<int>(nx); grid.ny = static_cast<int>(ny); grid.nz = static_cast<int>(nz);
  }

  void upload_particles() {
    const ParticleSpec& s = cfg.particles;
    const int n = static_cast<int>(s.size());
    particles.resize(n);
    std::vector<double> buf(n);
    auto put = [&](int field, auto&& value_of) {
      for (int i = 0; i < n; ++i) buf[i] = value_of(i);
      particles.field(field).upload(buf.data(), n);
    };
    put(kPosX, [&](int i) { return s.position[i].x; });
    put(kPosY, [&](int i) { return s.position[i].y; });
    put(kPosZ, [&](int i) { return s.position[i].z; });
    put(kRefX, [&](int i) { return s.position[i].x; });
    put(kRefY, [&](int i) { return s.position[i].y; });
    put(kRefZ, [&](int i) { return s.position[i].z; });
    put(kVelX, [&](int i) { return s.velocity[i].x; });
    put(kVelY, [&](int i) { return s.velocity[i].y; });
    put(kVelZ, [&](int i) { return s.velocity[i].z; });
    put(kOmegaX, [&](int i) { return s.angular_velocity[i].x; });
    put(kOmegaY, [&](int i) { return s.angular_velocity[i].y; });
    put(kOmegaZ, [&](int i) { return s.angular_velocity[i].z; });
    for (int f : {kForceX, kForceY, kForceZ, kTorqueX, kTorqueY, kTorqueZ})
      put(f, [](int) { return 0.0; });
    put(kRadius, [&](int i) { return s.radius[i]; });
    put(kInvMass, [&](int i) { return particle_inverse_mass(cfg, i).mass; });
    put(kInvInertia, [&](int i) { return particle_inverse_mass(cfg, i).inertia; });
    particles.material().upload(s.material.data(), n);
    particles.flags().upload(s.flags.data(), n);
    std::vector<int64_t> gid(n);
    std::iota(gid.begin(), gid.end(), 0);
    particles.gid().upload(gid.data(), n);
  }

  // Rest length = distance at start; bond radius = lambda min(r_i, r_j) (kernels/loops/bonds.h).
  void setup_bonds() {
    const std::size_t nb = cfg.bonds.size();
    if (nb == 0) return;
    const ParticleSpec& s = cfg.particles;
    const BondModelSpec& m = cfg.bond_model;
    bond_params = {m.youngs_modulus, m.youngs_modulus / (2.0 * (1.0 + m.poisson_ratio)),
                   m.radius_ratio, m.damping, m.tensile_strength, m.shear_strength,
                   m.tension_only ? 1 : 0};
    std::vector<int64_t> gi(nb), gj(nb);
    std::vector<double> length0(nb);
    std::vector<BondConstants> constants(nb);
    for (std::size_t k = 0; k < nb; ++k) {
      const int64_t a = cfg.bonds[k].a, b = cfg.bonds[k].b;
      if (a < 0 || b < 0 || a >= static_cast<int64_t>(s.size()) ||
          b >= static_cast<int64_t>(s.size()) || a == b)
        throw InputError("bond " + std::to_string(k) + " joins particles " + std::to_string(a) +
                         " and " + std::to_string(b) + ": not two distinct existing particles");
      gi[k] = a;
      gj[k] = b;
      length0[k] = norm(s.position[a] - s.position[b]);
      const double bond_radius = m.radius_ratio * std::min(s.radius[a], s.radius[b]);
      constants[k] = bond_constants(bond_params, bond_radius, length0[k],
                                    reduced_mass(particle_inverse_mass(cfg, a).mass,
                                                 particle_inverse_mass(cfg, b).mass),
                                    reduced_mass(particle_inverse_mass(cfg, a).inertia,
                                                 particle_inverse_mass(cfg, b).inertia));
    }
    bonds.upload(gi, gj, length0, constants, static_cast<long>(s.size()));
  }

  bool has_bonds() const { return bonds.size() > 0; }

  DomainBox domain() const { return {cfg.domain_min, cfg.domain_max}; }

  // A guard report of the current step.
  GuardReport report(const char* guard, const char* quantity, double value, double limit) const {
    GuardReport r;
    r.guard = guard;
    r.step = step;
    r.time = step * cfg.dt;
    r.quantity = quantity;
    r.value = value;
    r.limit = limit;
    return r;
  }

  // The particle at storage index i, for a guard report (a few scalars from the device).
  GuardParticle particle_at(int i) {
    GuardParticle g;
    particles.gid().download(&g.id, 1, i);
    auto value = [&](int field) {
      double v = 0.0;
      particles.field(field).download(&v, 1, i);
      return v;
    };
    g.position = {value(kPosX), value(kPosY), value(kPosZ)};
    g.velocity = {value(kVelX), value(kVelY), value(kVelZ)};
    g.radius = value(kRadius);
    return g;
  }

  // The particle guards, at every rebuild before the sort (which needs finite positions): a
  // non-finite state always stops the run; a particle outside the domain stops it as well, unless
  // outside_domain = remove. Returns how many particles are outside (to be removed).
  long check_particles() {
    const ParticleCheck c = check_particle_states(particles.view(), domain());
    if (c.non_finite > 0)
      stop_for_particle("non_finite", "particles with a non-finite position, velocity or spin",
                        c.non_finite, c.first_non_finite,
                        ". A non-finite state usually means dt is too large for the stiffest "
                        "contact (see the time-step check)");
    if (c.outside > 0 && cfg.outside_domain == OutsideDomain::stop)
      stop_for_particle("outside_domain", "particles outside the domain", c.outside,
                        c.first_outside,
                        " (simulation.outside_domain = \"delete\" removes such particles instead)");
    return c.outside;
  }

  [[noreturn]] void stop_for_particle(const char* guard, const char* what, long count,
                                      int64_t first, const char* advice) {
    GuardReport r = report(guard, what, static_cast<double>(count), 0.0);
    r.particles.push_back(particle_at(storage_index(particles.view(), first)));
    const GuardParticle& g = r.particles.front();
    std::ostringstream m;
    m.precision(6);
    m << "step " << step << " (t = " << r.time << " s): " << what << ": " << count
      << "; first: particle " << first << " at ";
    engine_detail::write_vec3(m, g.position) << " m, velocity ";
    engine_detail::write_vec3(m, g.velocity) << " m/s; domain ";
    engine_detail::write_vec3(m, cfg.domain_min) << " .. ";
    engine_detail::write_vec3(m, cfg.domain_max) << advice;
    throw GuardError(m.str(), r);
  }

  // Stops the run when a contact overlaps beyond cfg.max_overlap of the smaller radius.
  void check_overlaps() {
    const OverlapReport o =
        largest_overlap(particles.view(), neighbors.view(), walls.data(), static_cast<int>(walls.size()));
    if (o.ratio <= cfg.max_overlap) return;
    GuardReport r = report("overlap", "overlap / smaller radius", o.ratio, cfg.max_overlap);
    r.particles.push_back(particle_at(o.where));
    if (o.with >= 0) r.particles.push_back(particle_at(o.with));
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

  // g.c for the domain corner c lowest along g: the datum of the guard's potential energy.
  double lowest_corner_potential() const {
    const Vec3 g = cfg.gravity, lo = cfg.domain_min, hi = cfg.domain_max;
    return std::max(g.x * lo.x, g.x * hi.x) + std::max(g.y * lo.y, g.y * hi.y) +
           std::max(g.z * lo.z, g.z * hi.z);
  }

  double total_energy() {
    const MechanicalEnergy e = with_contact_law(cfg.normal, cfg.rolling, [&](auto law) {
      return particle_and_contact_energy<decltype(law)>(
          particles.view(), neighbors.view(), neighbors.history().view(), shares.view().touching,
          walls.data(), wall_list.view(), params.data(),
          n_materials, cfg.gravity, lowest_corner_potential());
    });
    const double bond_energy = has_bonds() ? bond_elastic_energy(particles.view(), bonds.view()) : 0.0;
    return e.kinetic + e.rotational + e.gravitational + e.elastic + bond_energy;
  }

  // The energy guard. A scene without energy input only loses energy, so the reference is the
  // lowest total energy at a check so far (it follows dissipation, broken bonds and removed
  // particles); the run stops when the energy exceeds it by more than max_energy_growth of it,
  // plus 1e-12 of the energy at the start so that a scene at rest never trips on round-off.
  void check_energy() {
    const double e = total_energy();
    if (!std::isfinite(e)) check_particles();  // names a non-finite particle if there is one
    if (std::isnan(energy_reference)) energy_at_start = energy_reference = e;
    if (e < energy_reference) energy_reference = e;
    const double limit =
        energy_reference * (1.0 + cfg.max_energy_growth) + 1e-12 * std::fabs(energy_at_start);
    if (e <= limit) return;
    const LargestKinetic k = largest_kinetic_energy(particles.view());
    GuardReport r = report("energy_growth", "total energy (J)", e, limit);
    r.particles.push_back(particle_at(k.where));
    const GuardParticle& g = r.particles.front();
    std::ostringstream m;
    m.precision(6);
    m << "step " << step << " (t = " << r.time << " s): the total energy (kinetic, "
      << "gravitational, elastic) is " << e << " J, above its lowest value so far, "
      << energy_reference << " J, by more than simulation.max_energy_growth = "
      << cfg.max_energy_growth << " of it; particle " << g.id
      << " has the largest kinetic energy, " << k.energy << " J, velocity ";
    engine_detail::write_vec3(m, g.velocity) << " m/s at ";
    engine_detail::write_vec3(m, g.position) << " m. A scene without energy input cannot gain energy: dt is likely "
                       << "too large for the stiffest contact or bond (see the time-step check)";
    throw GuardError(m.str(), r);
  }

  // The particles the sort put past `kept` (outside the domain, outside_domain = remove) are
  // recorded, forgotten by index_of_gid and dropped from the arrays for good.
  void drop_removed(int kept) {
    const int n = particles.size();
    std::vector<int64_t> ids(n - kept);
    particles.gid().download(ids.data(), ids.size(), kept);
    for (int64_t id : ids) removed.push_back({id, step});
    forget_particles(particles.gid().data(), kept, n, index_of_gid.data());
    particles.resize(kept);
  }

  // Rebuild, part 1: the particle guards, the counting sort by cell and the reorder of every
  // per-particle array; particles outside the domain are dropped (outside_domain = "delete").
  // Returns how many were dropped.
  long sort_and_reorder() {
    const long outside = check_particles();
    const DomainBox box = domain();
    sorter.sort(grid, particles.view(), outside > 0 ? &box : nullptr);
    const int32_t* order = sorter.order();
    permuter.apply(particles, order);
    const int kept = particles.size() - static_cast<int>(outside);
    if (outside > 0) drop_removed(kept);
    return outside;
  }

  // Rebuild, part 2: the Verlet lists of particles and walls with the contact history carried
  // over (from the storage order before the sort), the partner-share slots, the index by global
  // id and the bond of each slot; the reference positions of the skin check.
  void build_lists(bool carry_history, long removed_now = 0) {
    const long pairs = neighbors.build(grid, sorter.cell_start(), particles.view(), skin,
                                       sorter.order(), carry_history, shares.forces(),
                                       cfg.contact_pool);
    wall_list.build(particles.view(), walls.data(), static_cast<int>(walls.size()), skin,
                    sorter.order(), carry_history);
    shares.resize(neighbors.near_pairs(), neighbors.contacts());
    index_particles_by_gid(particles.view(), index_of_gid.data());
    if (has_bonds()) {
      refresh_bond_ends(bonds.view(), index_of_gid.data());
      if (removed_now > 0) counters.broken_bonds += break_bonds_of_removed(bonds.view(), step);
      find_bond_slots();
    }
    reset_reference_positions(particles.view());
    counters.pairs = pairs;
    counters.direct_sums = neighbors.direct_sums();
  }

  // The bond of each neighbour slot (-1: none), from bond ends in storage indices. The engine
  // needs it only with bonds; the benchmarks also run the bond-capable kernels without.
  void find_bond_slots() {
    bond_of_slot.resize(neighbors.pairs());
    find_bonds_of_slots(particles.view(), neighbors.view(), bonds.view(), bonds.by_gid_start(),
                        bonds.by_gid_entry(), bond_of_slot.data());
  }

  void rebuild(bool carry_history) {
    const double t0 = omp_get_wtime();
    const long outside = sort_and_reorder();
    build_lists(carry_history, outside);
    rebuild_requested = false;
    counters.rebuilds += 1;
    counters.build_seconds += omp_get_wtime() - t0;
  }

  // The forces of a step, phase by phase. dt advances the contact and bond springs (0 at
  // start-up: forces only); assemble() kicks by dt_kick (0: forces only).
  // The far pairs that start to touch get their contacts after the kernel (kernels/neighbor/neighbor_list.h).
  template <class Law, bool HasBonds>
  void pair_forces(double dt) {
    const long wanted = compute_pair_forces<Law, HasBonds>(
        particles.view(), neighbors.view(), neighbors.history().view(), shares.view(),
        params.data(), n_materials, bond_of_slot.data(), bonds.view().broken, dt);
    if (wanted == 0) return;
    const long pool = neighbors.pool();
    const int32_t first =
        neighbors.claim_far_contacts(wanted, shares.forces(), shares.touching_array());
    counters.pool_growths += neighbors.pool() > pool;
    start_far_contacts<Law, HasBonds>(particles.view(), neighbors.view(), neighbors.history().view(),
                                    shares.view(), params.data(), n_materials, bond_of_slot.data(),
                                    bonds.view().broken, first, wanted, dt);
  }

  long bond_forces(double dt) { return compute_bond_forces(particles.view(), bonds.view(), bond_params, dt, step); }

  template <class Law>
  void wall_forces(double dt) {
    compute_wall_forces<Law>(particles.view(), walls.data(), wall_list.view(), wall_list.entries(),
                           params.data(), n_materials, dt);
  }

  // dt_drift > 0: the next step's first half-kick and drift too; returns their largest squared
  // displacement (kernels/loops/force_assembly.h).
  template <bool HasWalls, bool HasBonds>
  double assemble(double dt_kick, double dt_drift = 0.0) {
    return assemble_forces_and_kick<HasWalls, HasBonds>(
        particles.view(), neighbors.view(), shares.view(), bonds.view(),
        {bonds.by_gid_start(), bonds.by_gid_entry()}, wall_list.view(), cfg.gravity, dt_kick,
        dt_drift);
  }

  template <class Law, bool HasWalls, bool HasBonds>
  double compute_forces_for(double dt, bool kick, bool drift) {
    const double t0 = omp_get_wtime();
    pair_forces<Law, HasBonds>(dt);
    const double t1 = omp_get_wtime();
    if constexpr (HasBonds) counters.broken_bonds += bond_forces(dt);
    const double t2 = omp_get_wtime();
    if constexpr (HasWalls) wall_forces<Law>(dt);
    const double max_disp2 = assemble<HasWalls, HasBonds>(kick ? cfg.dt : 0.0, drift ? cfg.dt : 0.0);
    counters.force_seconds += t1 - t0;
    counters.bond_seconds += t2 - t1;
    counters.assemble_seconds += omp_get_wtime() - t2;
    return max_disp2;
  }

  // Picks the kernel specialisation for the features this scene uses.
  template <class Law>
  double compute_forces_rolling(double dt, bool kick, bool drift) {
    const bool w = walls.size() > 0, b = has_bonds();
    if (w && b) return compute_forces_for<Law, true, true>(dt, kick, drift);
    if (w) return compute_forces_for<Law, true, false>(dt, kick, drift);
    if (b) return compute_forces_for<Law, false, true>(dt, kick, drift);
    return compute_forces_for<Law, false, false>(dt, kick, drift);
  }

  // The forces at the current positions (dt advances the springs), then with kick the second
  // half-kick, and with drift the next step's first half-kick and drift as well; returns the
  // drift's largest squared displacement (0 without drift).
  double compute_forces(double dt, bool kick, bool drift = false) {
    // The contact law the case chose (kernels/contact/contact_models.h).
    return with_contact_law(cfg.normal, cfg.rolling, [&](auto law) {
      return compute_forces_rolling<decltype(law)>(dt, kick, drift);
    });
  }

  // Every device array that a continued run depends on, by name (checkpoints). Scratch arrays
  // and the set-up tables (materials, walls, bond lists by id) are rebuilt from the case.
  template <class F>
  void for_each_state_array(F&& f) {
    particles.for_each_array(f);
    neighbors.for_each_array(f);
    shares.for_each_array(f);
    wall_list.for_each_array(f);
    bonds.for_each_array(f);
    f("index_of_gid", index_of_gid);
    f("bond_of_slot", bond_of_slot);
  }

  void save_checkpoint(const std::string& path) {
    CheckpointData data;
    data.integers = {{"step", step},
                     {"particles", static_cast<int64_t>(cfg.particles.size())},
                     {"bonds", bonds.size()},
                     {"walls", static_cast<int64_t>(walls.size())},
                     {"rebuilds", counters.rebuilds},
                     {"broken_bonds", counters.broken_bonds}};
    for_each_state_array([&](const std::string& name, auto& array) {
      std::vector<uint8_t>& blob = data.blobs[name];
      blob.resize(array.size() * sizeof(*array.data()));
      array.download(reinterpret_cast<std::remove_reference_t<decltype(*array.data())>*>(blob.data()),
                     array.size());
    });
    data.blobs["guards.energy"] = engine_detail::blob_of(std::vector<double>{energy_reference, energy_at_start});
    data.blobs["guards.removed"] = engine_detail::blob_of(removed);
    data.blobs["counters.pool_growths"] =
        engine_detail::blob_of(std::vector<int64_t>{counters.pool_growths});
    if (history_known) data.blobs["run.history"] = engine_detail::blob_of(std::vector<RunHistory>{history});
    write_checkpoint_file(path, data);
  }

  void load_checkpoint(const std::string& path) {
    // Later versions of the format added the guards' state (a checkpoint without it resumes with
    // no removed particles and the energy reference taken at the next check) and the far region
    // of the neighbour list, and replaced the dense wall history (every wall and particle) by the
    // wall list.
    std::vector<std::string> names, optional = {"guards.energy", "guards.removed", "walls.touching",
                                                 "counters.pool_growths", "run.history"};
    for (int k = 0; k < 6; ++k) optional.push_back(engine_detail::kDenseWallHistory + std::to_string(k));
    for_each_state_array([&](const std::string& name, auto&) {
      const bool later = name.rfind("walls.list.", 0) == 0 || name == "neighbors.far_start" ||
                         name == "neighbors.far_contact";
      (later ? optional : names).push_back(name);
    });
    const CheckpointData data =
        read_checkpoint_file(path, {"step", "particles", "bonds", "walls", "rebuilds", "broken_bonds"},
                             names, optional);
    auto expect = [&](const char* what, int64_t here) {
      if (data.integers.at(what) != here)
        throw InputError("checkpoint " + path + " has " + std::to_string(data.integers.at(what)) +
                         " " + what + ", the case has " + std::to_string(here) +
                         ": it belongs to another case");
    };
    expect("particles", static_cast<int64_t>(cfg.particles.size()));
    expect("bonds", bonds.size());
    expect("walls", static_cast<int64_t>(walls.size()));
    const bool dense_walls = !data.blobs.count("walls.list.start");
    for_each_state_array([&](const std::string& name, auto& array) {
      using T = std::remove_reference_t<decltype(*array.data())>;
      if (!data.blobs.count(name)) return;  // an array that the earlier formats lack
      const std::vector<uint8_t>& blob = data.blobs.at(name);
      if (blob.size() % sizeof(T) != 0)
        throw InputError("checkpoint " + path + ": array '" + name + "' has a broken length");
      array.resize(blob.size() / sizeof(T));
      array.upload(reinterpret_cast<const T*>(blob.data()), array.size());
    });
    particles.adopt_sizes();
    if (dense_walls) adopt_dense_wall_history(data, path);
    else wall_list.adopt_sizes();
    const bool with_far = data.blobs.count("neighbors.far_start") > 0;
    if (with_far && !data.blobs.count("neighbors.far_contact")) adopt_slot_history(path);
    neighbors.adopt_sizes(with_far);
    shares.zero_forces(neighbors.contacts());
    if (data.blobs.count("guards.energy")) {
      const std::vector<double> energy =
          engine_detail::values_of<double>(data.blobs.at("guards.energy"), "guards.energy", path);
      if (energy.size() != 2)
        throw InputError("checkpoint " + path + ": array 'guards.energy' has a broken length");
      energy_reference = energy[0];
      energy_at_start = energy[1];
    }
    if (data.blobs.count("guards.removed"))
      removed = engine_detail::values_of<RemovedParticle>(data.blobs.at("guards.removed"), "guards.removed", path);
    if (data.blobs.count("counters.pool_growths")) {
      const std::vector<int64_t> c = engine_detail::values_of<int64_t>(
          data.blobs.at("counters.pool_growths"), "counters.pool_growths", path);
      if (c.size() != 1)
        throw InputError("checkpoint " + path + ": array 'counters.pool_growths' has a broken length");
      counters.pool_growths = c[0];
    }
    history_known = data.blobs.count("run.history") > 0;
    if (history_known) {
      const std::vector<RunHistory> h =
          engine_detail::values_of<RunHistory>(data.blobs.at("run.history"), "run.history", path);
      if (h.size() != 1)
        throw InputError("checkpoint " + path + ": array 'run.history' has a broken length");
      history = h[0];
    }
    step = data.integers.at("step");
    counters.rebuilds = data.integers.at("rebuilds");
    counters.broken_bonds = data.integers.at("broken_bonds");
    counters.pairs = neighbors.pairs();
    counters.direct_sums = neighbors.direct_sums();
  }

  // A checkpoint from before the contact pool holds a history and a flag for every slot.
  void adopt_slot_history(const std::string& path) {
    const std::size_t pairs = neighbors.stored_slots();
    for (int k = 0; k < PairHistory::kFields; ++k)
      if (neighbors.history().field(k).size() != pairs)
        throw InputError("checkpoint " + path + ": array 'neighbors.history." + std::to_string(k) +
                         "' has a broken length");
    if (shares.touching_array().size() != pairs)
      throw InputError("checkpoint " + path + ": array 'shares.touching' has a broken length");
    neighbors.adopt_slot_history(shares.touching_array(), cfg.contact_pool);
  }

  void adopt_dense_wall_history(const CheckpointData& data, const std::string& path) {
    const std::size_t dense = walls.size() * particles.size();
    std::vector<double> fields[6];
    for (int k = 0; k < 6; ++k) {
      const std::string name = engine_detail::kDenseWallHistory + std::to_string(k);
      if (!data.blobs.count(name) || !data.blobs.count("walls.touching"))
        throw InputError("checkpoint " + path + " has no wall contact history (neither "
                         "'walls.list.*' nor '" + name + "')");
      fields[k] = engine_detail::values_of<double>(data.blobs.at(name), name, path);
      if (fields[k].size() != dense)
        throw InputError("checkpoint " + path + ": array '" + name + "' has a broken length");
    }
    const std::vector<uint8_t>& touching = data.blobs.at("walls.touching");
    if (touching.size() != dense)
      throw InputError("checkpoint " + path + ": array 'walls.touching' has a broken length");
    wall_list.adopt_dense_history(particles.view(), walls.data(), static_cast<int>(walls.size()),
                                  skin, fields, touching);
  }

  // Velocity Verlet steps. Between two steps of one call that no guard looks at, the force
  // assembly does the next step's first half-kick and drift itself (one pass over the particles
  // fewer, the same arithmetic); every call ends with the state at a whole step.
  void advance(long steps) {
    const double half_skin2 = 0.25 * skin * skin;
    bool drifted = false;  // the first half-kick and drift of this step are done
    double max_disp2 = 0.0;
    for (long k = 0; k < steps; ++k) {
      if (!drifted) {
        const double t0 = omp_get_wtime();
        max_disp2 = kick_and_drift(particles.view(), cfg.dt);
        counters.integrate_seconds += omp_get_wtime() - t0;
      }
      if (max_disp2 > half_skin2 || rebuild_requested) rebuild(/*carry_history=*/true);
      const bool guard_next = cfg.guard_every > 0 && (step + 1) % cfg.guard_every == 0;
      drifted = k + 1 < steps && !guard_next;
      max_disp2 = compute_forces(cfg.dt, /*kick=*/true, drifted);
      ++step;
      if (guard_next) {
        check_overlaps();
        if (cfg.max_energy_growth > 0.0) check_energy();
      }
    }
  }

  ParticleState download() const {
    auto& p = const_cast<ParticleArrays&>(particles);
    const int n = p.size();
    std::vector<int64_t> gid(n);
    p.gid().download(gid.data(), n);
    std::vector<int> storage(n);
    std::iota(storage.begin(), storage.end(), 0);
    std::sort(storage.begin(), storage.end(), [&](int a, int b) { return gid[a] < gid[b]; });
    ParticleState s;
    s.resize(n);
    std::vector<double> buf(n);
    auto take = [&](int field, auto&& assign) {
      p.field(field).download(buf.data(), n);
      for (int k = 0; k < n; ++k) assign(k, buf[storage[k]]);
    };
    for (int k = 0; k < n; ++k) s.id[k] = gid[storage[k]];
    take(kPosX, [&](int k, double v) { s.position[k].x = v; });
    take(kPosY, [&](int k, double v) { s.position[k].y = v; });
    take(kPosZ, [&](int k, double v) { s.position[k].z = v; });
    take(kVelX, [&](int k, double v) { s.velocity[k].x = v; });
    take(kVelY, [&](int k, double v) { s.velocity[k].y = v; });
    take(kVelZ, [&](int k, double v) { s.velocity[k].z = v; });
    take(kOmegaX, [&](int k, double v) { s.angular_velocity[k].x = v; });
    take(kOmegaY, [&](int k, double v) { s.angular_velocity[k].y = v; });
    take(kOmegaZ, [&](int k, double v) { s.angular_velocity[k].z = v; });
    take(kForceX, [&](int k, double v) { s.force[k].x = v; });
    take(kForceY, [&](int k, double v) { s.force[k].y = v; });
    take(kForceZ, [&](int k, double v) { s.force[k].z = v; });
    take(kTorqueX, [&](int k, double v) { s.torque[k].x = v; });
    take(kTorqueY, [&](int k, double v) { s.torque[k].y = v; });
    take(kTorqueZ, [&](int k, double v) { s.torque[k].z = v; });
    take(kRadius, [&](int k, double v) { s.radius[k] = v; });
    std::vector<int32_t> ibuf(n);
    p.material().download(ibuf.data(), n);
    for (int k = 0; k < n; ++k) s.material[k] = ibuf[storage[k]];
    p.flags().download(ibuf.data(), n);
    for (int k = 0; k < n; ++k) s.flags[k] = ibuf[storage[k]];
    return s;
  }
};

}  // namespace odem
