// The case-file reader's messages (host/scene/case_file.cpp, host/scene/case_toml.h): every bad
// case names the file, line and dotted key; malformed particle files, missing case files, bad
// --set overrides and a packing region above a prepared bed's cut.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "case_file_text.h"
#include "host/common/errors.h"
#include "host/scene/case_file.h"

namespace odem {
namespace {

namespace fs = std::filesystem;

struct BadCase {
  const char* what;
  std::string text;
  std::vector<std::string> expected;  // substrings of the message
};
// Long: a data table, one entry per bad case (what, text, expected message parts); splitting it
// would only scatter the cases.
std::vector<BadCase> bad_cases() {
  const std::string missing_file =
      with(kInlineParticles + kInlineVelocity, "file = \"nope.txt\"\n");
  return {
      {"syntax error", with("dt = 1e-7", "dt = "), {"case.toml:3:", "TOML syntax error"}},
      {"duplicate key", with("dt = 1e-7", "dt = 1e-7\ndt = 2e-7"), {"case.toml:4:", "syntax"}},
      {"misspelt key",
       with("dt = 1e-7", "dtt = 1e-7"),
       {"case.toml:3:1: simulation.dtt: unknown key; did you mean 'dt'?"}},
      {"misspelt table",
       with("[output]", "[outptu]"),
       {"outptu: unknown table; did you mean 'output'?"}},
      {"first unknown key in file order",
       with("dt = 1e-7", "zeta = 1\nalpha = 2\ndt = 1e-7"),
       {"case.toml:3:1: simulation.zeta: unknown key"}},
      {"unknown key without near match",
       with("density = 2600.0", "density = 2600.0\ncolour = 3"),
       {"case.toml:16:1: material[0].colour: unknown key (allowed here: 'name'"}},
      {"misspelt top-level array",
       with("[[wall]]\ntype = \"plane\"", "[[walls]]\ntype = \"plane\""),
       {"walls: unknown table; did you mean 'wall'?"}},
      {"number given as string",
       with("dt = 1e-7", "dt = \"1e-7\""),
       {"case.toml:3:1: simulation.dt: expected a number, got a string"}},
      {"vector too short",
       with("gravity = [0.0, 0.0, -9.81]", "gravity = [0.0, -9.81]"),
       {"case.toml:5:1: simulation.gravity = [0, -9.81]: expected an array of 3 numbers, got 2"}},
      {"steps not an integer",
       with("end_time = 1e-3", "steps = 1e4"),
       {"simulation.steps: expected an integer, got a floating-point number"}},
      {"end_time and steps",
       with("end_time = 1e-3", "end_time = 1e-3\nsteps = 10"),
       {"case.toml:5:1: simulation.steps = 10: give either end_time or steps, not both"}},
      {"neither end_time nor steps",
       with("end_time = 1e-3\n", ""),
       {"simulation: missing 'end_time' or 'steps'"}},
      {"missing dt",
       with("dt = 1e-7\n", ""),
       {"case.toml:2:", "simulation: missing required key 'dt'"}},
      {"dt <= 0", with("dt = 1e-7", "dt = -1e-7"), {"simulation.dt = -1e-7: must be > 0"}},
      {"end_time <= 0",
       with("end_time = 1e-3", "end_time = 0.0"),
       {"simulation.end_time = 0: must be > 0"}},
      {"steps <= 0", with("end_time = 1e-3", "steps = 0"), {"simulation.steps = 0: must be >= 1"}},
      {"negative skin",
       with("dt = 1e-7", "dt = 1e-7\nskin = -1e-3"),
       {"simulation.skin = -0.001: must be >= 0"}},
      {"negative contact pool",
       with("dt = 1e-7", "dt = 1e-7\ncontact_pool = -0.5"),
       {"simulation.contact_pool = -0.5: must be >= 0"}},
      {"infinite dt", with("dt = 1e-7", "dt = inf"), {"simulation.dt = inf: must be finite"}},
      {"strict not a boolean",
       with("dt = 1e-7", "dt = 1e-7\nstrict = \"yes\""),
       {"simulation.strict: expected a boolean"}},
      {"domain max below min",
       with("max = [0.1, 0.1, 0.2]", "max = [0.1, -0.2, 0.2]"),
       {"case.toml:8:1: domain.max = [0.1, -0.2, 0.2]: must be greater than domain.min"}},
      {"missing domain",
       with("[domain]\nmin = [-0.1, -0.1, 0.0]\nmax = [0.1, 0.1, 0.2]\n", ""),
       {"missing required table [domain]"}},
      {"unknown rolling model",
       with("rolling = \"epsd2\"", "rolling = \"epds2\""),
       {"case.toml:10:1: contact.rolling = \"epds2\": unknown value; did you mean 'epsd2'?"}},
      {"unknown normal model",
       with("rolling = \"epsd2\"", "normal = \"hook\"\nrolling = \"epsd2\""),
       {"case.toml:10:1: contact.normal = \"hook\": unknown value; did you mean 'hooke'?"}},
      {"normal model far from every choice",
       with("rolling = \"epsd2\"", "normal = \"linear\"\nrolling = \"epsd2\""),
       {"contact.normal = \"linear\": unknown value (expected one of: 'hertz', 'hooke')"}},
      {"unknown history update",
       with("rolling = \"epsd2\"", "rolling = \"epsd2\"\nhistory_update = \"lammps\""),
       {"contact.history_update = \"lammps\": unknown value (expected one of: 'liggghts', "
        "'objective')"}},
      {"history reset misspelt",
       with("rolling = \"epsd2\"", "rolling = \"epsd2\"\nhistory_reset = \"at_rebuilt\""),
       {"contact.history_reset = \"at_rebuilt\": unknown value; did you mean 'at_rebuild'?"}},
      {"hooke without its characteristic velocity",
       with("rolling = \"epsd2\"", "normal = \"hooke\"\nrolling = \"epsd2\""),
       {"contact: missing required key 'characteristic_velocity' (contact.normal is \"hooke\")"}},
      {"hooke's characteristic velocity below LIGGGHTS' 1e-2 m/s",
       with("rolling = \"epsd2\"",
            "normal = \"hooke\"\ncharacteristic_velocity = 0.001\nrolling = \"epsd2\""),
       {"contact.characteristic_velocity = 0.001: must be >= 0.01"}},
      {"characteristic velocity with hertz",
       with("rolling = \"epsd2\"", "characteristic_velocity = 1.0\nrolling = \"epsd2\""),
       {"contact.characteristic_velocity = 1: applies only to contact.normal = \"hooke\""}},
      {"epsd3 without its rolling stiffness",
       with("rolling = \"epsd2\"", "rolling = \"epsd3\""),
       {"contact: missing required key 'rolling_stiffness' (contact.rolling is \"epsd3\")"}},
      {"epsd3's rolling stiffness below LIGGGHTS' 1",
       with("rolling = \"epsd2\"", "rolling = \"epsd3\"\nrolling_stiffness = 0.5"),
       {"contact.rolling_stiffness = 0.5: must be >= 1"}},
      {"rolling stiffness with epsd2",
       with("rolling = \"epsd2\"", "rolling = \"epsd2\"\nrolling_stiffness = 2.0"),
       {"contact.rolling_stiffness = 2: applies only to contact.rolling = \"epsd3\""}},
      {"epsd3 without the pair's rolling viscous damping",
       with("rolling = \"epsd2\"", "rolling = \"epsd3\"\nrolling_stiffness = 2.0"),
       {"pair[0]: missing required key 'rolling_viscous_damping' (contact.rolling is \"epsd3\")"}},
      {"rolling viscous damping with epsd2",
       with("rolling_friction = 0.3\n", "rolling_friction = 0.3\nrolling_viscous_damping = 0.1\n"),
       {"pair[0].rolling_viscous_damping = 0.1: applies only to contact.rolling = \"epsd3\""}},
      {"Young's modulus <= 0",
       with("youngs_modulus = 1e8", "youngs_modulus = 0"),
       {"case.toml:13:1: material[0].youngs_modulus = 0: must be > 0"}},
      {"Poisson ratio 0.5",
       with("poisson_ratio = 0.3\ndensity = 2600.0", "poisson_ratio = 0.5\ndensity = 2600.0"),
       {"case.toml:14:1: material[0].poisson_ratio = 0.5: must be in [0, 0.5)"}},
      {"negative Poisson ratio",
       with("poisson_ratio = 0.3\ndensity = 7800.0", "poisson_ratio = -0.1\ndensity = 7800.0"),
       {"case.toml:19:1: material[1].poisson_ratio = -0.1: must be in [0, 0.5)"}},
      {"density <= 0",
       with("density = 7800.0", "density = -1.0"),
       {"case.toml:20:1: material[1].density = -1: must be > 0"}},
      {"missing material key",
       with("density = 7800.0\n", ""),
       {"case.toml:16:1: material[1]: missing required key 'density'"}},
      {"duplicate material",
       with("name = \"steel\"", "name = \"sand\""),
       {"case.toml:17:1: material[1].name = \"sand\": duplicate material name"}},
      {"section as an array of tables",
       with("[simulation]", "[[simulation]]"),
       {"case.toml:2:", "simulation: expected a table, got an array"}},
      {"pair names an unknown material",
       with("[\"sand\", \"steel\"]", "[\"sand\", \"steal\"]"),
       {"case.toml:27:",
        "pair[1].materials[1] = \"steal\": unknown material; did you mean 'steel'?"}},
      {"pair with one material",
       with("[\"sand\", \"steel\"]", "[\"sand\"]"),
       {"pair[1].materials = [\"sand\"]: expected an array of 2 material names, got 1"}},
      {"duplicate pair",
       with("[\"sand\", \"steel\"]", "[\"sand\", \"sand\"]"),
       {"case.toml:27:1: pair[1].materials", "duplicate pair (already given by pair[0])"}},
      {"missing pair",
       with("[[pair]]\nmaterials = [\"sand\", \"steel\"]\n"
            "restitution = 0.5\nfriction = 0.4\nrolling_friction = 0.2\n",
            ""),
       {"case.toml: missing [[pair]] with materials = [\"sand\", \"steel\"]", "walls"}},
      {"restitution 0",
       with("restitution = 0.6", "restitution = 0.0"),
       {"case.toml:23:1: pair[0].restitution = 0: must be in (0, 1]"}},
      {"restitution above 1",
       with("restitution = 0.6", "restitution = 1.5"),
       {"must be in (0, 1]"}},
      {"negative friction",
       with("friction = 0.52", "friction = -0.1"),
       {"pair[0].friction = -0.1: must be >= 0"}},
      {"negative rolling friction",
       with("rolling_friction = 0.3", "rolling_friction = -0.3"),
       {"pair[0].rolling_friction = -0.3: must be >= 0"}},
      {"rolling friction needed by the rolling model",
       with("rolling_friction = 0.3\n", ""),
       {"case.toml:21:1: pair[0]: missing required key 'rolling_friction'", "contact.rolling"}},
      {"zero wall normal",
       with("normal = [0.0, 0.0, 2.0]", "normal = [0.0, 0.0, 0.0]"),
       {"case.toml:34:1: wall[0].normal = [0, 0, 0]: must not be the zero vector"}},
      {"unknown wall type",
       with("type = \"plane\"", "type = \"sphere\""),
       {"wall[0].type = \"sphere\": unknown value", "'plane', 'cylinder'"}},
      {"plane wall with a radius",
       with("material = \"steel\"\n[[wall]]", "material = \"steel\"\nradius = 1.0\n[[wall]]"),
       {"wall[0].radius = 1: not used by a plane wall"}},
      {"cylinder radius <= 0",
       with("radius = 0.08", "radius = 0.0"),
       {"case.toml:39:1: wall[1].radius = 0: must be > 0"}},
      {"cylinder z_min >= z_max",
       with("z_max = 0.15", "z_max = 0.15\nz_min = 0.15"),
       {"wall[1].z_max = 0.15: z_min must be < z_max"}},
      {"cylinder center needs 2 numbers",
       with("center = [0.0, 0.0]", "center = [0.0, 0.0, 0.0]"),
       {"wall[1].center", "expected an array of 2 numbers, got 3"}},
      {"wall of an unknown material",
       with("z_max = 0.15", "z_max = 0.15\nmaterial = \"x\"",
            with("radius = 0.08\nmaterial = \"steel\"", "radius = 0.08")),
       {"wall[1].material = \"x\": unknown material (defined materials: 'sand', 'steel')"}},
      {"negative particle radius",
       with("radius = [0.01]", "radius = [-0.01]"),
       {"case.toml:44:11: particles[0].radius[0] = -0.01: must be > 0"}},
      {"radius count mismatch",
       with("radius = [0.01]", "radius = [0.01, 0.02]"),
       {"particles[0].radius = [0.01, 0.02]: has 2 entries; expected 3 (one per particle) or 1"}},
      {"velocity count mismatch",
       with("velocity = [[0.0, 0.0, -0.2]]", "velocity = [[0.0, 0.0, -0.2], [0.0, 0.0, 0.0]]"),
       {"particles[0].velocity", "has 2 entries; expected 3"}},
      {"position of 2 numbers",
       with("[[0.0, 0.0, 0.05], [0.03,", "[[0.0, 0.05], [0.03,"),
       {"particles[0].position[0] = [0, 0.05]: expected an array of 3 numbers, got 2"}},
      {"unknown particle material",
       with("material = \"sand\"\nradius", "material = \"snad\"\nradius"),
       {"particles[0].material = \"snad\": unknown material; did you mean 'sand'?"}},
      {"particle outside the domain",
       with("[0.03, 0.0, 0.05]", "[0.03, 0.0, 0.5]"),
       {"case.toml:45:", "particles[0].position[1]",
        "particle 1 at (0.03, 0, 0.5) is outside the domain"}},
      {"particle overlaps the floor",
       with("[0.0, 0.03, 0.05]", "[0.0, 0.03, 0.005]"),
       {"particle 2 at (0, 0.03, 0.005) with radius 0.01 overlaps wall 0 (plane)"}},
      {"particle overlaps the cylinder",
       with("[0.03, 0.0, 0.05]", "[0.075, 0.0, 0.05]"),
       {"particle 1 at (0.075, 0, 0.05) with radius 0.01 overlaps wall 1 (cylinder)"}},
      {"missing particle file",
       missing_file,
       {"case.toml:44:1: particles[0].file = \"nope.txt\": file not found: " + kCasesDir +
        "/nope.txt"}},
      {"file together with positions",
       with("radius = [0.01]", "file = \"bed.txt\"\nradius = [0.01]"),
       {"particles[0].position", "not allowed together with 'file'"}},
      {"no positions",
       with("position = [[0.0, 0.0, 0.05], [0.03, 0.0, 0.05], [0.0, 0.03, 0.05]]\n", ""),
       {"particles[0]: missing required key 'position' (or give 'file')"}},
      {"track id that does not exist",
       with("track = [0, 2]", "track = [0, 3]"),
       {"case.toml:50:",
        "output.track[1] = 3: no particle with this id (the case has 3 particles"}},
      {"negative track id",
       with("track = [0, 2]", "track = [-1]"),
       {"output.track[0] = -1: must be >= 0"}},
      {"track_every < 1",
       with("track_every = 10", "track_every = 0"),
       {"output.track_every = 0: must be >= 1"}},
      {"negative snapshot_every",
       with("snapshot_every = 1e-4", "snapshot_every = -1e-4"),
       {"output.snapshot_every = -0.0001: must be >= 0"}},
      {"empty output dir",
       with("dir = \"out\"", "dir = \"\""),
       {"output.dir = \"\": must not be empty"}},
      {"no particles",
       with("[[particles]]\nmaterial = \"sand\"\n" + kInlineParticles + kInlineVelocity, "",
            with("track = [0, 2]", "track = []")),
       {"case.toml: at least one [[particles]] block is required"}},
  };
}

TEST(CaseFile, BadCasesNameFileLineAndKey) {
  const std::vector<BadCase> cases = bad_cases();
  ASSERT_GE(cases.size(), 30u);
  for (const BadCase& bad : cases) {
    const std::string message = error_of(bad.text, {}, kCasesDir);
    EXPECT_FALSE(message.empty()) << bad.what << ": loaded without error";
    for (const std::string& part : bad.expected)
      EXPECT_NE(message.find(part), std::string::npos)
          << bad.what << ":\n  message:  " << message << "\n  expected: " << part;
  }
}

TEST(CaseFile, MalformedParticleFileLineIsNamed) {
  const std::string text = with(kInlineParticles, "file = \"bad_bed.txt\"\n");
  const std::string message = error_of(text, {}, kCasesDir);
  EXPECT_NE(message.find("particles[0].file = \"bad_bed.txt\""), std::string::npos) << message;
  EXPECT_NE(message.find(kCasesDir + "/bad_bed.txt:4: expected 4 numbers 'x y z radius', got 3"),
            std::string::npos)
      << message;
}

TEST(CaseFile, MissingCaseFile) {
  try {
    load_case_file(kCasesDir + "/no_such_case.toml");
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_case.toml"), std::string::npos);
  }
}

TEST(CaseFile, BadOverrides) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"simulation.foo.bar=1", "--set simulation.foo.bar=1: 'simulation.foo' does not exist"},
      {"particles.5.velocity=[[0,0,1]]", "'particles.5' does not exist"},
      {"domain.min.7=1", "'domain.min.7' does not exist"},
      {"simulation.dt=abc", "--set simulation.dt=abc: malformed value 'abc'"},
      {"output.dir=x", "strings need quotes"},
      {"simulation.dt", "--set simulation.dt: expected key.path=value"},
      {"simulation..dt=1", "malformed key path"},
      {"simulation.dt=-1", "--set simulation.dt=-1: simulation.dt = -1: must be > 0"},
      {"simulation.dtt=1",
       "--set simulation.dtt=1: simulation.dtt: unknown key; did you mean 'dt'?"},
      {"particles.0.velocity=[[0,0]]", "particles[0].velocity[0] = [0, 0]: expected an array of 3"},
  };
  for (const auto& [assignment, expected] : cases) {
    const std::string message = error_of(kBase, {assignment});
    EXPECT_NE(message.find(expected), std::string::npos)
        << assignment << ":\n  message:  " << message << "\n  expected: " << expected;
  }
}

// The packing region of the crater analysis must lie inside the prepared bed: refused before the
// bed is prepared (no bed is poured here: the demo's cut is at 7 mm).
TEST(CaseFile, PackingRegionAboveTheCutIsRefusedBeforePreparation) {
  const std::string demo = std::string(ODEM_SOURCE_DIR) + "/cases/crater/demo.toml";
  std::string message;
  try {
    load_case_file(demo, {"analysis.bottom_height=0.007", "prepare.bed_file=\"no_such_bed.h5\""});
  } catch (const InputError& e) {
    message = e.what();
  }
  EXPECT_NE(message.find("analysis.bottom_height = 0.007: must be below the bed's surface, "
                         "prepare.cut_height = 0.007 m"),
            std::string::npos)
      << message;
  EXPECT_FALSE(fs::exists(std::string(ODEM_SOURCE_DIR) + "/cases/crater/no_such_bed.h5"));
}

}  // namespace
}  // namespace odem
