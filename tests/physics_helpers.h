// Shared helpers of the physics and neighbour tests: materials of the Chung & Ooi (2011)
// benchmarks, scene builders (one or two spheres, a sphere near a plane, a box of walls, random
// packings), Hertz theory, brute-force contact enumeration and state comparison.
//
// Everything goes through the public engine API (host/engine/simulation.h, host/engine/config.h); the only
// kernel functions used directly are the contact laws themselves (brute-force references).
#pragma once
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "host/engine/config.h"
#include "host/engine/materials.h"
#include "host/engine/particle_state.h"
#include "host/engine/simulation.h"
#include "kernels/core/vec3.h"
#include "kernels/core/walls.h"

namespace odem::test {

// ---------------------------------------------------------------------------------------------
// Materials. Chung & Ooi, "Benchmark tests for verifying discrete element modelling codes at
// particle impact level", Granular Matter 13 (2011) 643-656, Table 1 (values as reproduced in the
// Yade and Kratos implementations of the benchmarks).
inline Material glass() { return {"glass", 4.8e10, 0.20, 2800.0}; }
inline Material limestone() { return {"limestone", 2.0e10, 0.25, 2500.0}; }
inline Material aluminium_alloy() { return {"aluminium_alloy", 7.0e10, 0.33, 2700.0}; }
inline Material magnesium_alloy() { return {"magnesium_alloy", 4.0e10, 0.35, 1800.0}; }
inline Material alumina() { return {"alumina", 3.8e11, 0.23, 4000.0}; }
inline Material cast_iron() { return {"cast_iron", 1.0e11, 0.25, 7000.0}; }
// The benchmarks' "rigid plane": a wall material so stiff that 1/E* and 1/G* are the sphere's
// terms alone (to 1e-9 relative for the moduli above).
inline Material rigid(double poisson) { return {"rigid", 1.0e20, poisson, 1000.0}; }

// Contact law parameters of a material pair.
struct ContactLaw {
  double restitution = 1.0;
  double friction = 0.0;
  double rolling_friction = 0.0;
};

// ---------------------------------------------------------------------------------------------
// Scene builders.

// An empty scene: time step, domain, gravity and rolling model; no materials, walls, particles.
inline SimulationConfig empty_scene(double dt, Vec3 lo, Vec3 hi, Vec3 gravity = {0, 0, 0},
                                    RollingModel rolling = RollingModel::none) {
  SimulationConfig c;
  c.case_name = "test";
  c.dt = dt;
  c.gravity = gravity;
  c.domain_min = lo;
  c.domain_max = hi;
  c.rolling = rolling;
  return c;
}

inline int add_material(SimulationConfig& c, const Material& m) {
  c.materials.push_back(m);
  return static_cast<int>(c.materials.size()) - 1;
}

inline void set_contact(SimulationConfig& c, int a, int b, const ContactLaw& law) {
  c.pairs.push_back({a, b, law.restitution, law.friction, law.rolling_friction});
}

// An infinite plane through `point` with unit `normal` towards the particles.
inline void add_plane(SimulationConfig& c, Vec3 point, Vec3 normal, int material) {
  WallSpec w;
  w.name = "plane " + std::to_string(c.walls.size());
  w.wall.type = kWallPlane;
  w.wall.material = material;
  w.wall.point = point;
  w.wall.normal = normal;
  w.wall.cx = w.wall.cy = w.wall.radius = 0.0;
  w.wall.z_min = w.wall.z_max = 0.0;
  c.walls.push_back(w);
}

// Six planes bounding the box [lo, hi], normals inwards.
inline void add_box_walls(SimulationConfig& c, Vec3 lo, Vec3 hi, int material) {
  add_plane(c, lo, {1, 0, 0}, material);
  add_plane(c, hi, {-1, 0, 0}, material);
  add_plane(c, lo, {0, 1, 0}, material);
  add_plane(c, hi, {0, -1, 0}, material);
  add_plane(c, lo, {0, 0, 1}, material);
  add_plane(c, hi, {0, 0, -1}, material);
}

// Two identical spheres on the x axis, surfaces `gap` apart, each moving towards the other at
// `speed` (relative approach speed 2 * speed). No gravity. Particle 0 is on the -x side.
inline SimulationConfig two_sphere_impact(const Material& m, double radius, double speed,
                                          const ContactLaw& law, double dt, double gap) {
  const double h = 5.0 * radius;
  SimulationConfig c = empty_scene(dt, {-h, -h, -h}, {h, h, h});
  const int mat = add_material(c, m);
  set_contact(c, mat, mat, law);
  const double x = radius + 0.5 * gap;
  c.particles.add(mat, radius, {-x, 0, 0}, {speed, 0, 0});
  c.particles.add(mat, radius, {x, 0, 0}, {-speed, 0, 0});
  return c;
}

// One sphere (particle 0) above the plane z = 0 (normal +z), its surface `gap` above the plane
// (a negative gap places it overlapping), with velocity v and angular velocity w. The sphere and
// the plane have their own materials; `law` applies between them.
struct SpherePlane {
  Material sphere, plane;
  double radius = 0.0;
  ContactLaw law;
  Vec3 velocity{0, 0, 0}, angular_velocity{0, 0, 0};
  double gap = 0.0;
  double dt = 0.0;
  Vec3 gravity{0, 0, 0};
  RollingModel rolling = RollingModel::none;
  double domain_half_width = 0.0;  // 0: 10 radii
};

inline SimulationConfig sphere_plane_scene(const SpherePlane& s) {
  const double h = s.domain_half_width > 0.0 ? s.domain_half_width : 10.0 * s.radius;
  SimulationConfig c = empty_scene(s.dt, {-h, -h, -h}, {h, h, h}, s.gravity, s.rolling);
  const int ms = add_material(c, s.sphere);
  const int mp = add_material(c, s.plane);
  set_contact(c, ms, mp, s.law);
  set_contact(c, ms, ms, s.law);
  set_contact(c, mp, mp, s.law);
  add_plane(c, {0, 0, 0}, {0, 0, 1}, mp);
  c.particles.add(ms, s.radius, {0, 0, s.radius + s.gap}, s.velocity, s.angular_velocity);
  return c;
}

// ---------------------------------------------------------------------------------------------
// Effective contact quantities (Johnson 1985): E*, G* from host/engine/materials.h, R*, m*.
struct Effective {
  double e_star, g_star, r_eff, m_eff;
};

// Two spheres of radii r1, r2; a wall is r2 = infinity (pass 0 for "wall": R* = r1, m* = m1).
inline Effective effective(const Material& m1, double r1, const Material& m2, double r2) {
  Effective e;
  e.e_star = effective_youngs_modulus(m1, m2);
  e.g_star = effective_shear_modulus(m1, m2);
  const double mass1 = sphere_mass(r1, m1.density);
  if (r2 > 0.0) {
    const double mass2 = sphere_mass(r2, m2.density);
    e.r_eff = r1 * r2 / (r1 + r2);
    e.m_eff = mass1 * mass2 / (mass1 + mass2);
  } else {
    e.r_eff = r1;
    e.m_eff = mass1;
  }
  return e;
}

// Hertz theory of an elastic normal impact at relative speed v (Johnson 1985, ch. 11;
// Chung & Ooi 2011 eqs. for Tests 1-2):
//   d_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5),   F_max = 4/3 E* sqrt(R*) d_max^(3/2),
//   t_c = 2 (d_max / v) int_0^1 dx / sqrt(1 - x^(5/2)) = 2.9432 d_max / v
//       = 2.868 (m*^2 / (R* E*^2 v))^(1/5).
// The integral is (2/5) B(2/5, 1/2) = 0.4 Gamma(0.4) Gamma(0.5) / Gamma(0.9).
struct HertzImpact {
  double contact_time, max_overlap, max_force;
};

inline HertzImpact hertz_impact(const Effective& e, double v) {
  HertzImpact h;
  h.max_overlap = std::pow(15.0 * e.m_eff * v * v / (16.0 * e.e_star * std::sqrt(e.r_eff)), 0.4);
  h.max_force = 4.0 / 3.0 * e.e_star * std::sqrt(e.r_eff) * std::pow(h.max_overlap, 1.5);
  const double integral = 0.4 * std::tgamma(0.4) * std::tgamma(0.5) / std::tgamma(0.9);
  h.contact_time = 2.0 * integral * h.max_overlap / v;
  return h;
}

// Elastic energy stored in a Hertz contact of overlap d: int_0^d 4/3 E* sqrt(R*) s^1.5 ds
// = 8/15 E* sqrt(R*) d^(5/2) (= 2/5 k_n d^2 with k_n = 4/3 E* sqrt(R* d)).
inline double hertz_elastic_energy(double e_star, double r_eff, double overlap) {
  return 8.0 / 15.0 * e_star * std::sqrt(r_eff) * std::pow(overlap, 2.5);
}

// ---------------------------------------------------------------------------------------------
// Brute-force contact enumeration, O(N^2), on a downloaded state (id order). The geometry is
// computed exactly as in kernels/loops/pair_forces.h and kernels/loops/force_assembly.h, with the pair seen
// from i, the lower id, and n pointing from j to i (the kernels own a pair by storage index; the
// contact law is antisymmetric, so the sums per particle do not depend on the side).
struct PairContact {
  int i, j;
  Vec3 n;
  double dist, overlap;
};
struct WallContact {
  int i, wall;
  Vec3 n;
  double overlap;
};

inline std::vector<PairContact> brute_force_pair_contacts(const ParticleState& s) {
  std::vector<PairContact> out;
  const int n = static_cast<int>(s.size());
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      const Vec3 d = s.position[i] - s.position[j];
      const double radsum = s.radius[i] + s.radius[j];
      const double rsq = dot(d, d);
      if (rsq >= radsum * radsum) continue;
      const double dist = std::sqrt(rsq);
      out.push_back({i, j, (1.0 / dist) * d, dist, radsum - dist});
    }
  }
  return out;
}

inline std::vector<WallContact> brute_force_wall_contacts(const ParticleState& s,
                                                          const std::vector<WallSpec>& walls) {
  std::vector<WallContact> out;
  for (int w = 0; w < static_cast<int>(walls.size()); ++w) {
    for (int i = 0; i < static_cast<int>(s.size()); ++i) {
      double dist;
      Vec3 nrm;
      if (!wall_distance(walls[w].wall, s.position[i], dist, nrm) || dist > s.radius[i]) continue;
      out.push_back({i, w, nrm, s.radius[i] - dist});
    }
  }
  return out;
}

// Elastic (Hertz) energy of all current overlaps, particle pairs and walls.
inline double elastic_energy(const ParticleState& s, const SimulationConfig& c) {
  double u = 0.0;
  for (const PairContact& p : brute_force_pair_contacts(s)) {
    const double r_eff = s.radius[p.i] * s.radius[p.j] / (s.radius[p.i] + s.radius[p.j]);
    const double e_star =
        effective_youngs_modulus(c.materials[s.material[p.i]], c.materials[s.material[p.j]]);
    u += hertz_elastic_energy(e_star, r_eff, p.overlap);
  }
  for (const WallContact& w : brute_force_wall_contacts(s, c.walls)) {
    const double e_star = effective_youngs_modulus(c.materials[s.material[w.i]],
                                                   c.materials[c.walls[w.wall].wall.material]);
    u += hertz_elastic_energy(e_star, s.radius[w.i], w.overlap);
  }
  return u;
}

// ---------------------------------------------------------------------------------------------
// Random scenes.

// A point uniformly distributed in the ball of the given radius (rejection from the cube).
inline Vec3 random_in_ball(std::mt19937_64& rng, double radius) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (;;) {
    const Vec3 a{u(rng), u(rng), u(rng)};
    if (dot(a, a) <= 1.0) return radius * a;
  }
}

// A dilute gas: n non-overlapping spheres (radii uniform in [r_min, r_max]) at uniformly random
// positions inside [lo, hi] (clear of the box faces), velocities uniform in a ball of radius
// v_max, angular velocities uniform in a ball of radius w_max. Rejection sampling.
inline void add_random_gas(ParticleSpec& p, int material, int n, double r_min, double r_max,
                           Vec3 lo, Vec3 hi, double v_max, double w_max, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const std::size_t first = p.size();
  while (p.size() < first + static_cast<std::size_t>(n)) {
    const double r = r_min + (r_max - r_min) * u(rng);
    const Vec3 x{lo.x + r + (hi.x - lo.x - 2 * r) * u(rng),
                 lo.y + r + (hi.y - lo.y - 2 * r) * u(rng),
                 lo.z + r + (hi.z - lo.z - 2 * r) * u(rng)};
    bool free = true;
    for (std::size_t k = first; k < p.size() && free; ++k) {
      const Vec3 d = x - p.position[k];
      free = dot(d, d) > (r + p.radius[k]) * (r + p.radius[k]);
    }
    if (free) {
      const Vec3 v = random_in_ball(rng, v_max);
      p.add(material, r, x, v, random_in_ball(rng, w_max));
    }
  }
}

// A dense polydisperse packing with random overlaps: nx*ny*nz spheres on a jittered cubic lattice
// of the given spacing, starting at `origin` (first lattice point). Each sphere draws a target
// radius uniform in [r_min, r_max] and is shrunk, where needed, so that it overlaps each already
// placed neighbour by at most `max_overlap` (random in [0, max_overlap]). Finally the lattice is
// squeezed towards `origin` by the factor (1 - squeeze), which closes the gaps left to the other
// neighbours: with squeeze of a few % most neighbour pairs touch, overlaps bounded by
// max_overlap + squeeze * (distance). The spheres are appended in random order (ids carry no
// spatial order). Velocities zero.
inline void add_dense_packing(ParticleSpec& p, int material, int nx, int ny, int nz, double spacing,
                              Vec3 origin, double jitter, double r_min, double r_max,
                              double max_overlap, double squeeze, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const std::size_t first = p.size();
  auto index = [&](int x, int y, int z) {
    return first + (static_cast<std::size_t>(z) * ny + y) * nx + x;
  };
  for (int z = 0; z < nz; ++z)
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x) {
        const Vec3 pos{origin.x + spacing * x + jitter * (2 * u(rng) - 1),
                       origin.y + spacing * y + jitter * (2 * u(rng) - 1),
                       origin.z + spacing * z + jitter * (2 * u(rng) - 1)};
        double r = r_min + (r_max - r_min) * u(rng);
        const double allowed = max_overlap * u(rng);
        // Already placed neighbours: lattice points with a smaller index within two spacings.
        for (int dz = -2; dz <= 0; ++dz)
          for (int dy = -2; dy <= 2; ++dy)
            for (int dx = -2; dx <= 2; ++dx) {
              const int X = x + dx, Y = y + dy, Z = z + dz;
              if (X < 0 || Y < 0 || Z < 0 || X >= nx || Y >= ny) continue;
              const std::size_t k = index(X, Y, Z);
              if (k >= first + (static_cast<std::size_t>(z) * ny + y) * nx + x) continue;
              const double dist = norm(pos - p.position[k]);
              r = std::min(r, dist - p.radius[k] + allowed);
            }
        r = std::max(r, r_min);
        p.add(material, r, pos);
      }
  for (std::size_t k = first; k < p.size(); ++k)
    p.position[k] = origin + (1.0 - squeeze) * (p.position[k] - origin);
  for (std::size_t k = p.size() - 1; k > first; --k) {
    const std::size_t other =
        first + static_cast<std::size_t>(u(rng) * (k - first + 1)) % (k - first + 1);
    std::swap(p.position[k], p.position[other]);
    std::swap(p.radius[k], p.radius[other]);
  }
}

// ---------------------------------------------------------------------------------------------
// State comparison.

// True when every per-particle double of the two states is bitwise identical.
inline bool bitwise_equal(const ParticleState& a, const ParticleState& b) {
  if (a.size() != b.size()) return false;
  const std::size_t v = a.size() * sizeof(Vec3);
  return std::memcmp(a.position.data(), b.position.data(), v) == 0 &&
         std::memcmp(a.velocity.data(), b.velocity.data(), v) == 0 &&
         std::memcmp(a.angular_velocity.data(), b.angular_velocity.data(), v) == 0 &&
         std::memcmp(a.force.data(), b.force.data(), v) == 0 &&
         std::memcmp(a.torque.data(), b.torque.data(), v) == 0 && a.id == b.id;
}

// max_i |a_i - b_i| / scale over a vector field.
inline double max_difference(const std::vector<Vec3>& a, const std::vector<Vec3>& b, double scale) {
  double m = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) m = std::max(m, norm(a[i] - b[i]));
  return m / scale;
}

inline double max_magnitude(const std::vector<Vec3>& a) {
  double m = 0.0;
  for (const Vec3& x : a) m = std::max(m, norm(x));
  return m;
}

// Host OpenMP threads for a scope (restored after). The scenes of one or a few hundred spheres
// run on one thread: a parallel region per kernel costs more than it saves there, and on
// oversubscribed cores (ctest -j) every barrier of a 2-thread team can stall for a time slice.
class ScopedThreads {
 public:
  explicit ScopedThreads(int n) : before_(omp_get_max_threads()) { omp_set_num_threads(n); }
  ~ScopedThreads() { omp_set_num_threads(before_); }
  ScopedThreads(const ScopedThreads&) = delete;
  ScopedThreads& operator=(const ScopedThreads&) = delete;

 private:
  int before_;
};

// Wall-clock seconds since construction.
class Stopwatch {
 public:
  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  }

 private:
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
};

}  // namespace odem::test
