// Run guards (host/engine/simulation.cpp, host/run/run_driver.cpp):
// - a contact overlapping beyond simulation.max_overlap of the smaller radius stops the run with
//   a GuardError naming the step and both particles (or the wall); a sound collision passes;
// - the energy guard: Simulation::total_energy() is kinetic + gravitational + the elastic energy
//   of the contact law's own springs (Hertz normal 8/15 E* sqrt(R*) d^5/2, tangential 1/2 k_t xi^2,
//   EPSD2 rolling M_r^2 / 2 k_r) and of the bonds, so it is conserved where the models conserve
//   energy; a time step well beyond the Rayleigh limit (Li, Xu & Thornton 2005) makes a packing
//   gain energy and the guard stops it while the state is still finite, and at a sound time step
//   (the limits of host/engine/timestep_check.h) the same packing, a bed at rest and a ball bouncing with
//   e = 1 pass; checkpoints keep the guard's reference;
// - a guard that stops `odem run` leaves failure.json and failure_checkpoint.h5 naming the
//   particle, and the last good checkpoint.h5 untouched.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>

#include "host/scene/case_file.h"
#include "host/common/errors.h"
#include "host/run/run_driver.h"
#include "host/engine/simulation.h"
#include "physics_helpers.h"

namespace {

using namespace odem;
using namespace odem::test;
namespace fs = std::filesystem;

// Two sand grains (E = 1e8 Pa, r = 0.5 mm) approaching head-on, each at `speed`.
SimulationConfig head_on(double speed, double dt) {
  const double r = 0.5e-3;
  SimulationConfig c = empty_scene(dt, {-0.01, -0.01, -0.01}, {0.01, 0.01, 0.01});
  const int sand = add_material(c, {"sand", 1e8, 0.3, 2600});
  set_contact(c, sand, sand, {0.6, 0.5, 0.0});
  c.particles.add(sand, r, {-r - 1e-5, 0, 0}, {speed, 0, 0});
  c.particles.add(sand, r, {r + 1e-5, 0, 0}, {-speed, 0, 0});
  c.guard_every = 1;
  return c;
}

// Runs `steps` steps; the guard's report if one stopped the run (guard "" if none did).
GuardReport run_until_guard(Simulation& sim, long steps, std::string* message = nullptr) {
  try {
    sim.advance(steps);
  } catch (const GuardError& e) {
    if (message) *message = e.what();
    return e.report;
  }
  return {};
}

std::string run_until_error(const SimulationConfig& c, long steps) {
  Simulation sim(c);
  std::string message;
  run_until_guard(sim, steps, &message);
  return message;
}

TEST(Guards, ExcessiveOverlapStopsTheRunNamingBothParticles) {
  // 50 m/s each: Hertz's maximum overlap (15 m* v^2 / (16 E* sqrt(R*)))^(2/5) is 1.1 r, far
  // beyond the 0.5 r limit (and dt = 2e-6 s takes 0.4 r per step); the guard stops the run.
  const std::string message = run_until_error(head_on(50.0, 2e-6), 50);
  EXPECT_NE(message.find("particle 0 and particle 1"), std::string::npos) << message;
  EXPECT_NE(message.find("max_overlap"), std::string::npos) << message;
}

TEST(Guards, ASoundCollisionPassesTheGuard) {
  // 0.2 m/s with dt = 1e-7 s: Hertz's maximum overlap is ~1 % of the radius.
  SimulationConfig c = head_on(0.2, 1e-7);
  EXPECT_EQ(run_until_error(c, 4000), "");
}

TEST(Guards, ExcessiveWallOverlapNamesTheWall) {
  const double r = 0.5e-3;
  SimulationConfig c = empty_scene(2e-6, {-0.01, -0.01, -0.01}, {0.01, 0.01, 0.01});
  const int sand = add_material(c, {"sand", 1e8, 0.3, 2600});
  set_contact(c, sand, sand, {0.6, 0.5, 0.0});
  add_plane(c, {0, 0, 0}, {0, 0, 1}, sand);
  c.particles.add(sand, r, {0, 0, r + 1e-5}, {0, 0, -40.0});
  c.guard_every = 1;
  const std::string message = run_until_error(c, 50);
  EXPECT_NE(message.find("particle 0 and plane 0"), std::string::npos) << message;
}

// ---- the energy guard --------------------------------------------------------------------

// 125 soft grains (E = 1e7 Pa, r = 0.9-1 mm, rho = 2500) squeezed into a packing (overlaps up to
// a few % of r) in a closed box of walls, under gravity. The Rayleigh time of the smallest grain
// is 7.8e-5 s: the recommended dt is <= 1.6e-5 s, and the Hertz limit of host/engine/timestep_check.h
// for a grain falling across the domain is 7.9e-6 s.
constexpr double kSoundDt = 5e-6, kUnstableDt = 9.3e-5;

SimulationConfig packed_box(double dt, ContactLaw law = {0.9, 0.5, 0.0}) {
  const Vec3 lo{0, 0, 0}, hi{0.012, 0.012, 0.012};
  SimulationConfig c = empty_scene(dt, {-0.01, -0.01, -0.01}, {0.022, 0.022, 0.05}, {0, 0, -9.81});
  const int soft = add_material(c, {"soft", 1e7, 0.3, 2500});
  set_contact(c, soft, soft, law);
  add_box_walls(c, lo, hi, soft);
  add_dense_packing(c.particles, soft, 5, 5, 5, 2.0e-3, {1.2e-3, 1.2e-3, 1.2e-3}, 0.1e-3, 0.9e-3,
                    1.0e-3, 0.02e-3, 0.01, 3);
  c.guard_every = 10;
  c.max_start_overlap = 0.15;  // the packing starts squeezed: overlaps up to ~9 % of r
  return c;
}

// Potential energy -m g.(x - c) from the domain corner c lowest along g, on the host.
double gravitational_energy_from_lowest_corner(const ParticleState& s, const SimulationConfig& c) {
  const Vec3 g = c.gravity, lo = c.domain_min, hi = c.domain_max;
  const double datum = std::max(g.x * lo.x, g.x * hi.x) + std::max(g.y * lo.y, g.y * hi.y) +
                       std::max(g.z * lo.z, g.z * hi.z);
  double e = 0.0;
  for (std::size_t i = 0; i < s.size(); ++i)
    e += sphere_mass(s.radius[i], c.materials[s.material[i]].density) *
         (datum - dot(g, s.position[i]));
  return e;
}

double kinetic_energy_of(const ParticleState& s, const SimulationConfig& c, std::size_t i) {
  const double m = sphere_mass(s.radius[i], c.materials[s.material[i]].density);
  const Vec3 v = s.velocity[i], w = s.angular_velocity[i];
  return 0.5 * m * dot(v, v) + 0.5 * 0.4 * m * s.radius[i] * s.radius[i] * dot(w, w);
}

// Without friction the tangential springs stay zero (the Coulomb limit is 0), so the total energy
// is kinetic + gravitational + the Hertz energy of the overlaps, all computable from the state.
TEST(EnergyGuard, TotalEnergyOfAFrictionlessPackingIsKineticPlusPotentialPlusHertz) {
  const SimulationConfig c = packed_box(kSoundDt, {0.9, 0.0, 0.0});
  Simulation sim(c);
  for (int k = 0; k < 2; ++k) {
    const ParticleState s = sim.download();
    double kinetic = 0.0;
    for (std::size_t i = 0; i < s.size(); ++i) kinetic += kinetic_energy_of(s, c, i);
    const double expected =
        kinetic + gravitational_energy_from_lowest_corner(s, c) + elastic_energy(s, c);
    std::printf("[ energy parts ] step %ld: %ld + %ld wall contacts, total %.10e J, by hand %.10e J\n",
                sim.step(), sim.contact_count(), sim.wall_contact_count(), sim.total_energy(),
                expected);
    EXPECT_NEAR(sim.total_energy(), expected, 1e-12 * expected);
    EXPECT_GT(sim.contact_count(), 0);
    if (k == 1) {
      EXPECT_GT(sim.wall_contact_count(), 0);  // the grains have fallen onto the floor
    }
    sim.advance(2000);
  }
}

// A sphere resting on a plane at its Hertz equilibrium overlap (m g = 4/3 E* sqrt(r) d^3/2), with
// e = 1 (no dashpots) and friction enough to stick: given a small tangential velocity (and a spin,
// for the EPSD2 rolling spring), it rocks on its tangential and rolling springs (Verlet on linear
// springs: energy error O((omega dt)^2)). The springs' energy is the whole oscillation energy at
// the turning points; total_energy() must stay constant to 1e-3 of it.
TEST(EnergyGuard, TangentialAndRollingSpringsHoldTheirEnergy) {
  SpherePlane s;
  s.sphere = {"soft", 1e7, 0.3, 2500};
  s.plane = s.sphere;
  s.radius = 1e-3;
  s.law = {1.0, 0.5, 0.5};
  s.rolling = RollingModel::epsd2;
  s.gravity = {0, 0, -9.81};
  s.dt = 1e-6;
  const double m = sphere_mass(s.radius, s.sphere.density);
  const double e_star = effective_youngs_modulus(s.sphere, s.plane);
  const double d_eq = std::pow(3.0 * m * 9.81 / (4.0 * e_star * std::sqrt(s.radius)), 2.0 / 3.0);
  s.gap = -d_eq;
  s.velocity = {5e-4, 0, 0};
  s.angular_velocity = {0.0, 0.3, 0.0};
  const SimulationConfig c = sphere_plane_scene(s);
  Simulation sim(c);
  const double e0 = sim.total_energy();
  const double oscillation = sim.kinetic_energy().total_kinetic();
  double worst = 0.0, springs_max = 0.0;
  for (int k = 0; k < 400; ++k) {
    sim.advance(5);
    const ParticleState st = sim.download();
    const double springs = sim.total_energy() - sim.kinetic_energy().total_kinetic() -
                           gravitational_energy_from_lowest_corner(st, c) - elastic_energy(st, c);
    springs_max = std::max(springs_max, springs);
    worst = std::max(worst, std::fabs(sim.total_energy() - e0));
  }
  std::printf("[ springs ] oscillation energy %.3e J: springs hold up to %.3e J; max |E - E0| "
              "%.3e J\n", oscillation, springs_max, worst);
  EXPECT_GT(springs_max, 0.5 * oscillation);
  EXPECT_LT(worst, 1e-3 * oscillation);
  EXPECT_EQ(sim.wall_contact_count(), 1);
}

// Two bonded grains, no gravity, no damping: stretched, sheared, twisted and bent by their initial
// velocities and spins, the kinetic energy swings into the bond's springs (kernels/loops/bonds.h) and
// back; total_energy() stays constant to 1e-3 of it.
TEST(EnergyGuard, BondSpringsHoldTheirEnergy) {
  const double r = 0.5e-3;
  SimulationConfig c = empty_scene(2e-8, {-0.01, -0.01, -0.01}, {0.01, 0.01, 0.01});
  const int glass = add_material(c, {"glass", 5e9, 0.25, 2500});
  set_contact(c, glass, glass, {1.0, 0.5, 0.0});
  c.particles.add(glass, r, {-r, 0, 0}, {0.01, 0.004, 0.0}, {30.0, 0.0, 20.0});
  c.particles.add(glass, r, {r, 0, 0}, {-0.01, 0.0, 0.002}, {-30.0, 10.0, 0.0});
  c.bond_model = {5e9, 0.25, 0.5, 0.0, 1e32, 1e32, true};
  c.bonds.push_back({0, 1});
  Simulation sim(c);
  const double e0 = sim.total_energy(), k0 = sim.kinetic_energy().total_kinetic();
  double worst = 0.0, bond_max = 0.0;
  for (int k = 0; k < 500; ++k) {
    sim.advance(10);
    bond_max = std::max(bond_max, sim.total_energy() - sim.kinetic_energy().total_kinetic());
    worst = std::max(worst, std::fabs(sim.total_energy() - e0));
  }
  std::printf("[ bond springs ] kinetic energy %.3e J at start: the bond holds up to %.3e J; max "
              "|E - E0| %.3e J\n", k0, bond_max, worst);
  EXPECT_GT(bond_max, 0.3 * k0);
  EXPECT_LT(worst, 1e-3 * k0);
  EXPECT_EQ(sim.counters().broken_bonds, 0);
}

// dt = 9.3e-5 s, about one Rayleigh time (5.2x its recommended limit, 11x the Hertz limit): the
// packing gains energy. (At 9e-5 s the unguarded packing is marginal: with one summation order
// it exploded at step 308, with another it settled; at 9.3e-5 s both explode by step 79.) The
// energy guard stops the run with every position and velocity finite and inside the domain,
// naming the particle of the largest kinetic energy; without it the same run goes on until
// grains are shot out of the domain with 10^4 times the energy.
TEST(EnergyGuard, UnstableTimeStepIsStoppedWhileTheStateIsFinite) {
  SimulationConfig c = packed_box(kUnstableDt);
  c.max_overlap = 1e9;  // this test is about the energy guard
  Simulation sim(c);
  const double e0 = sim.total_energy();
  std::string message;
  const GuardReport r = run_until_guard(sim, 2000, &message);
  std::printf("[ energy guard ] dt %.1e s: %s\n", c.dt, message.c_str());
  ASSERT_EQ(r.guard, "energy_growth") << message;
  EXPECT_EQ(r.step, sim.step());
  EXPECT_GT(r.value, r.limit);
  EXPECT_NEAR(r.limit, (1.0 + c.max_energy_growth) * sim.energy_reference(), 1e-9 * r.limit);
  EXPECT_LT(r.value, 10.0 * e0);  // caught early, not after the explosion
  const ParticleState s = sim.download();
  ASSERT_EQ(s.size(), c.particles.size());
  std::size_t fastest = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    for (const Vec3& v : {s.position[i], s.velocity[i], s.angular_velocity[i]})
      ASSERT_TRUE(std::isfinite(v.x + v.y + v.z)) << "particle " << i;
    if (kinetic_energy_of(s, c, i) > kinetic_energy_of(s, c, fastest)) fastest = i;
  }
  ASSERT_EQ(r.particles.size(), 1u);
  EXPECT_EQ(r.particles[0].id, s.id[fastest]);
  EXPECT_EQ(r.particles[0].velocity.x, s.velocity[fastest].x);
  EXPECT_NE(message.find("particle " + std::to_string(s.id[fastest])), std::string::npos);
  EXPECT_NE(message.find("dt is likely too large"), std::string::npos);

  c.max_energy_growth = 0.0;
  Simulation unguarded(c);
  const GuardReport later = run_until_guard(unguarded, 2000);
  std::printf("[ energy guard ] off: stopped at step %ld by '%s', energy %.3e J (start %.3e J)\n",
              later.step, later.guard.c_str(), unguarded.total_energy(), e0);
  EXPECT_GT(later.step, r.step);
  EXPECT_GT(unguarded.total_energy(), 1e4 * e0);
}

// The same packing at a sound dt, checked every step for the same simulated time: no alarm.
TEST(EnergyGuard, SoundTimeStepRunsToTheEnd) {
  SimulationConfig c = packed_box(kSoundDt);
  c.guard_every = 1;
  Simulation sim(c);
  const long steps = std::lround(2000 * kUnstableDt / kSoundDt);
  const GuardReport r = run_until_guard(sim, steps);
  EXPECT_EQ(r.guard, "");
  EXPECT_EQ(sim.step(), steps);
  EXPECT_LT(sim.energy_reference(), sim.total_energy() * 1.001);
}

// The damped packing settling into a bed at rest (260 ms; the last 150 ms with a kinetic energy
// below 1e-3 of the total, ending below 1e-4: a grain or two may still rock at 160 ms, measured
// 6e-5 and 1.2e-4 of the total with two summation orders, ~1e-6 at 260 ms) and a ball bouncing
// on a plane with e = 1 (three bounces; the Hertz contact lasts 60 steps, the energy error
// stays below 1e-3), both checked at every step: no alarm.
TEST(EnergyGuard, ASettlingBedAndAnElasticBounceDoNotTrip) {
  SimulationConfig bed = packed_box(kSoundDt, {0.3, 0.5, 0.0});
  bed.guard_every = 1;
  Simulation settling(bed);
  EXPECT_EQ(run_until_guard(settling, 22000).guard, "");
  EXPECT_LT(settling.kinetic_energy().total_kinetic(), 1e-3 * settling.total_energy());
  EXPECT_EQ(run_until_guard(settling, 30000).guard, "");
  const double rest = settling.kinetic_energy().total_kinetic() / settling.total_energy();
  EXPECT_LT(rest, 1e-4);
  EXPECT_GT(settling.contact_count(), 100);

  SpherePlane b;
  b.sphere = {"soft", 1e7, 0.3, 2500};
  b.plane = b.sphere;
  b.radius = 1e-3;
  b.law = {1.0, 0.5, 0.0};
  b.gravity = {0, 0, -9.81};
  b.dt = 5e-6;
  b.gap = 2e-3;
  SimulationConfig ball = sphere_plane_scene(b);
  ball.guard_every = 1;
  Simulation bouncing(ball);
  const double e0 = bouncing.total_energy();
  const GuardReport r = run_until_guard(bouncing, 25000);  // 3 bounces of 40 ms
  std::printf("[ elastic bounce ] bed at rest: kinetic / total %.2e; ball: |E - E0| / E0 %.2e\n",
              rest, std::fabs(bouncing.total_energy() - e0) / e0);
  EXPECT_EQ(r.guard, "");
  EXPECT_LT(std::fabs(bouncing.total_energy() - e0), 1e-3 * e0);
}

// A run continued from a checkpoint keeps the reference (the lowest energy at a check so far,
// the last at step 1050), not the energy at load (step 1055).
TEST(EnergyGuard, CheckpointKeepsTheReference) {
  const SimulationConfig c = packed_box(kSoundDt);
  const std::string path = "/tmp/odem_guard_checkpoint_" + std::to_string(getpid()) + ".h5";
  Simulation straight(c);
  straight.advance(1055);
  straight.save_checkpoint(path);
  Simulation resumed(c);
  resumed.load_checkpoint(path);
  fs::remove(path);
  EXPECT_EQ(resumed.energy_reference(), straight.energy_reference());
  EXPECT_NE(resumed.energy_reference(), resumed.total_energy());
  straight.advance(500);
  resumed.advance(500);
  EXPECT_EQ(resumed.energy_reference(), straight.energy_reference());
}

TEST(EnergyGuard, CaseKeysAreReadAndChecked) {
  const std::string base =
      "[simulation]\ndt = 1e-6\nsteps = 1\n%s\n[domain]\nmin = [0, 0, 0]\nmax = [1, 1, 1]\n"
      "[[material]]\nname = \"a\"\nyoungs_modulus = 1e7\npoisson_ratio = 0.3\ndensity = 1000\n"
      "[[pair]]\nmaterials = [\"a\", \"a\"]\nrestitution = 0.5\nfriction = 0.5\n"
      "[[particles]]\nmaterial = \"a\"\nposition = [[0.5, 0.5, 0.5]]\nradius = 0.01\n";
  auto with = [&](const std::string& keys) {
    std::string text = base;
    text.replace(text.find("%s"), 2, keys);
    return text;
  };
  const SimulationConfig defaults = load_case_string(with(""), "", "case");
  EXPECT_EQ(defaults.max_energy_growth, 0.05);
  EXPECT_EQ(defaults.outside_domain, OutsideDomain::stop);
  const SimulationConfig set =
      load_case_string(with("max_energy_growth = 0\noutside_domain = \"delete\""), "", "case");
  EXPECT_EQ(set.max_energy_growth, 0.0);
  EXPECT_EQ(set.outside_domain, OutsideDomain::remove);
  for (const auto& [keys, expected] :
       {std::pair<std::string, std::string>{"max_energy_growth = -0.1",
                                            "simulation.max_energy_growth = -0.1: must be >= 0"},
        {"outside_domain = \"remove\"", "simulation.outside_domain = \"remove\": unknown value"}}) {
    try {
      load_case_string(with(keys), "", "case");
      ADD_FAILURE() << keys << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  }
}

// ---- failure.json and failure_checkpoint.h5 ------------------------------------------------

std::string temp_dir(const std::string& tag) {
  const fs::path d = fs::temp_directory_path() / ("odem_guard_" + tag + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  return d.string();
}

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

// The unstable packing through run_case with a checkpoint every 25 steps: the energy guard trips
// at a step that is not a checkpoint step; failure_checkpoint.h5 holds that step's state (the
// particle failure.json names is there, bitwise), and checkpoint.h5 is still the last good one.
TEST(FailureReport, RunCaseWritesTheFailureStateBesideTheLastGoodCheckpoint) {
  SimulationConfig c = packed_box(kUnstableDt);
  c.max_overlap = 1e9;
  c.steps = 2000;
  c.output.dir = temp_dir("run_case");
  c.output.checkpoint_every = 25 * kUnstableDt;
  RunOptions quiet;
  quiet.quiet = true;
  long step = -1;
  try {
    run_case(c, quiet);
    ADD_FAILURE() << "the run was not stopped";
  } catch (const GuardError& e) {
    step = e.report.step;
  }
  ASSERT_GT(step % 25, 0) << "the test needs a failure between two checkpoints";
  ASSERT_GT(step, 25);
  const nlohmann::json f = read_json(c.output.dir + "/failure.json");
  EXPECT_EQ(f.at("guard"), "energy_growth");
  EXPECT_EQ(f.at("step"), step);
  {  // log.txt says why the run stopped (host/run/run_log.h)
    std::ifstream in(c.output.dir + "/log.txt");
    const std::string log((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_NE(log.find("odem: stopped at step " + std::to_string(step) + ": "), std::string::npos)
        << log;
  }
  EXPECT_GT(f.at("value").get<double>(), f.at("limit").get<double>());
  EXPECT_NE(f.at("message").get<std::string>().find("max_energy_growth"), std::string::npos);
  ASSERT_EQ(f.at("particles").size(), 1u);
  const nlohmann::json& named = f.at("particles")[0];

  Simulation failed(c);
  failed.load_checkpoint(c.output.dir + "/failure_checkpoint.h5");
  EXPECT_EQ(failed.step(), step);
  const ParticleState s = failed.download({named.at("id").get<int64_t>()});
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s.position[0].x, named.at("position")[0].get<double>());
  EXPECT_EQ(s.velocity[0].z, named.at("velocity")[2].get<double>());
  EXPECT_EQ(s.radius[0], named.at("radius").get<double>());
  Simulation good(c);
  good.load_checkpoint(c.output.dir + "/checkpoint.h5");
  EXPECT_EQ(good.step(), step / 25 * 25);
  fs::remove_all(c.output.dir);
}

// `odem run`: a grain shot out of an open box stops the run by default (exit code 3) with a
// message naming it; failure.json names it with its position, velocity and radius.
TEST(FailureReport, OdemRunExitsWithThreeAndNamesTheParticle) {
  const std::string dir = temp_dir("binary");
  fs::create_directories(dir);
  const std::string case_path = dir + "/shot.toml";
  std::ofstream(case_path) << R"(
[simulation]
dt = 1e-5
steps = 2000
gravity = [0.0, 0.0, -9.81]
[domain]
min = [-0.01, -0.01, 0.0]
max = [0.01, 0.01, 0.02]
[[material]]
name = "sand"
youngs_modulus = 1e7
poisson_ratio = 0.3
density = 2500
[[pair]]
materials = ["sand", "sand"]
restitution = 0.5
friction = 0.5
[[wall]]
type = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
material = "sand"
[[particles]]
material = "sand"
position = [[0.0, 0.0, 0.001], [0.004, 0.0, 0.001], [0.0, 0.0, 0.01]]
radius = 0.001
velocity = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 2.0]]
)";
  const std::string log = dir + "/stderr.txt";
  const std::string command = std::string(ODEM_BINARY) + " run '" + case_path + "' --out '" +
                              dir + "/out' --quiet 2> '" + log + "'";
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 3);
  std::ifstream in(log);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("particles outside the domain: 1; first: particle 2 "), std::string::npos)
      << text;
  const nlohmann::json f = read_json(dir + "/out/failure.json");
  EXPECT_EQ(f.at("guard"), "outside_domain");
  ASSERT_EQ(f.at("particles").size(), 1u);
  EXPECT_EQ(f.at("particles")[0].at("id"), 2);
  EXPECT_GT(f.at("particles")[0].at("position")[2].get<double>(), 0.02);
  EXPECT_GT(f.at("particles")[0].at("velocity")[2].get<double>(), 0.0);
  EXPECT_EQ(f.at("particles")[0].at("radius"), 0.001);
  EXPECT_TRUE(fs::exists(dir + "/out/failure_checkpoint.h5"));
  EXPECT_FALSE(fs::exists(dir + "/out/checkpoint.h5"));
  fs::remove_all(dir);
}

}  // namespace
