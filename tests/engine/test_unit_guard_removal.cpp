// simulation.outside_domain = "delete" (host/engine/simulation.cpp, kernels/neighbor/cell_sort.h): a particle
// whose centre leaves the domain is removed for good at the next neighbour rebuild (the cell sort
// puts it in an extra last bin and the live count shrinks), its bonds break, and everything else
// goes on exactly as if it had never been there: contact histories (tangential and rolling
// springs of pairs and walls), neighbour lists, bonds by global id, tracked output, checkpoints.
// A non-finite state stops the run whatever the option (a non-finite start is an input error).
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "host/run/run_driver.h"
#include "host/engine/simulation.h"
#include "kernels/core/particles.h"
#include "physics_helpers.h"

namespace {

using namespace odem;
using namespace odem::test;
namespace fs = std::filesystem;

// 125 frictional grains (EPSD2 rolling, e = 0.5) squeezed into a packing that relaxes under
// gravity in an open box (floor and four sides, 12 mm wide), and, when `with_shot`, one more
// grain of global id 60 (in the middle of the others' ids) 5 mm above them moving up at 2 m/s: it
// leaves the open top and the domain after ~1500 steps without touching anything. It is no larger
// than the largest bed grain, which sets the skin and the cell size.
constexpr int64_t kShotId = 60;

SimulationConfig open_box(bool with_shot) {
  SimulationConfig c = empty_scene(5e-6, {-0.01, -0.01, -0.01}, {0.022, 0.022, 0.03},
                                   {0, 0, -9.81}, RollingModel::epsd2);
  const int sand = add_material(c, {"sand", 1e7, 0.3, 2500});
  set_contact(c, sand, sand, {0.5, 0.5, 0.2});
  add_plane(c, {0, 0, 0}, {1, 0, 0}, sand);
  add_plane(c, {0.012, 0, 0}, {-1, 0, 0}, sand);
  add_plane(c, {0, 0, 0}, {0, 1, 0}, sand);
  add_plane(c, {0, 0.012, 0}, {0, -1, 0}, sand);
  add_plane(c, {0, 0, 0}, {0, 0, 1}, sand);
  ParticleSpec bed;
  add_dense_packing(bed, sand, 5, 5, 5, 2.0e-3, {1.2e-3, 1.2e-3, 1.2e-3}, 0.1e-3, 0.9e-3, 1.0e-3,
                    0.02e-3, 0.01, 3);
  for (std::size_t i = 0; i < bed.size(); ++i) {
    if (with_shot && static_cast<int64_t>(i) == kShotId)
      c.particles.add(sand, 0.9e-3, {0.006, 0.006, 0.016}, {0, 0, 2.0});
    c.particles.add(sand, bed.radius[i], bed.position[i]);
  }
  c.outside_domain = OutsideDomain::remove;
  c.max_start_overlap = 0.15;  // the packing starts squeezed: overlaps up to ~9 % of r
  return c;
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

// Every per-particle value bitwise, particle by particle in id order (the ids themselves differ:
// the run with the shot grain numbers the bed grains after it one higher).
void expect_same_particles(const ParticleState& a, const ParticleState& b) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_TRUE(same_bits(a.position, b.position));
  EXPECT_TRUE(same_bits(a.velocity, b.velocity));
  EXPECT_TRUE(same_bits(a.angular_velocity, b.angular_velocity));
  EXPECT_TRUE(same_bits(a.force, b.force));
  EXPECT_TRUE(same_bits(a.torque, b.torque));
  EXPECT_TRUE(same_bits(a.radius, b.radius));
}

// The run with the shot grain removes it (once, by id) and goes on; the run without it is stepped
// with a neighbour rebuild at exactly the steps where the first run rebuilt (the shot grain
// triggers extra rebuilds while it flies, and a rebuild changes the order of force sums, i.e.
// round-off), so the bed's arithmetic is the same in both: at the end they agree bitwise, which
// they would not if the removal had disturbed the arrays, the lists or any contact history.
TEST(OutsideDomain, RemovedGrainLeavesTheRestBitwiseAsWithoutIt) {
  const long steps = 3000;
  Simulation shot(open_box(true));
  std::vector<char> rebuilt(steps, 0);
  for (long k = 0; k < steps; ++k) {
    const long before = shot.counters().rebuilds;
    shot.advance(1);
    rebuilt[k] = shot.counters().rebuilds > before;
  }
  Simulation plain(open_box(false));
  for (long k = 0; k < steps; ++k) {
    if (rebuilt[k]) plain.request_rebuild();
    plain.advance(1);
  }
  ASSERT_EQ(shot.removed().size(), 1u);
  EXPECT_EQ(shot.removed()[0].id, kShotId);
  const long removal = shot.removed()[0].step;
  std::printf("[ removal ] grain %lld removed at step %lld of %ld; %ld rebuilds; %ld + %ld wall "
              "contacts at the end\n",
              static_cast<long long>(kShotId), static_cast<long long>(removal), steps,
              shot.counters().rebuilds, shot.contact_count(), shot.wall_contact_count());
  EXPECT_GT(removal, 1000);
  EXPECT_LT(removal, steps - 1000);
  EXPECT_TRUE(plain.removed().empty());
  EXPECT_EQ(plain.counters().rebuilds, shot.counters().rebuilds);
  EXPECT_GT(shot.contact_count(), 30);
  EXPECT_GT(shot.wall_contact_count(), 10);
  EXPECT_EQ(shot.contact_count(), plain.contact_count());
  EXPECT_EQ(shot.wall_contact_count(), plain.wall_contact_count());
  const ParticleState a = shot.download(), b = plain.download();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i)
    ASSERT_EQ(a.id[i], b.id[i] + (b.id[i] >= kShotId ? 1 : 0));
  expect_same_particles(a, b);
  EXPECT_TRUE(shot.download({kShotId}).size() == 0);
}

// A checkpoint written after the removal continues bitwise like the run that never stopped, and
// keeps the record of the removal.
TEST(OutsideDomain, CheckpointAfterARemovalResumesBitwise) {
  const SimulationConfig c = open_box(true);
  const std::string path = "/tmp/odem_removal_checkpoint_" + std::to_string(getpid()) + ".h5";
  Simulation straight(c);
  straight.advance(2000);
  ASSERT_EQ(straight.removed().size(), 1u);
  straight.save_checkpoint(path);
  Simulation resumed(c);
  resumed.load_checkpoint(path);
  fs::remove(path);
  straight.advance(1000);
  resumed.advance(1000);
  EXPECT_TRUE(bitwise_equal(straight.download(), resumed.download()));
  ASSERT_EQ(resumed.removed().size(), 1u);
  EXPECT_EQ(resumed.removed()[0].id, straight.removed()[0].id);
  EXPECT_EQ(resumed.removed()[0].step, straight.removed()[0].step);
  EXPECT_EQ(resumed.wall_contact_count(), straight.wall_contact_count());
}

// A bonded chain 0-1-2 drifting up with grain 2 ahead; 0-1 vibrate along their bond. Grain 2
// leaves the domain: it is removed and bond 1-2 breaks at that step, bond 0-1 holds. From then on
// nothing acts on the dimer 0-1 but its own bond: its momentum is constant (a bond share of the
// removed grain left behind would change it).
TEST(OutsideDomain, ABondedGrainLeavingLosesItsBond) {
  const double r = 0.5e-3;
  SimulationConfig c = empty_scene(2e-8, {-0.01, -0.01, -0.01}, {0.01, 0.01, 2.2e-3});
  const int glass = add_material(c, {"glass", 5e9, 0.25, 2500});
  set_contact(c, glass, glass, {0.8, 0.5, 0.0});
  c.particles.add(glass, r, {0, 0, 0}, {0, 0, 1.0});
  c.particles.add(glass, r, {0, 0, 2 * r}, {0, 0, 1.02});
  c.particles.add(glass, r, {0, 0, 4 * r}, {0, 0, 1.0});
  c.bond_model = {5e9, 0.25, 0.5, 0.0, 1e32, 1e32, true};
  c.bonds = {{0, 1}, {1, 2}};
  c.outside_domain = OutsideDomain::remove;
  Simulation sim(c);
  sim.advance(15000);  // grain 2 crosses z = 2.2 mm after ~10000 steps
  ASSERT_EQ(sim.removed().size(), 1u);
  EXPECT_EQ(sim.removed()[0].id, 2);
  const BondState bonds = sim.download_bonds();
  EXPECT_EQ(bonds.broken_step[0], -1);
  EXPECT_EQ(bonds.broken_step[1], sim.removed()[0].step);
  EXPECT_EQ(sim.counters().broken_bonds, 1);
  const double m = sphere_mass(r, 2500);
  auto dimer_momentum = [&]() {
    const ParticleState s = sim.download();
    EXPECT_EQ(s.size(), 2u);
    return m * (s.velocity[0].z + s.velocity[1].z);
  };
  const double p0 = dimer_momentum();
  sim.advance(2000);
  const double p1 = dimer_momentum();
  EXPECT_NEAR(p1, p0, 1e-12 * std::fabs(p0));
  EXPECT_EQ(sim.download_bonds().broken_step[0], -1);
}

// A non-finite state stops the run even where outside particles are removed.
// Overwrites the velocity of particle `id` in a checkpoint file with +inf (HDF5: the state's byte
// columns "particles.gid" and "particles.<kVelX>", kernels/core/particles.h).
void make_velocity_infinite(const std::string& path, int64_t id) {
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(file, 0) << path;
  auto column = [&](const std::string& name, std::vector<uint8_t>& bytes, bool write) {
    const hid_t set = H5Dopen2(file, ("state/" + name).c_str(), H5P_DEFAULT);
    ASSERT_GE(set, 0) << name;
    if (!write) bytes.resize(static_cast<std::size_t>(H5Dget_storage_size(set)));
    const herr_t status = write ? H5Dwrite(set, H5T_NATIVE_UCHAR, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data())
                                : H5Dread(set, H5T_NATIVE_UCHAR, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data());
    EXPECT_GE(status, 0) << name;
    H5Dclose(set);
  };
  std::vector<uint8_t> gid, vx;
  const std::string velocity = "particles." + std::to_string(kVelX);
  column("particles.gid", gid, false);
  column(velocity, vx, false);
  ASSERT_EQ(gid.size() / sizeof(int64_t), vx.size() / sizeof(double));
  bool found = false;
  for (std::size_t k = 0; k < gid.size() / sizeof(int64_t); ++k) {
    int64_t g = 0;
    std::memcpy(&g, gid.data() + k * sizeof g, sizeof g);
    if (g != id) continue;
    const double inf = std::numeric_limits<double>::infinity();
    std::memcpy(vx.data() + k * sizeof inf, &inf, sizeof inf);
    found = true;
  }
  ASSERT_TRUE(found) << "no particle " << id << " in " << path;
  column(velocity, vx, true);
  H5Fclose(file);
}

// A state that turns non-finite during a run (here written into a checkpoint, which the start
// checks of host/engine/start_state.h do not see: a non-finite start is an input error) stops the run
// whatever outside_domain says.
TEST(OutsideDomain, NonFiniteStateStopsEvenWhenRemoving) {
  const SimulationConfig c = open_box(false);
  const std::string path =
      (fs::temp_directory_path() / ("odem_removal_nan_" + std::to_string(getpid()) + ".h5")).string();
  {
    Simulation sim(c);
    sim.advance(10);
    sim.save_checkpoint(path);
  }
  make_velocity_infinite(path, 7);
  try {
    Simulation sim(c);
    sim.load_checkpoint(path);
    sim.request_rebuild();  // the particle guards run at the next rebuild
    sim.advance(10);
    ADD_FAILURE() << "the run went on";
  } catch (const GuardError& e) {
    EXPECT_EQ(e.report.guard, "non_finite") << e.what();
    ASSERT_EQ(e.report.particles.size(), 1u);
    EXPECT_EQ(e.report.particles[0].id, 7);
  }
  fs::remove(path);
}

// A non-finite start is refused before the run: an input error naming the particle.
TEST(OutsideDomain, NonFiniteStartIsAnInputErrorEvenWhenRemoving) {
  SimulationConfig c = open_box(false);
  c.particles.velocity[7] = {std::numeric_limits<double>::infinity(), 0, 0};
  try {
    Simulation sim(c);
    ADD_FAILURE() << "a non-finite start was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("particle 7: "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("must be finite"), std::string::npos) << e.what();
  }
}

// Through run_case: summary.json counts the removed grain, series go on, and timeseries.csv has
// rows of the tracked shot grain up to its removal and of a tracked bed grain to the end.
TEST(OutsideDomain, RunOutputsCountTheRemovedGrain) {
  SimulationConfig c = open_box(true);
  c.steps = 3000;
  c.output.dir = (fs::temp_directory_path() / ("odem_removal_run_" + std::to_string(getpid()))).string();
  fs::remove_all(c.output.dir);
  c.output.track = {kShotId, 0};
  RunOptions quiet;
  quiet.quiet = true;
  const RunResult result = run_case(c, quiet);
  EXPECT_EQ(result.summary.at("counts").at("removed_particles"), 1);
  EXPECT_EQ(result.summary.at("counts").at("particles"), c.particles.size());
  EXPECT_EQ(result.summary.at("steps"), 3000);
  std::ifstream in(c.output.dir + "/timeseries.csv");
  std::string line;
  std::getline(in, line);
  long last_shot = -1, last_bed = -1;
  while (std::getline(in, line)) {
    const long step = std::stol(line);
    const long id = std::stol(line.substr(line.find(',', line.find(',') + 1) + 1));
    (id == kShotId ? last_shot : last_bed) = step;
  }
  EXPECT_EQ(last_bed, 3000);
  EXPECT_GT(last_shot, 1000);
  EXPECT_LT(last_shot, 2000);
  fs::remove_all(c.output.dir);
}

}  // namespace
