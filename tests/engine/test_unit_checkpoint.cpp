// Checkpoint/restart: a run continued from a checkpoint is bitwise identical to one that never
// stopped (same build, same threads), with contact history, bonds, walls and neighbour lists.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "host/scene/case_file.h"
#include "host/common/errors.h"
#include "host/engine/simulation.h"
#include "physics_helpers.h"

namespace {

using namespace odem;

// Sand grains poured onto a floor in a cylinder, and a spinning bonded cluster falling into them.
const char* kCase = R"(
[simulation]
dt = 4e-7
steps = 1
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
[[material]]
name = "projectile"
youngs_modulus = 2e10
poisson_ratio = 0.3
density = 15523
[[pair]]
materials = ["sand", "sand"]
restitution = 0.6
friction = 0.52
rolling_friction = 0.3
[[pair]]
materials = ["sand", "projectile"]
restitution = 0.6
friction = 0.5
rolling_friction = 0.05
[[pair]]
materials = ["projectile", "projectile"]
restitution = 0.56
friction = 0.57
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
count = 120
diameter_mean = 1.0e-3
diameter_std = 0.2e-3
diameter_min = 0.6e-3
diameter_max = 1.4e-3
region = "cylinder"
center = [0.0, 0.0]
radius = 0.005
z_min = 0.0
z_max = 0.008
velocity = [0.0, 0.0, -0.3]
[[agglomerate]]
material = "projectile"
grains = 20
grain_radius = 0.4e-3
diameter = 0.003
center = [0.0, 0.0, 0.012]
velocity = [0.0, 0.0, -1.0]
spin_energy_ratio = 0.5
[bond]
youngs_modulus = 2e10
poisson_ratio = 0.3
radius_ratio = 0.3
damping = 0.5
tensile_strength = 3e6
shear_strength = 3e6
)";

TEST(Checkpoint, RestartContinuesBitwiseIdentically) {
  const SimulationConfig config = load_case_string(kCase, "", "checkpoint_test");
  const std::string path = "/tmp/odem_checkpoint_test_" + std::to_string(getpid()) + ".h5";
  const long first = 50000, second = 50000;  // 40 ms: grains and cluster come to rest in a heap

  Simulation straight(config);
  straight.advance(first + second);

  Simulation interrupted(config);
  interrupted.advance(first);
  interrupted.save_checkpoint(path);

  Simulation resumed(config);
  resumed.load_checkpoint(path);
  EXPECT_EQ(resumed.step(), first);
  resumed.advance(second);
  std::filesystem::remove(path);

  const ParticleState a = straight.download(), b = resumed.download();
  EXPECT_TRUE(test::bitwise_equal(a, b));
  EXPECT_EQ(straight.counters().broken_bonds, resumed.counters().broken_bonds);
  EXPECT_EQ(straight.download_bonds().broken_step, resumed.download_bonds().broken_step);
  // The scene is not trivial: contacts (27 in the heap since pairs are owned by storage index,
  // over 30 before: the heap's shape depends on round-off), wall contacts and several neighbour
  // rebuilds.
  EXPECT_GT(straight.contact_count(), 20);
  EXPECT_GT(straight.wall_contact_count(), 10);
  EXPECT_GT(straight.counters().rebuilds, 5);
}

TEST(Checkpoint, RejectsACheckpointOfAnotherCase) {
  const SimulationConfig config = load_case_string(kCase, "", "checkpoint_test");
  const std::string path = "/tmp/odem_checkpoint_other_" + std::to_string(getpid()) + ".h5";
  SimulationConfig other = config;
  other.particles.radius.pop_back();
  other.particles.position.pop_back();
  other.particles.velocity.pop_back();
  other.particles.angular_velocity.pop_back();
  other.particles.material.pop_back();
  other.particles.flags.pop_back();
  other.bonds.clear();
  Simulation small(other);
  small.save_checkpoint(path);
  Simulation sim(config);
  try {
    sim.load_checkpoint(path);
    ADD_FAILURE() << "loaded a checkpoint of another case";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("belongs to another case"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

TEST(Checkpoint, MissingOrForeignFileIsAnInputError) {
  const SimulationConfig config = load_case_string(kCase, "", "checkpoint_test");
  Simulation sim(config);
  EXPECT_THROW(sim.load_checkpoint("/nonexistent/checkpoint.h5"), InputError);
  const std::string text = "/tmp/odem_checkpoint_text_" + std::to_string(getpid()) + ".h5";
  std::FILE* f = std::fopen(text.c_str(), "w");
  std::fputs("not hdf5\n", f);
  std::fclose(f);
  EXPECT_THROW(sim.load_checkpoint(text), InputError);
  std::filesystem::remove(text);
}

// A checkpoint holds the pair contacts as rows by (owner, partner) global id
// (host/engine/checkpoint_state.h); a row that names no pair of the lists rebuilt from the
// reference positions (here the last row's partner, set to an id beyond the case) is refused.
TEST(Checkpoint, ContactRowOfNoListedPairIsAnInputError) {
  const SimulationConfig config = load_case_string(kCase, "", "checkpoint_test");
  const std::string path = "/tmp/odem_checkpoint_rows_" + std::to_string(getpid()) + ".h5";
  Simulation sim(config);
  sim.advance(20000);
  ASSERT_GT(sim.contact_count(), 0);
  sim.save_checkpoint(path);
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  const hid_t set = H5Dopen2(file, "state/contacts.partner", H5P_DEFAULT);
  ASSERT_GE(set, 0);
  std::vector<uint8_t> bytes(static_cast<std::size_t>(H5Dget_storage_size(set)));
  ASSERT_GE(bytes.size(), sizeof(int64_t));
  ASSERT_GE(H5Dread(set, H5T_NATIVE_UCHAR, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data()), 0);
  const int64_t nobody = static_cast<int64_t>(config.particles.size()) + 7;
  std::memcpy(bytes.data() + bytes.size() - sizeof nobody, &nobody, sizeof nobody);
  ASSERT_GE(H5Dwrite(set, H5T_NATIVE_UCHAR, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data()), 0);
  H5Dclose(set);
  H5Fclose(file);
  Simulation resumed(config);
  try {
    resumed.load_checkpoint(path);
    ADD_FAILURE() << "loaded a contact row of no pair";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("1 of its"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("pair contacts belong to no pair"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

}  // namespace
