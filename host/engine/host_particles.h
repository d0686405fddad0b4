// A host copy of particle records, every array of ParticleArrays (kernels/core/particles.h), for
// the moves between MPI ranks (rank_exchange.h): downloaded, picked by record, packed into
// doubles for MPI (24 per particle: the 21 double fields, then material, flags and global id,
// each exact in a double), unpacked and uploaded.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "kernels/core/particles.h"

namespace odem {

struct HostParticles {
  static constexpr int kPacked = kDoubleFields + 3;  // doubles per packed particle
  std::array<std::vector<double>, kDoubleFields> field;
  std::vector<int32_t> material, flags;
  std::vector<int64_t> gid;

  int size() const { return static_cast<int>(gid.size()); }

  static HostParticles download(ParticleArrays& p) {
    HostParticles h;
    const int n = p.size();
    for (int k = 0; k < kDoubleFields; ++k) {
      h.field[k].resize(n);
      p.field(k).download(h.field[k].data(), n);
    }
    h.material.resize(n);
    h.flags.resize(n);
    h.gid.resize(n);
    p.material().download(h.material.data(), n);
    p.flags().download(h.flags.data(), n);
    p.gid().download(h.gid.data(), n);
    return h;
  }

  void upload(ParticleArrays& p) const {
    const int n = size();
    p.resize(n);
    for (int k = 0; k < kDoubleFields; ++k) p.field(k).upload(field[k].data(), n);
    p.material().upload(material.data(), n);
    p.flags().upload(flags.data(), n);
    p.gid().upload(gid.data(), n);
  }

  // Record i of `from`, appended, with `flags_now` as its flags.
  void append(const HostParticles& from, int i, int32_t flags_now) {
    for (int k = 0; k < kDoubleFields; ++k) field[k].push_back(from.field[k][i]);
    material.push_back(from.material[i]);
    flags.push_back(flags_now);
    gid.push_back(from.gid[i]);
  }

  void pack(int i, std::vector<double>& out) const {
    for (int k = 0; k < kDoubleFields; ++k) out.push_back(field[k][i]);
    out.push_back(static_cast<double>(material[i]));
    out.push_back(static_cast<double>(flags[i]));
    out.push_back(static_cast<double>(gid[i]));
  }

  // The particle packed at `in`, appended, with kFlagGhost set or cleared.
  void append_packed(const double* in, bool ghost) {
    for (int k = 0; k < kDoubleFields; ++k) field[k].push_back(in[k]);
    material.push_back(static_cast<int32_t>(in[kDoubleFields]));
    const int32_t f = static_cast<int32_t>(in[kDoubleFields + 1]) & ~kFlagGhost;
    flags.push_back(ghost ? f | kFlagGhost : f);
    gid.push_back(static_cast<int64_t>(in[kDoubleFields + 2]));
  }
};

}  // namespace odem
