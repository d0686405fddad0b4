// A host copy of the particle state, always in global-id order (sorting on the device permutes
// storage; everything the host writes or analyses is in id order).
#pragma once
#include <cstdint>
#include <vector>

#include "kernels/core/vec3.h"

namespace odem {

struct ParticleState {
  std::vector<int64_t> id;
  std::vector<Vec3> position, velocity, angular_velocity, force, torque;
  std::vector<double> radius;
  std::vector<int32_t> material;
  std::vector<int32_t> flags;
  std::size_t size() const { return id.size(); }
  void resize(std::size_t n) {
    id.resize(n);
    position.resize(n);
    velocity.resize(n);
    angular_velocity.resize(n);
    force.resize(n);
    torque.resize(n);
    radius.resize(n);
    material.resize(n);
    flags.resize(n);
  }
};

// Bonds between particles (global ids), in the order of the case's bond list.
struct BondState {
  std::vector<int64_t> a, b;
  std::vector<int64_t> broken_step;  // step at which the bond broke, -1 while intact
  std::size_t size() const { return a.size(); }
  std::size_t broken() const {
    std::size_t c = 0;
    for (int64_t s : broken_step) c += s >= 0;
    return c;
  }
};

}  // namespace odem
