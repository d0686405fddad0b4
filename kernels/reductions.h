// Whole-state reductions on the device: guards, energies, counts. Each returns a few scalars.
#pragma once
#include <cstdint>

#include <climits>

#include "neighbor_list.h"
#include "particles.h"
#include "vec3.h"
#include "walls.h"

namespace odem {

struct GuardResult {
  long count;          // particles with a non-finite state or outside [lo, hi]
  int64_t first_gid;   // lowest global id among them
};

inline GuardResult find_bad_particle(const ParticleView p, Vec3 lo, Vec3 hi) {
  const int n = p.n;
  long count = 0;
  int64_t first = INT64_MAX;
  ODEM_FOR_CLAUSES(reduction(+ : count) reduction(min : first) firstprivate(p, lo, hi))
  for (int i = 0; i < n; ++i) {
    const double x = p.x[i], y = p.y[i], z = p.z[i];
    const double v = p.vx[i] + p.vy[i] + p.vz[i] + p.wx[i] + p.wy[i] + p.wz[i];
    // Written so that NaN fails every comparison and counts as bad.
    const bool inside = x >= lo.x && x <= hi.x && y >= lo.y && y <= hi.y && z >= lo.z &&
                        z <= hi.z && v - v == 0.0;
    if (!inside) {
      ++count;
      first = p.gid[i] < first ? p.gid[i] : first;
    }
  }
  return {count, first};
}

// The largest overlap of any contact, as a fraction of the smaller radius (of the particle's
// radius for walls), and where it is: `where` = the owner's storage index, `with` = the partner's
// storage index or -(wall + 1). Two passes: the maximum, then the first place that reaches it.
struct OverlapReport {
  double ratio;
  int where, with;
};

template <class Visit>
inline void for_each_overlap(const ParticleView& p, const NeighborView& nl, const Wall* walls,
                             int n_walls, int i, Visit&& visit) {
  const Vec3 xi = load3(p.x, p.y, p.z, i);
  const double ri = p.radius[i];
  for (int s = nl.start[i]; s < nl.start[i + 1]; ++s) {
    const int j = nl.partner[s];
    const double rj = p.radius[j];
    const double overlap = ri + rj - norm(xi - load3(p.x, p.y, p.z, j));
    if (overlap > 0.0) visit(overlap / (ri < rj ? ri : rj), j);
  }
  for (int w = 0; w < n_walls; ++w) {
    double distance;
    Vec3 normal;
    if (wall_distance(walls[w], xi, distance, normal) && distance < ri)
      visit((ri - distance) / ri, -(w + 1));
  }
}

inline OverlapReport largest_overlap(const ParticleView p, const NeighborView nl,
                                     const Wall* walls, int n_walls) {
  const int n = p.n;
  double largest = 0.0;
  ODEM_FOR_CLAUSES(reduction(max : largest) firstprivate(p, nl, walls))
  for (int i = 0; i < n; ++i)
    for_each_overlap(p, nl, walls, n_walls, i, [&](double ratio, int) {
      largest = ratio > largest ? ratio : largest;
    });
  if (largest == 0.0) return {0.0, -1, 0};
  long first = LONG_MAX;  // (storage index of i) * 2^32 + (partner code + 2^31)
  ODEM_FOR_CLAUSES(reduction(min : first) firstprivate(p, nl, walls))
  for (int i = 0; i < n; ++i)
    for_each_overlap(p, nl, walls, n_walls, i, [&](double ratio, int with) {
      const long code = static_cast<long>(i) * (1L << 32) + (with + (1L << 31));
      if (ratio >= largest && code < first) first = code;
    });
  return {largest, static_cast<int>(first >> 32),
          static_cast<int>((first & ((1L << 32) - 1)) - (1L << 31))};
}

inline void reset_reference_positions(const ParticleView p) {
  const int n = p.n;
  ODEM_FOR(p)
  for (int i = 0; i < n; ++i) {
    p.x_ref[i] = p.x[i];
    p.y_ref[i] = p.y[i];
    p.z_ref[i] = p.z[i];
  }
}

struct KineticEnergy {
  double translational, rotational;
};

// sum 1/2 m v^2 and sum 1/2 I w^2 over particles of finite mass.
inline KineticEnergy kinetic_energy(const ParticleView p) {
  const int n = p.n;
  double et = 0.0, er = 0.0;
  ODEM_FOR_CLAUSES(reduction(+ : et, er) firstprivate(p))
  for (int i = 0; i < n; ++i) {
    if (p.inv_mass[i] <= 0.0) continue;
    et += 0.5 / p.inv_mass[i] * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i]);
    er += 0.5 / p.inv_inertia[i] * (p.wx[i] * p.wx[i] + p.wy[i] * p.wy[i] + p.wz[i] * p.wz[i]);
  }
  return {et, er};
}

// Potential energy in the gravity field g: -sum m g.x (J).
inline double gravitational_energy(const ParticleView p, Vec3 g) {
  const int n = p.n;
  double e = 0.0;
  ODEM_FOR_CLAUSES(reduction(+ : e) firstprivate(p, g))
  for (int i = 0; i < n; ++i) {
    if (p.inv_mass[i] <= 0.0) continue;
    e -= (g.x * p.x[i] + g.y * p.y[i] + g.z * p.z[i]) / p.inv_mass[i];
  }
  return e;
}

inline long count_nonzero(const uint8_t* flags, long n) {
  long c = 0;
  ODEM_FOR_REDUCE(+ : c, flags)
  for (long k = 0; k < n; ++k) c += flags[k] != 0;
  return c;
}

}  // namespace odem
