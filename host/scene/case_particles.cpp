// The particle blocks of a case file: [[particles]] (inline or from a file, optionally
// replicated), [[random_grains]] (host/scene/grain_generator.h) and [[agglomerate]]
// (host/scene/agglomerate.h), each checked to start inside the domain and clear of the walls.
// cases/README.md documents every key.
#include "host/scene/case_particles.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "kernels/core/particle_flags.h"
#include "host/io/particle_file.h"
#include "host/scene/agglomerate.h"
#include "host/scene/grain_generator.h"

namespace odem::case_toml {
namespace {

namespace fs = std::filesystem;
// The kernels index particles with an int.
constexpr int64_t kMaxParticles = std::numeric_limits<int>::max();

// Values given per particle: a list with one entry per particle, a list of one entry for all,
// or (when `bare` says the value is a single entry itself) that entry for all.
template <class T, class ReadOne>
std::vector<T> per_particle(const Value& v, std::size_t n, bool bare, ReadOne read_one) {
  if (bare) return std::vector<T>(n, read_one(v));
  const std::vector<Value> items = v.elements();
  if (items.size() == 1) return std::vector<T>(n, read_one(items[0]));
  if (items.size() != n)
    v.fail("has " + std::to_string(items.size()) + " entries; expected " + std::to_string(n) +
           " (one per particle) or 1 (for all)");
  std::vector<T> out;
  for (const Value& item : items) out.push_back(read_one(item));
  return out;
}

// radius = 0.1, [0.1] or [r0, r1, ...].
std::vector<double> per_particle_radii(const Value& v, std::size_t n) {
  return per_particle<double>(v, n, v.node().is_number(),
                              [](const Value& r) { return r.number(kPositive); });
}

// velocity = [vx, vy, vz], [[vx, vy, vz]] or [[...], [...], ...].
std::vector<Vec3> per_particle_vectors(const Value& v, std::size_t n) {
  const toml::array* a = v.node().as_array();
  const bool bare = a && !a->empty() && !a->get(0)->is_array();
  return per_particle<Vec3>(v, n, bare, [](const Value& x) { return x.vec3(); });
}

// A particle must start inside the domain and clear of every wall; `at` is where it was given.
void check_start_position(const SimulationConfig& config, std::size_t gid, Vec3 x, double r,
                          const Value& at) {
  const Vec3 lo = config.domain_min, hi = config.domain_max;
  const std::string particle = "particle " + std::to_string(gid) + " at " + format_vector(x);
  if (x.x < lo.x || x.y < lo.y || x.z < lo.z || x.x > hi.x || x.y > hi.y || x.z > hi.z)
    at.fail(particle + " is outside the domain " + format_vector(lo) + " .. " + format_vector(hi));
  for (const WallSpec& w : config.walls) {
    double distance = 0.0;
    Vec3 normal{};
    if (wall_distance(w.wall, x, distance, normal) &&
        distance < r * (1.0 - config.max_start_overlap))
      at.fail(particle + " with radius " + format_number(r) + " overlaps " + w.name +
              " by more than " + format_number(100 * config.max_start_overlap) +
              " % of its radius (simulation.max_start_overlap): its centre is " +
              format_number(distance) + " m from the wall surface");
  }
}

// `replicate = [nx, ny, nz]` tiles the block's particles nx x ny x nz times (as LAMMPS'
// `replicate`), copy (i, j, k) shifted by (i dx, j dy, k dz); `replicate_spacing` gives
// [dx, dy, dz], by default the extent of the particles, surfaces included (copies side by side).
void replicate_particles(const Table& block, const Value& counts, ParticleFileData& data) {
  int64_t n[3];
  const std::vector<Value> c = counts.elements(3, "integers");
  for (int a = 0; a < 3; ++a) n[a] = c[a].integer(1);
  const double copies = static_cast<double>(n[0]) * n[1] * n[2];
  if (copies * static_cast<double>(data.size()) > 1e8) counts.fail("more than 1e8 particles");
  Vec3 lo{kInf, kInf, kInf}, hi{-kInf, -kInf, -kInf};
  for (std::size_t k = 0; k < data.size(); ++k) {
    const Vec3 x = data.position[k];
    const double r = data.radius[k];
    lo = {std::min(lo.x, x.x - r), std::min(lo.y, x.y - r), std::min(lo.z, x.z - r)};
    hi = {std::max(hi.x, x.x + r), std::max(hi.y, x.y + r), std::max(hi.z, x.z + r)};
  }
  Vec3 spacing = hi - lo;
  if (const auto s = block.find("replicate_spacing")) {
    const std::vector<Value> d = s->elements(3, "numbers");
    spacing = {d[0].number(kPositive), d[1].number(kPositive), d[2].number(kPositive)};
  }
  const ParticleFileData one = data;
  data = ParticleFileData{};
  for (int64_t k = 0; k < n[2]; ++k)
    for (int64_t j = 0; j < n[1]; ++j)
      for (int64_t i = 0; i < n[0]; ++i) {
        const Vec3 shift{i * spacing.x, j * spacing.y, k * spacing.z};
        for (std::size_t p = 0; p < one.size(); ++p) {
          data.position.push_back(one.position[p] + shift);
          data.radius.push_back(one.radius[p]);
          data.velocity.push_back(one.velocity[p]);
          data.angular_velocity.push_back(one.angular_velocity[p]);
        }
      }
}

void read_particle_block(const Table& block, const fs::path& base_dir, SimulationConfig& config) {
  const int material = material_reference(block.get("material"), config);
  ParticleFileData data;
  const auto file = block.find("file");
  std::vector<Value> positions;  // inline positions, for messages
  if (file) {
    block.forbid("position", "not allowed together with 'file' (the file gives the positions)");
    block.forbid("radius", "not allowed together with 'file' (the file gives the radii)");
    const std::string path = resolve_path(base_dir, file->string());
    if (!fs::is_regular_file(path)) file->fail("file not found: " + path);
    try {
      data = read_particle_file(path);
    } catch (const InputError& e) {
      file->fail(e.what());
    }
  } else {
    if (!block.has("position")) block.missing("position", " (or give 'file')");
    positions = block.get("position").elements();
    if (positions.empty()) block.get("position").fail("must list at least one position");
    for (const Value& p : positions) data.position.push_back(p.vec3());
    data.radius = per_particle_radii(block.get("radius"), positions.size());
    data.velocity.assign(positions.size(), Vec3{0, 0, 0});
    data.angular_velocity.assign(positions.size(), Vec3{0, 0, 0});
  }
  if (const auto v = block.find("velocity")) data.velocity = per_particle_vectors(*v, data.size());
  if (const auto w = block.find("angular_velocity"))
    data.angular_velocity = per_particle_vectors(*w, data.size());
  if (const auto r = block.find("replicate"))
    replicate_particles(block, *r, data);
  else
    block.forbid("replicate_spacing", "only together with 'replicate'");

  for (std::size_t k = 0; k < data.size(); ++k) {  // a replicated copy names its original
    check_start_position(config, config.particles.size(), data.position[k], data.radius[k],
                         file ? *file : positions[k % positions.size()]);
    config.particles.add(material, data.radius[k], data.position[k], data.velocity[k],
                         data.angular_velocity[k]);
  }
}

// `added` more particles from the block at `at`: the case must stay within kMaxParticles.
void check_particle_count(const SimulationConfig& config, int64_t added, const Value& at) {
  if (added > kMaxParticles - static_cast<int64_t>(config.particles.size()))
    at.fail("more than " + std::to_string(kMaxParticles) +
            " particles in all (the engine's limit)");
}

// The generator lays out whole layers of lattice sites (pitch 1.05 diameter_max) and counts the
// layers: a region so wide or so high that they would take gigabytes or overflow is refused (the
// paper's bed is 85 sites across and 190 layers high).
constexpr double kMaxLatticeSitesAcross = 2000, kMaxLatticeLayers = 1e9;

void check_lattice_extent(const Value& region, double width, double height, double diameter_max) {
  const double pitch = kGrainLatticePitch * diameter_max;
  if (!(width / pitch <= kMaxLatticeSitesAcross))
    region.fail("the region is " + format_number(std::floor(width / pitch)) +
                " lattice sites (1.05 diameter_max) wide; at most " +
                format_number(kMaxLatticeSitesAcross));
  if (!(height / pitch <= kMaxLatticeLayers))
    region.fail("the region is " + format_number(std::floor(height / pitch)) +
                " lattice layers (1.05 diameter_max) high; at most " +
                format_number(kMaxLatticeLayers));
}

// [[random_grains]]: grains on a jittered lattice in a region (host/scene/grain_generator.h).
void read_random_grains_block(const Table& block, SimulationConfig& config) {
  const int material = material_reference(block.get("material"), config);
  RandomGrainsSpec spec;
  const Value count = block.get("count");
  spec.count = count.integer(1);
  check_particle_count(config, spec.count, count);
  const Value mean = block.get("diameter_mean");
  spec.diameter_mean = mean.number(kPositive);
  spec.diameter_std = block.number_or("diameter_std", 0.0, kNonNegative);
  for (const char* key : {"diameter_min", "diameter_max"})
    if (spec.diameter_std > 0.0 && !block.has(key)) block.missing(key, " (diameter_std > 0)");
  spec.diameter_min = block.number_or("diameter_min", spec.diameter_mean, kPositive);
  spec.diameter_max = block.number_or("diameter_max", spec.diameter_mean, kPositive);
  if (spec.diameter_max < spec.diameter_min)
    block.get("diameter_max")
        .fail("must be >= diameter_min = " + format_number(spec.diameter_min));
  if (spec.diameter_mean < spec.diameter_min || spec.diameter_mean > spec.diameter_max)
    mean.fail("must be in [diameter_min, diameter_max] = [" + format_number(spec.diameter_min) +
              ", " + format_number(spec.diameter_max) + "]");
  // Drawn by rejection from the truncated Gaussian: one much wider than [min, max] is uniform
  // there in effect and takes ~std / (max - min) draws per grain (forever when min = max).
  const double widest_std = 10.0 * (spec.diameter_max - spec.diameter_min);
  if (spec.diameter_std > widest_std)
    block.get("diameter_std")
        .fail("must be at most 10 (diameter_max - diameter_min) = " + format_number(widest_std));
  const Value region = block.get("region");
  if (choice(region, {"cylinder", "box"}) == 0) {
    for (const char* key : {"min", "max"}) block.forbid(key, "not used by a cylinder region");
    spec.region = RandomGrainsSpec::Region::cylinder;
    const std::vector<double> center = block.get("center").numbers(2);
    spec.center_x = center[0];
    spec.center_y = center[1];
    spec.radius = block.get("radius").number(kPositive);
    spec.z_min = block.get("z_min").number();
    const Value z_max = block.get("z_max");
    spec.z_max = z_max.number();
    if (!(spec.z_min < spec.z_max)) z_max.fail("z_min must be < z_max");
    check_lattice_extent(region, 2.0 * spec.radius, spec.z_max - spec.z_min, spec.diameter_max);
  } else {
    for (const char* key : {"center", "radius", "z_min", "z_max"})
      block.forbid(key, "not used by a box region");
    spec.region = RandomGrainsSpec::Region::box;
    read_box(block, "min", spec.box_min, spec.box_max);
    const Vec3 extent = spec.box_max - spec.box_min;
    check_lattice_extent(region, std::max(extent.x, extent.y), extent.z, spec.diameter_max);
  }
  const auto v = block.find("velocity");
  const Vec3 velocity = v ? v->vec3() : Vec3{0, 0, 0};
  if (const auto seed = block.find("seed")) spec.seed = static_cast<uint64_t>(seed->integer(0));
  GeneratedGrains grains;
  try {
    grains = generate_random_grains(spec);
  } catch (const InputError& e) {
    count.fail(e.what());
  }
  for (std::size_t k = 0; k < grains.size(); ++k) {
    check_start_position(config, config.particles.size(), grains.position[k], grains.radius[k],
                         region);
    config.particles.add(material, grains.radius[k], grains.position[k], velocity);
  }
}

// An agglomerate is a dense packing (the paper's: 0.51). Far below this its grains hardly touch:
// the generator's rattler pass would glue them together one group at a time (each pass over all
// pairs) and its cell grid would span mostly empty space.
constexpr double kAgglomerateMinPackingFraction = 0.1;

// [[agglomerate]]: a bonded, packed sphere of grains (host/scene/agglomerate.h).
void read_agglomerate_block(const Table& block, SimulationConfig& config) {
  const int material = material_reference(block.get("material"), config);
  AgglomerateSpec spec;
  spec.density = config.materials[material].density;
  const Value grains = block.get("grains");
  spec.grains = grains.integer(1);
  check_particle_count(config, spec.grains, grains);
  spec.grain_radius = block.get("grain_radius").number(kPositive);
  const Value diameter = block.get("diameter");
  spec.diameter = diameter.number(kPositive);
  if (!(spec.diameter > 2.0 * spec.grain_radius))
    diameter.fail("must be > 2 grain_radius = " + format_number(2.0 * spec.grain_radius));
  const double phi =
      static_cast<double>(spec.grains) * std::pow(spec.grain_radius / (0.5 * spec.diameter), 3);
  if (!(phi >= kAgglomerateMinPackingFraction))
    grains.fail("packing fraction grains * grain_radius^3 / (diameter/2)^3 = " +
                format_number(phi) + " is below " + format_number(kAgglomerateMinPackingFraction) +
                ": the grains would hardly touch (lower the diameter)");
  if (phi > kAgglomerateMaxPackingFraction)
    grains.fail("packing fraction grains * grain_radius^3 / (diameter/2)^3 = " +
                format_number(phi) + " is above " +
                format_number(kAgglomerateMaxPackingFraction) +
                ", the densest random packing the generator makes");
  const Value center = block.get("center");
  spec.center = center.vec3();
  if (const auto v = block.find("velocity")) spec.velocity = v->vec3();
  if (const auto axis = block.find("spin_axis")) {
    spec.spin_axis = axis->vec3();
    if (norm(spec.spin_axis) == 0.0) axis->fail("must not be the zero vector");
  }
  if (const auto ratio = block.find("spin_energy_ratio")) {
    spec.spin_energy_ratio = ratio->number(kNonNegative);
    if (spec.spin_energy_ratio > 0.0 && norm(spec.velocity) == 0.0)
      ratio->fail("needs a nonzero velocity (the spin energy is this ratio times 1/2 M |v|^2)");
  }
  spec.bond_gap = block.number_or("bond_gap", spec.bond_gap, Range{0.0, 1.0, true, true});
  if (const auto seed = block.find("seed")) spec.seed = static_cast<uint64_t>(seed->integer(0));
  Agglomerate a;
  try {
    a = generate_agglomerate(spec);
  } catch (const InputError& e) {
    grains.fail(e.what());
  }
  const std::size_t first = config.particles.size();
  if (const auto o =
          find_agglomerate_overlap(config.particles, first, a, spec.center, spec.diameter))
    center.fail("grain " + std::to_string(o->grain) + " (particle " +
                std::to_string(first + o->grain) + ") at " +
                format_vector(a.position[o->grain]) + " overlaps particle " +
                std::to_string(o->particle) + " at " +
                format_vector(config.particles.position[o->particle]) + ": centre distance " +
                format_number(o->distance) + " m < sum of radii " + format_number(o->contact) +
                " m");
  for (std::size_t k = 0; k < a.size(); ++k) {
    check_start_position(config, first + k, a.position[k], a.grain_radius, center);
    config.particles.add(material, a.grain_radius, a.position[k], a.velocity[k],
                         a.angular_velocity, kFlagProjectile);
  }
  for (const auto& [i, j] : a.bonds)
    config.bonds.push_back(BondSpec{static_cast<int64_t>(first) + i,
                                    static_cast<int64_t>(first) + j});
  a.report.first_id = static_cast<int64_t>(first);
  config.agglomerates.push_back(a.report);
}

}  // namespace

// Global ids: [[particles]] blocks first, then [[random_grains]], then [[agglomerate]], each kind
// in file order.
void read_particles(const Table& root, const fs::path& base_dir, SimulationConfig& config) {
  const auto blocks = root.tables(
      "particles", {"material", "file", "position", "radius", "velocity", "angular_velocity",
                    "replicate", "replicate_spacing"});
  for (const Table& block : blocks) read_particle_block(block, base_dir, config);
  for (const Table& block : root.tables(
           "random_grains", {"material", "count", "diameter_mean", "diameter_std", "diameter_min",
                             "diameter_max", "region", "center", "radius", "z_min", "z_max",
                             "min", "max", "velocity", "seed"}))
    read_random_grains_block(block, config);
  for (const Table& block : root.tables(
           "agglomerate", {"material", "grains", "grain_radius", "diameter", "center",
                           "velocity", "spin_axis", "spin_energy_ratio", "bond_gap", "seed"}))
    read_agglomerate_block(block, config);
  if (config.particles.size() == 0)
    root.fail("at least one [[particles]] block is required (or [[random_grains]], "
              "[[agglomerate]])");
}

}  // namespace odem::case_toml
