// Kernel micro-benchmarks (Google Benchmark): each phase of a step on a dense bed, the whole
// engine step, and each compile-time specialisation of the force kernels against the generic
// instantiation on the same scene (perf/README.md).
//
//   odem_micro [--grains=8000,50000] [--case=perf/cases/bed_50k.toml] [Google Benchmark flags]
//
// The bed, built in memory: sand grains (d = 0.9-1.1 mm) on a squeezed, jittered cubic lattice cut
// to a cylinder (tests/physics_helpers.h: add_dense_packing), floor and cylinder walls of steel,
// Hertz-Mindlin + EPSD2 as the reference beds, dt = 1e-7 s, skin 0.2 mm; or the bed of a case
// file (--case). Its grains move slowly (|v| <= 1 mm/s, |w| r <= 1 mm/s) so the tangential and
// rolling springs load as in a run. The kernels run on a fixed state: the pair kernel does not
// move grains, the force assembly kicks with dt = 0 and the integration drifts with dt = 0 (the
// same work as a real step). `impact_*` adds the paper's bonded projectile (1710 grains, 4211
// bonds) resting on the bed.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <numeric>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "host/scene/agglomerate.h"
#include "host/scene/case_file.h"
#include "host/engine/engine.h"
#include "host/common/errors.h"
#include "host/engine/materials.h"
#include "host/engine/simulation.h"
#include "tests/physics_helpers.h"

namespace odem::perf {
namespace {

constexpr double kDt = 1e-7;    // the reference beds' time step (s)
constexpr double kSkin = 2e-4;  // and their neighbour skin (m)

// A bed: `grains` on the lattice, or the particles, walls and materials of a case file.
struct SceneOptions {
  int grains = 8000;
  std::string case_file;        // non-empty: the bed of this case (EPSD2, as perf/cases/bed_*.toml)
  bool walls = true;            // the bed's walls (the lattice's: floor + cylinder)
  bool projectile = false;      // the bonded projectile resting on top
  bool zero_rolling_friction = false;  // mu_r = 0 for every pair: EPSD2's work without its torque
  std::string name() const {
    const std::string bed = case_file.empty() ? "bed" + std::to_string(grains)
                                              : std::filesystem::path(case_file).stem().string();
    return (projectile ? "impact_" : "") + bed + (walls ? "" : "_nowalls") +
           (zero_rolling_friction ? "_mur0" : "");
  }
};

// The lattice bed, with the sand and steel of cases/crater/demo.toml: side^3 sites, the `grains`
// nearest to the axis kept (their ids stay in random order).
SimulationConfig lattice_bed(int grains) {
  SimulationConfig c;
  c.case_name = "lattice bed";
  c.dt = kDt;
  c.steps = 1;
  c.skin = kSkin;
  c.rolling = RollingModel::epsd2;
  c.materials = {{"sand", 1e8, 0.3, 2600}, {"steel", 2e11, 0.3, 7865}};
  c.pairs = {{0, 0, 0.6, 0.52, 0.3}, {0, 1, 0.6, 0.5, 0.05}};
  c.max_start_overlap = 0.2;  // the lattice is squeezed by 3 %: overlaps up to ~13 % of r
  const double spacing = 1e-3;
  const int side = static_cast<int>(std::ceil(std::cbrt(grains * 4.0 / M_PI))) + 1;
  const double half = 0.5 * (side - 1) * spacing;
  ParticleSpec lattice;
  test::add_dense_packing(lattice, 0, side, side, side, spacing, {-half, -half, 0.5e-3}, 2e-5,
                          0.45e-3, 0.55e-3, 5e-6, 0.03, 1);
  std::vector<std::size_t> order(lattice.size());
  std::iota(order.begin(), order.end(), 0);
  auto axis_distance = [&](std::size_t k) {
    return std::hypot(lattice.position[k].x, lattice.position[k].y);
  };
  auto nearer = [&](std::size_t a, std::size_t b) { return axis_distance(a) < axis_distance(b); };
  std::nth_element(order.begin(), order.begin() + grains, order.end(), nearer);
  order.resize(grains);
  std::sort(order.begin(), order.end());
  double floor_z = 1.0, wall_radius = 0.0, top = 0.0;
  for (std::size_t k : order) {
    const double r = lattice.radius[k];
    const Vec3 x = lattice.position[k];
    c.particles.add(0, r, x);
    floor_z = std::min(floor_z, x.z - r);
    wall_radius = std::max(wall_radius, axis_distance(k) + r);
    top = std::max(top, x.z + r);
  }
  // The outermost grains touch the walls by 2 um, as a bed settled against its container.
  floor_z += 2e-6;
  wall_radius -= 2e-6;
  const double margin = 5e-3;
  c.domain_min = {-wall_radius - margin, -wall_radius - margin, floor_z - margin};
  c.domain_max = {wall_radius + margin, wall_radius + margin, top + margin};
  test::add_plane(c, {0, 0, floor_z}, {0, 0, 1}, 1);
  WallSpec w;
  w.name = "cylinder";
  w.wall.type = kWallCylinder;
  w.wall.material = 1;
  w.wall.cx = w.wall.cy = 0.0;
  w.wall.radius = wall_radius;
  w.wall.z_min = -INFINITY;
  w.wall.z_max = top;  // as high as the bed: the projectile stays clear of a narrow one
  c.walls.push_back(w);
  return c;
}

// The paper's projectile (1710 grains of 1 mm in 15 mm, seed 7: 4211 bonds) resting on the
// highest grain at the axis, falling at 1.4 m/s; its bonds never break (constant work).
void add_projectile(SimulationConfig& c) {
  const int mat = static_cast<int>(c.materials.size());
  for (int m = 0; m < mat; ++m) c.pairs.push_back({m, mat, 0.6, 0.5, 0.05});
  c.pairs.push_back({mat, mat, 0.56, 0.57, 0.3});
  c.materials.push_back({"projectile", 2e10, 0.3, 15523});
  double top = 0.0;
  for (std::size_t k = 0; k < c.particles.size(); ++k)
    top = std::max(top, c.particles.position[k].z + c.particles.radius[k]);
  AgglomerateSpec a;
  a.grains = 1710;
  a.grain_radius = 0.5e-3;
  a.diameter = 0.015;
  a.density = 15523;
  a.center = {0, 0, top + 0.5 * a.diameter};
  a.seed = 7;
  const Agglomerate g = generate_agglomerate(a);
  const int64_t first = static_cast<int64_t>(c.particles.size());
  for (std::size_t k = 0; k < g.size(); ++k)
    c.particles.add(mat, g.grain_radius, g.position[k], {0, 0, -1.4}, {0, 0, 0}, kFlagProjectile);
  for (const auto& [i, j] : g.bonds) c.bonds.push_back({first + i, first + j});
  c.bond_model = {2e10, 0.3, 0.1, 0.5, 1e32, 1e32, true};
  const double reach = 0.5 * a.diameter + 5e-3;
  c.domain_min = {std::min(c.domain_min.x, -reach), std::min(c.domain_min.y, -reach),
                  c.domain_min.z};
  c.domain_max = {std::max(c.domain_max.x, reach), std::max(c.domain_max.y, reach),
                  std::max(c.domain_max.z, top + 2 * reach)};
}

SimulationConfig scene_config(const SceneOptions& o) {
  SimulationConfig c = o.case_file.empty() ? lattice_bed(o.grains) : load_case_file(o.case_file);
  if (c.rolling != RollingModel::epsd2 || !c.bonds.empty())
    throw InputError(o.case_file + ": the benchmarks need a bed with contact.rolling = \"epsd2\" "
                     "and no bonds");
  std::mt19937_64 rng(2);
  for (std::size_t k = 0; k < c.particles.size(); ++k) {
    c.particles.velocity[k] = test::random_in_ball(rng, 1e-3);
    c.particles.angular_velocity[k] = test::random_in_ball(rng, 1e-3 / c.particles.radius[k]);
  }
  if (!o.walls) c.walls.clear();
  if (o.zero_rolling_friction)
    for (MaterialPair& p : c.pairs) p.rolling_friction = 0.0;
  if (o.projectile) add_projectile(c);
  return c;
}

// The device state of one scene (host/engine/engine.h, as the engine runs it), with each phase of a
// step callable on its own.
class Scene {
 public:
  explicit Scene(const SimulationConfig& c) : engine_(c) {
    // Without bonds: empty per-particle bond lists and every slot's bond (-1), so the generic
    // bond-capable kernels can run too (the engine allocates neither for such a scene).
    if (c.bonds.empty()) engine_.allocate_empty_bonds();
    contacts_ = engine_.contact_count();
  }

  // Rebuild, part 1: particle guards, counting sort by cell, reorder of every per-particle array.
  void sort_particles() { engine_.sort_and_reorder(); }
  // Rebuild, part 2: Verlet list with the contact history carried over, partner share slots,
  // index by global id, the bond of each slot.
  void build_lists() { engine_.build_lists(/*carry_history=*/true); }

  template <class Law, bool HasBonds>
  void pair_forces() { engine_.pair_forces<Law, HasBonds>(engine_.config().dt); }
  long bond_forces() { return engine_.bond_forces(engine_.config().dt); }
  template <class Law>
  void wall_forces() { engine_.wall_forces<Law>(engine_.config().dt); }
  // The force assembly with the kick of dt = 0: the state stays as it is.
  template <bool HasWalls, bool HasBonds>
  void assemble() { engine_.assemble<HasWalls, HasBonds>(0.0); }
  // Kick and drift with dt = 0 (positions stay, the loop does its full work).
  double integrate() { return engine_.half_kick_and_drift(0.0); }

  int particles() const { return static_cast<int>(engine_.config().particles.size()); }
  long pairs() const { return engine_.pair_count(); }
  long bonds() const { return engine_.bond_count(); }
  long contacts() const { return contacts_; }  // touching pairs of the scene as built
  const SimulationConfig& config() const { return engine_.config(); }

 private:
  Engine engine_;
  long contacts_ = 0;
};

// Scenes are built once and shared by the benchmarks that use them.
Scene& scene(const SceneOptions& o) {
  static std::map<std::string, std::unique_ptr<Scene>> scenes;
  auto& s = scenes[o.name()];
  if (!s) s = std::make_unique<Scene>(scene_config(o));
  return *s;
}

void describe(benchmark::State& state, Scene& s) {
  state.counters["particles"] = s.particles();
  state.counters["pairs_per_particle"] = static_cast<double>(s.pairs()) / s.particles();
  state.counters["contacts_per_particle"] = 2.0 * s.contacts() / s.particles();
  if (s.bonds()) state.counters["bonds"] = s.bonds();
}

// A benchmark running `kernel` on a scene, `items(scene)` items per call.
template <class Kernel, class Items>
void add(const std::string& name, SceneOptions o, Kernel kernel, Items items) {
  benchmark::RegisterBenchmark((name + "/" + o.name()).c_str(), [=](benchmark::State& state) {
    Scene& s = scene(o);
    for (auto _ : state) kernel(s);
    state.SetItemsProcessed(state.iterations() * items(s));
    describe(state, s);
  })->Unit(benchmark::kMicrosecond)->UseRealTime();
}

long per_particle(Scene& s) { return s.particles(); }
long per_pair(Scene& s) { return s.pairs(); }
long per_bond(Scene& s) { return s.bonds(); }

// A generic instantiation and the one the engine picks, on the same scene: `spec_<what>/<kernel>/
// generic|specialised/<scene>` (perf/check gains prints their ratio).
template <class Generic, class Specialised, class Items>
void add_pair(const std::string& what, const std::string& kernel, SceneOptions o, Generic g,
              Specialised s, Items items) {
  add("spec_" + what + "/" + kernel + "/generic", o, g, items);
  add("spec_" + what + "/" + kernel + "/specialised", o, s, items);
}

void register_benchmarks(const SceneOptions& bed) {
  // The contact laws benchmarked: Hertz with each rolling model (kernels/contact/contact_models.h).
  struct R {
    using none = ModelPair<HertzNormal, NoRolling>;
    using cdt = ModelPair<HertzNormal, CdtRolling>;
    using epsd2 = ModelPair<HertzNormal, Epsd2Rolling>;
  };
  SceneOptions impact = bed;
  impact.projectile = true;
  SceneOptions no_walls = bed;
  no_walls.walls = false;
  SceneOptions mu_r0 = bed;
  mu_r0.zero_rolling_friction = true;

  // The phases of a step, in the specialisation the engine picks for the scene.
  add("cell_sort", bed, [](Scene& s) { s.sort_particles(); }, per_particle);
  add("neighbour_build", bed, [](Scene& s) { s.build_lists(); }, per_particle);
  add("pair_forces", bed, [](Scene& s) { s.pair_forces<R::epsd2, false>(); }, per_pair);
  add("pair_forces", impact, [](Scene& s) { s.pair_forces<R::epsd2, true>(); }, per_pair);
  add("bond_forces", impact, [](Scene& s) { benchmark::DoNotOptimize(s.bond_forces()); }, per_bond);
  add("wall_forces", bed, [](Scene& s) { s.wall_forces<R::epsd2>(); }, per_particle);
  add("force_assembly", bed, [](Scene& s) { s.assemble<true, false>(); }, per_particle);
  add("force_assembly", impact, [](Scene& s) { s.assemble<true, true>(); }, per_particle);
  add("integration", bed, [](Scene& s) { benchmark::DoNotOptimize(s.integrate()); }, per_particle);

  // The whole engine step (host/engine/simulation.h), rebuilds included when the grains move far enough.
  for (const SceneOptions& o : {bed, impact}) {
    benchmark::RegisterBenchmark(("step/" + o.name()).c_str(), [o](benchmark::State& state) {
      Simulation sim(scene(o).config());
      for (auto _ : state) sim.advance(1);
      state.SetItemsProcessed(state.iterations() *
                              static_cast<long>(sim.config().particles.size()));
      state.counters["rebuilds"] = sim.counters().rebuilds;
    })->Unit(benchmark::kMicrosecond)->UseRealTime();
  }

  // Specialisations: bond-capable kernels on a scene without bonds, the wall loop without walls,
  // EPSD2 with mu_r = 0 against no rolling model.
  add_pair("bonds", "pair_forces", bed, [](Scene& s) { s.pair_forces<R::epsd2, true>(); },
           [](Scene& s) { s.pair_forces<R::epsd2, false>(); }, per_pair);
  add_pair("bonds", "force_assembly", bed, [](Scene& s) { s.assemble<true, true>(); },
           [](Scene& s) { s.assemble<true, false>(); }, per_particle);
  add_pair("walls", "force_assembly", no_walls, [](Scene& s) { s.assemble<true, false>(); },
           [](Scene& s) { s.assemble<false, false>(); }, per_particle);
  add_pair("rolling", "pair_forces", mu_r0, [](Scene& s) { s.pair_forces<R::epsd2, false>(); },
           [](Scene& s) { s.pair_forces<R::none, false>(); }, per_pair);
  add_pair("rolling", "wall_forces", mu_r0, [](Scene& s) { s.wall_forces<R::epsd2>(); },
           [](Scene& s) { s.wall_forces<R::none>(); }, per_particle);
}

// The beds: --grains=N[,N...] (lattice beds; default 8000,50000 unless a --case is given) and
// --case=FILE (repeatable). The other flags go to Google Benchmark.
std::vector<SceneOptions> take_scene_flags(int& argc, char** argv) {
  std::vector<SceneOptions> beds;
  bool lattice_given = false;
  const std::string grains_flag = "--grains=", case_flag = "--case=";
  int kept = 1;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    SceneOptions o;
    if (a.compare(0, case_flag.size(), case_flag) == 0) {
      o.case_file = a.substr(case_flag.size());
      beds.push_back(o);
    } else if (a.compare(0, grains_flag.size(), grains_flag) == 0) {
      lattice_given = true;
      std::stringstream list(a.substr(grains_flag.size()));
      for (std::string item; std::getline(list, item, ',');) {
        o.grains = std::atoi(item.c_str());
        if (o.grains < 1) {
          std::fprintf(stderr, "odem_micro: %s: expected grain counts >= 1\n", a.c_str());
          std::exit(2);
        }
        beds.push_back(o);
      }
    } else {
      argv[kept++] = argv[k];
    }
  }
  argc = kept;
  if (beds.empty() && !lattice_given)
    for (int n : {8000, 50000}) {
      SceneOptions o;
      o.grains = n;
      beds.push_back(o);
    }
  return beds;
}

}  // namespace
}  // namespace odem::perf

int main(int argc, char** argv) {
  for (const auto& bed : odem::perf::take_scene_flags(argc, argv))
    odem::perf::register_benchmarks(bed);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  try {  // scenes are built when their first benchmark runs: a bad --case shows up here
    benchmark::RunSpecifiedBenchmarks();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "odem_micro: %s\n", e.what());
    return 2;
  }
  benchmark::Shutdown();
  return 0;
}
