// A small bonded impact with the crater analysis, as TOML text: 60 grains in a 5-mm cylinder and a
// 12-grain bonded projectile above them falling at 1 m/s. 5000 steps of 72 particles: well under a
// second. The campaign test sets the projectile's velocity, spin and bond strengths; the install
// test draws its figures.
#pragma once

namespace odem::test {

inline const char* small_crater_case() {
  return R"(name = "campaign_test"
[simulation]
dt = 1e-6
steps = 5000
[domain]
min = [-0.006, -0.006, -0.001]
max = [0.006, 0.006, 0.03]
[contact]
rolling = "epsd2"
[[material]]
name = "sand"
youngs_modulus = 1e8
poisson_ratio = 0.3
density = 2600
[[pair]]
materials = ["sand", "sand"]
restitution = 0.6
friction = 0.52
rolling_friction = 0.3
[[wall]]
type = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
material = "sand"
[[wall]]
type = "cylinder"
center = [0.0, 0.0]
radius = 0.005
material = "sand"
[[random_grains]]
material = "sand"
count = 60
diameter_mean = 1.0e-3
region = "cylinder"
center = [0.0, 0.0]
radius = 0.005
z_min = 0.0
z_max = 0.003
[[agglomerate]]
material = "sand"
grains = 12
grain_radius = 0.4e-3
diameter = 0.0028
center = [0.0, 0.0, 0.0045]
velocity = [0.0, 0.0, -1.0]
[bond]
youngs_modulus = 1e8
poisson_ratio = 0.3
radius_ratio = 0.5
damping = 0.5
tensile_strength = 1e6
shear_strength = 1e6
[output]
track_every = 100
[analysis]
crater = true
container_radius = 0.005
)";
}

}  // namespace odem::test
