// Whole-state reductions on the device: guards, energies, counts. Each returns a few scalars.
#pragma once
#include <cstdint>

#include <climits>

#include "kernels/loops/bonds.h"
#include "kernels/neighbor/cell_sort.h"
#include "kernels/contact/contact_models.h"
#include "kernels/loops/force_assembly.h"
#include "kernels/neighbor/neighbor_list.h"
#include "kernels/core/particles.h"
#include "kernels/core/vec3.h"
#include "kernels/core/walls.h"

namespace odem {

// The particle guards' census: particles with a non-finite position, velocity or spin, and
// finite ones whose centre is outside the domain, each with the lowest global id among them
// (INT64_MAX when there is none).
struct ParticleCheck {
  long non_finite, outside;
  int64_t first_non_finite, first_outside;
};

inline ParticleCheck check_particle_states(const ParticleView p, const DomainBox box) {
  const int n = p.n;
  long bad = 0, out = 0;
  int64_t first_bad = INT64_MAX, first_out = INT64_MAX;
  ODEM_FOR_CLAUSES(reduction(+ : bad, out) reduction(min : first_bad, first_out)
                   firstprivate(p, box))
  for (int i = 0; i < n; ++i) {
    const double x = p.x[i], y = p.y[i], z = p.z[i];
    const double sum = x + y + z + p.vx[i] + p.vy[i] + p.vz[i] + p.wx[i] + p.wy[i] + p.wz[i];
    if (sum - sum != 0.0) {  // NaN or infinite somewhere
      ++bad;
      first_bad = p.gid[i] < first_bad ? p.gid[i] : first_bad;
    } else if (!inside_domain(box, x, y, z)) {
      ++out;
      first_out = p.gid[i] < first_out ? p.gid[i] : first_out;
    }
  }
  return {bad, out, first_bad, first_out};
}

// Storage index of the particle with global id `gid`, -1 if there is none (for guard reports).
inline int storage_index(const ParticleView p, int64_t gid) {
  const int n = p.n;
  int where = INT_MAX;
  ODEM_FOR_CLAUSES(reduction(min : where) firstprivate(p))
  for (int i = 0; i < n; ++i)
    if (p.gid[i] == gid && i < where) where = i;
  return where == INT_MAX ? -1 : where;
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
  for (int r = 0; r < 2; ++r)
    for (int s = region_start(nl, r)[i]; s < region_start(nl, r)[i + 1]; ++s) {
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

ODEM_DEVICE_BEGIN

// 1/2 m v^2 and 1/2 I w^2 of particle i; zero for a fixed particle (infinite mass).
inline KineticEnergy kinetic_energy_of(const ParticleView& p, int i) {
  if (p.inv_mass[i] <= 0.0) return {0.0, 0.0};
  return {0.5 / p.inv_mass[i] * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i]),
          0.5 / p.inv_inertia[i] * (p.wx[i] * p.wx[i] + p.wy[i] * p.wy[i] + p.wz[i] * p.wz[i])};
}

// Potential energy -m g.(x - c) of particle i in the gravity field g, with g_dot_datum = g.c;
// zero for a fixed particle.
inline double gravitational_energy_of(const ParticleView& p, int i, Vec3 g, double g_dot_datum) {
  if (p.inv_mass[i] <= 0.0) return 0.0;
  return (g_dot_datum - dot(g, load3(p.x, p.y, p.z, i))) / p.inv_mass[i];
}

ODEM_DEVICE_END

// sum 1/2 m v^2 and sum 1/2 I w^2 over particles of finite mass.
inline KineticEnergy kinetic_energy(const ParticleView p) {
  const int n = p.n;
  double et = 0.0, er = 0.0;
  ODEM_FOR_CLAUSES(reduction(+ : et, er) firstprivate(p))
  for (int i = 0; i < n; ++i) {
    const KineticEnergy e = kinetic_energy_of(p, i);
    et += e.translational;
    er += e.rotational;
  }
  return {et, er};
}

// The particle of the largest kinetic energy (translational + rotational) and its storage index
// (-1 without particles): the maximum, then the first index that reaches it.
struct LargestKinetic {
  double energy;
  int where;
};

inline LargestKinetic largest_kinetic_energy(const ParticleView p) {
  const int n = p.n;
  if (n == 0) return {0.0, -1};
  double largest = 0.0;
  ODEM_FOR_CLAUSES(reduction(max : largest) firstprivate(p))
  for (int i = 0; i < n; ++i) {
    const KineticEnergy e = kinetic_energy_of(p, i);
    const double k = e.translational + e.rotational;
    largest = k > largest ? k : largest;
  }
  int where = INT_MAX;
  ODEM_FOR_CLAUSES(reduction(min : where) firstprivate(p))
  for (int i = 0; i < n; ++i) {
    const KineticEnergy e = kinetic_energy_of(p, i);
    if (e.translational + e.rotational >= largest && i < where) where = i;
  }
  return {largest, where};
}

// The energy the energy guard watches (host/engine/simulation.cpp), in joules: kinetic, rotational,
// gravitational (-sum m g.(x - c), c the domain corner lowest along g, so >= 0 inside the domain;
// g_dot_datum = g.c) and the elastic energy of the touching contacts, pairs and walls (touching
// flags of the last force evaluation; bonded pairs have none), of the contact law Law
// (contact_elastic_energy, kernels/contact/contact_models.h). The bonds' energy is separate.
struct MechanicalEnergy {
  double kinetic, rotational, gravitational, elastic;
};

template <class Law>
MechanicalEnergy particle_and_contact_energy(
    const ParticleView p, const NeighborView nl, const PairHistoryView h, const uint8_t* touching,
    const Wall* walls, const WallListView wl, const PairParams* params,
    int n_materials, Vec3 g, double g_dot_datum) {
  const int n = p.n;
  double et = 0.0, er = 0.0, eg = 0.0, eu = 0.0;
  ODEM_FOR_CLAUSES(reduction(+ : et, er, eg, eu)
                   firstprivate(p, nl, h, touching, walls, wl, params, g))
  for (int i = 0; i < n; ++i) {
    const KineticEnergy e = kinetic_energy_of(p, i);
    et += e.translational;
    er += e.rotational;
    eg += gravitational_energy_of(p, i, g, g_dot_datum);
    const Vec3 xi = load3(p.x, p.y, p.z, i);
    const double ri = p.radius[i];
    const int row = p.material[i] * n_materials;
    const int near = nl.far_start[0];
    for (int r = 0; r < 2; ++r) {
      for (int s = region_start(nl, r)[i]; s < region_start(nl, r)[i + 1]; ++s) {
        const int c = contact_of_slot(nl, near, s);
        if (c < 0 || !touching[c]) continue;
        const int j = nl.partner[s];
        const double rj = p.radius[j];
        const double overlap = ri + rj - norm(xi - load3(p.x, p.y, p.z, j));
        if (overlap <= 0.0) continue;
        eu += contact_elastic_energy<Law>(overlap, ri * rj / (ri + rj),
                                          reduced_from_inverses(p.inv_mass[i], p.inv_mass[j]),
                                          params[row + p.material[j]],
                                     Vec3{h.shear_x[c], h.shear_y[c], h.shear_z[c]},
                                     Vec3{h.roll_x[c], h.roll_y[c], h.roll_z[c]});
      }
    }
    for (int k = wl.start[i]; k < wl.start[i + 1]; ++k) {
      const Wall& wall = walls[wl.wall[k]];
      double distance;
      Vec3 normal;
      if (!wl.touching[k] || !wall_distance(wall, xi, distance, normal) || distance >= ri)
        continue;
      eu += contact_elastic_energy<Law>(ri - distance, ri, reduced_from_inverses(p.inv_mass[i], 0.0),
                                        params[row + wall.material],
                                   Vec3{wl.shear_x[k], wl.shear_y[k], wl.shear_z[k]},
                                   Vec3{wl.roll_x[k], wl.roll_y[k], wl.roll_z[k]});
    }
  }
  return {et, er, eg, eu};
}

// Elastic energy of the intact bonds (kernels/loops/bonds.h): 1/2 K_n (L - L0)^2 + |F_s|^2 / (2 K_t)
// + |M_t|^2 / (2 K_tor) + |M_b|^2 / (2 K_ben).
inline double bond_elastic_energy(const ParticleView p, const BondView b) {
  const long nb = b.n;
  double e = 0.0;
  ODEM_FOR_CLAUSES(reduction(+ : e) firstprivate(p, b))
  for (long k = 0; k < nb; ++k) {
    if (b.broken[k]) continue;
    const int i = b.i[k], j = b.j[k];
    const double stretch = norm(load3(p.x, p.y, p.z, i) - load3(p.x, p.y, p.z, j)) - b.length0[k];
    const BondConstants& c = b.constants[k];
    const Vec3 fs{b.fs_x[k], b.fs_y[k], b.fs_z[k]}, mt{b.mt_x[k], b.mt_y[k], b.mt_z[k]},
        mb{b.mb_x[k], b.mb_y[k], b.mb_z[k]};
    e += 0.5 * c.k_n * stretch * stretch + 0.5 * dot(fs, fs) / c.k_t +
         0.5 * dot(mt, mt) / c.k_tor + 0.5 * dot(mb, mb) / c.k_ben;
  }
  return e;
}

// Potential energy in the gravity field g: -sum m g.x (J).
inline double gravitational_energy(const ParticleView p, Vec3 g) {
  const int n = p.n;
  double e = 0.0;
  ODEM_FOR_CLAUSES(reduction(+ : e) firstprivate(p, g))
  for (int i = 0; i < n; ++i) e += gravitational_energy_of(p, i, g, 0.0);
  return e;
}

inline long count_nonzero(const uint8_t* flags, long n) {
  long c = 0;
  ODEM_FOR_REDUCE(+ : c, flags)
  for (long k = 0; k < n; ++k) c += flags[k] != 0;
  return c;
}

}  // namespace odem
