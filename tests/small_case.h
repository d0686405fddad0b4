// A small complete case as TOML text, for the tests that run odem on a case of their own.
#pragma once
#include <string>

namespace odem::test {

// Two grains on a floor; 400 steps, a checkpoint every 100. `extra` is appended.
inline std::string small_case(const std::string& extra = "") {
  return R"(
[simulation]
dt = 1e-6
steps = 400
[domain]
min = [-0.1, -0.1, 0.0]
max = [0.1, 0.1, 0.2]
[[material]]
name = "glass"
youngs_modulus = 6.3e10
poisson_ratio = 0.24
density = 2500.0
[[pair]]
materials = ["glass", "glass"]
restitution = 0.9
friction = 0.3
[[wall]]
type = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
material = "glass"
[[particles]]
material = "glass"
radius = 0.005
position = [[0.0, 0.0, 0.006], [0.02, 0.0, 0.006]]
[output]
checkpoint_every = 1e-4
)" + extra;
}

}  // namespace odem::test
