// The case text the case-file tests start from (tests/scene/test_unit_case_file.cpp,
// tests/scene/test_unit_case_file_errors.cpp) and how they load it.
#pragma once
#include <stdexcept>
#include <string>
#include <vector>

#include "host/common/errors.h"
#include "host/scene/case_file.h"

namespace odem {

inline const std::string kCasesDir = std::string(ODEM_SOURCE_DIR) + "/tests/data/cases";

// A valid case; the bad cases below each change one thing. Line numbers matter to the messages.
inline const std::string kBase = R"(name = "base"
[simulation]
dt = 1e-7
end_time = 1e-3
gravity = [0.0, 0.0, -9.81]
[domain]
min = [-0.1, -0.1, 0.0]
max = [0.1, 0.1, 0.2]
[contact]
rolling = "epsd2"
[[material]]
name = "sand"
youngs_modulus = 1e8
poisson_ratio = 0.3
density = 2600.0
[[material]]
name = "steel"
youngs_modulus = 2e11
poisson_ratio = 0.3
density = 7800.0
[[pair]]
materials = ["sand", "sand"]
restitution = 0.6
friction = 0.52
rolling_friction = 0.3
[[pair]]
materials = ["sand", "steel"]
restitution = 0.5
friction = 0.4
rolling_friction = 0.2
[[wall]]
type = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 2.0]
material = "steel"
[[wall]]
type = "cylinder"
center = [0.0, 0.0]
radius = 0.08
material = "steel"
z_max = 0.15
[[particles]]
material = "sand"
radius = [0.01]
position = [[0.0, 0.0, 0.05], [0.03, 0.0, 0.05], [0.0, 0.03, 0.05]]
velocity = [[0.0, 0.0, -0.2]]
[output]
dir = "out"
snapshot_every = 1e-4
track = [0, 2]
track_every = 10
progress_every = 0.5
)";

// The lines of kBase that give the particles inline, and their velocity.
inline const std::string kInlineParticles =
    "radius = [0.01]\n"
    "position = [[0.0, 0.0, 0.05], [0.03, 0.0, 0.05], [0.0, 0.03, 0.05]]\n";
inline const std::string kInlineVelocity = "velocity = [[0.0, 0.0, -0.2]]\n";

// kBase with `from` (which must occur exactly once) replaced by `to`.
inline std::string with(const std::string& from, const std::string& to, std::string text = kBase) {
  const std::size_t at = text.find(from);
  if (at == std::string::npos || text.find(from, at + 1) != std::string::npos)
    throw std::logic_error("test setup: '" + from + "' must occur exactly once");
  return text.replace(at, from.size(), to);
}

inline SimulationConfig load(const std::string& text, const std::vector<std::string>& overrides = {}) {
  return load_case_string(text, "", "case.toml", overrides);
}

// The InputError message of loading `text`, or "" if it loads.
inline std::string error_of(const std::string& text, const std::vector<std::string>& overrides = {},
                     const std::string& base_dir = "") {
  try {
    load_case_string(text, base_dir, "case.toml", overrides);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace odem
