// Copies the state of a few particles, named by global id, into a small packed buffer so the host
// can download it without copying the whole state (tracked particles in timeseries.csv).
#pragma once
#include <cstdint>

#include "kernels/core/particles.h"

namespace odem {

constexpr int kTrackedValues = 16;  // x v w f t (3 each) and radius

// index_of_gid[gid] = storage index, refreshed after every re-sort.
inline void index_particles_by_gid(const ParticleView p, int32_t* index_of_gid) {
  const int n = p.n;
  ODEM_FOR(p, index_of_gid)
  for (int i = 0; i < n; ++i) index_of_gid[p.gid[i]] = i;
}

inline void gather_tracked(const ParticleView p, const int32_t* index_of_gid, const int64_t* ids,
                           int count, double* packed) {
  ODEM_FOR(p, index_of_gid, ids, packed)
  for (int k = 0; k < count; ++k) {
    const int i = index_of_gid[ids[k]];
    double* o = packed + static_cast<long>(k) * kTrackedValues;
    const double v[kTrackedValues] = {p.x[i],  p.y[i],  p.z[i],  p.vx[i], p.vy[i], p.vz[i],
                                      p.wx[i], p.wy[i], p.wz[i], p.fx[i], p.fy[i], p.fz[i],
                                      p.tx[i], p.ty[i], p.tz[i], p.radius[i]};
    for (int c = 0; c < kTrackedValues; ++c) o[c] = v[c];
  }
}

}  // namespace odem
