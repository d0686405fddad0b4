// Particle state in structure-of-arrays layout, resident on the execution device.
//
// Storage order is not identity: particles are re-sorted by neighbour cell at every neighbour
// rebuild, so `gid` (the global id from the case file, stable for the whole run) travels with
// each particle. The host only ever sees the state through download() in output/diagnostics.
#pragma once
#include <cstdint>
#include <string>

#include "kernels/core/device_array.h"
#include "kernels/core/particle_flags.h"
#include "kernels/core/vec3.h"

namespace odem {

// What the kernels see: plain device pointers, passed by value into target regions.
struct ParticleView {
  int n;
  double *x, *y, *z;           // position (m)
  double *vx, *vy, *vz;        // velocity (m/s)
  double *wx, *wy, *wz;        // angular velocity (rad/s)
  double *fx, *fy, *fz;        // force (N)
  double *tx, *ty, *tz;        // torque (N m)
  double *radius;              // (m)
  double *inv_mass;            // 1/m (1/kg)
  double *inv_inertia;         // 1/I, I = 2/5 m r^2 for solid spheres
  double *x_ref, *y_ref, *z_ref;  // position at the last neighbour build
  int32_t* material;           // material index
  int32_t* flags;              // ParticleFlag bits
  int64_t* gid;                // global particle id
};

inline Vec3 load3(const double* x, const double* y, const double* z, int i) {
  return Vec3{x[i], y[i], z[i]};
}
inline void store3(double* x, double* y, double* z, int i, Vec3 v) {
  x[i] = v.x; y[i] = v.y; z[i] = v.z;
}

// Index of each double field in ParticleArrays::field(), in the order of ParticleView.
enum ParticleField : int {
  kPosX, kPosY, kPosZ, kVelX, kVelY, kVelZ, kOmegaX, kOmegaY, kOmegaZ,
  kForceX, kForceY, kForceZ, kTorqueX, kTorqueY, kTorqueZ,
  kRadius, kInvMass, kInvInertia, kRefX, kRefY, kRefZ, kDoubleFields
};

class ParticleArrays {
 public:
  // Shrinking keeps the first n particles (the removed ones are at the end after a sort).
  void resize(int n) {
    n_ = n;
    for (auto& a : doubles_) a.resize(n);
    material_.resize(n);
    flags_.resize(n);
    gid_.resize(n);
  }
  int size() const { return n_; }
  ParticleView view() {
    ParticleView v;
    v.n = n_;
    double** fields[kDoubleFields] = {&v.x,  &v.y,  &v.z,  &v.vx, &v.vy, &v.vz, &v.wx,
                                      &v.wy, &v.wz, &v.fx, &v.fy, &v.fz, &v.tx, &v.ty,
                                      &v.tz, &v.radius, &v.inv_mass, &v.inv_inertia,
                                      &v.x_ref, &v.y_ref, &v.z_ref};
    for (int k = 0; k < kDoubleFields; ++k) *fields[k] = doubles_[k].data();
    v.material = material_.data();
    v.flags = flags_.data();
    v.gid = gid_.data();
    return v;
  }
  DeviceArray<double>& field(int k) { return doubles_[k]; }
  DeviceArray<int32_t>& material() { return material_; }
  DeviceArray<int32_t>& flags() { return flags_; }
  DeviceArray<int64_t>& gid() { return gid_; }
  // Every array with a stable name (checkpoints): f(name, array).
  template <class F>
  void for_each_array(F&& f) {
    for (int k = 0; k < kDoubleFields; ++k) f("particles." + std::to_string(k), doubles_[k]);
    f("particles.material", material_);
    f("particles.flags", flags_);
    f("particles.gid", gid_);
  }
  // After arrays were replaced (checkpoint): the particle count follows their size.
  void adopt_sizes() { n_ = static_cast<int>(gid_.size()); }
  std::size_t bytes() const {
    std::size_t b = material_.bytes() + flags_.bytes() + gid_.bytes();
    for (auto& a : doubles_) b += a.bytes();
    return b;
  }

 private:
  int n_ = 0;
  DeviceArray<double> doubles_[kDoubleFields];
  DeviceArray<int32_t> material_, flags_;
  DeviceArray<int64_t> gid_;
};

}  // namespace odem
