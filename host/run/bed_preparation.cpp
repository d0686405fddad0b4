#include "host/run/bed_preparation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>

#include "host/common/atomic_file.h"
#include "host/scene/case_file.h"
#include "host/common/errors.h"
#include "host/common/mpi_context.h"
#include "host/run/run_driver.h"
#include "host/io/snapshot.h"

namespace odem {

std::size_t cut_bed(ParticleState& bed, double cut_height) {
  ParticleState kept;
  for (std::size_t i = 0; i < bed.size(); ++i) {
    if (bed.position[i].z > cut_height) continue;
    kept.id.push_back(static_cast<int64_t>(kept.size()));
    kept.position.push_back(bed.position[i]);
    kept.velocity.push_back(bed.velocity[i]);
    kept.angular_velocity.push_back(bed.angular_velocity[i]);
    kept.force.push_back(bed.force[i]);
    kept.torque.push_back(bed.torque[i]);
    kept.radius.push_back(bed.radius[i]);
    kept.material.push_back(bed.material[i]);
    kept.flags.push_back(bed.flags[i]);
  }
  const std::size_t removed = bed.size() - kept.size();
  bed = std::move(kept);
  return removed;
}

// The surface is the top (z + r) of the highest grain in each square cell of two mean diameters;
// cells whose centre is within two diameters of the wall are left out. The packing fraction is the
// grain volume with centres inside the cylinder of radius R - 2 d_mean between 0.1 and 0.8 of the
// surface height, over that volume (the convention of the reference beds' README).
BedReport describe_bed(const ParticleState& bed, double cx, double cy, double container_radius) {
  BedReport r;
  r.grains = bed.size();
  if (bed.size() == 0) return r;
  double d_mean = 0.0;
  for (double x : bed.radius) d_mean += 2.0 * x;
  d_mean /= static_cast<double>(bed.size());
  const double cell = 2.0 * d_mean;
  const double inner = container_radius - 2.0 * d_mean;
  std::map<std::pair<long, long>, double> top;
  for (std::size_t i = 0; i < bed.size(); ++i) {
    const double dx = bed.position[i].x - cx, dy = bed.position[i].y - cy;
    const std::pair<long, long> key{std::lround(std::floor(dx / cell)),
                                    std::lround(std::floor(dy / cell))};
    const double h = bed.position[i].z + bed.radius[i];
    auto it = top.find(key);
    if (it == top.end() || h > it->second) top[key] = h;
  }
  double sum = 0.0, sum2 = 0.0;
  long cells = 0;
  for (const auto& [key, h] : top) {
    const double x = (key.first + 0.5) * cell, y = (key.second + 0.5) * cell;
    if (std::hypot(x, y) > inner) continue;
    sum += h;
    sum2 += h * h;
    ++cells;
  }
  if (cells > 0) {
    r.surface_z = sum / cells;
    r.surface_roughness = std::sqrt(std::max(0.0, sum2 / cells - r.surface_z * r.surface_z));
  }
  const double z_lo = 0.1 * r.surface_z, z_hi = 0.8 * r.surface_z;
  double grain_volume = 0.0;
  for (std::size_t i = 0; i < bed.size(); ++i) {
    const Vec3 x = bed.position[i];
    if (x.z < z_lo || x.z > z_hi || std::hypot(x.x - cx, x.y - cy) > inner) continue;
    grain_volume += 4.0 / 3.0 * M_PI * std::pow(bed.radius[i], 3);
  }
  const double region = M_PI * inner * inner * (z_hi - z_lo);
  r.packing_fraction = region > 0 ? grain_volume / region : 0.0;
  return r;
}

namespace {

// The container: the first cylinder wall of the bed case.
const Wall& container_of(const SimulationConfig& c) {
  for (const WallSpec& w : c.walls)
    if (w.wall.type == kWallCylinder) return w.wall;
  throw InputError(c.case_file + ": a bed case needs a cylinder wall (the container)");
}


// The settled bed cut flat, with its report, written (atomically) where the spec says.
void write_bed(const PrepareSpec& spec, const Wall& container, const RunResult& settled) {
  ParticleState bed = read_snapshot(settled.final_snapshot);
  const std::size_t before = bed.size();
  const std::size_t removed = cut_bed(bed, spec.cut_height);
  for (Vec3& v : bed.velocity) v = {0, 0, 0};
  for (Vec3& w : bed.angular_velocity) w = {0, 0, 0};
  BedReport report = describe_bed(bed, container.cx, container.cy, container.radius);
  report.removed = removed;
  const auto& counts = settled.summary.at("counts");
  report.coordination_number = 2.0 * counts.at("contacts").get<double>() / before;
  report.kinetic_energy = settled.summary.at("kinetic_energy").at("total").get<double>();

  ensure_directory(std::filesystem::path(spec.bed_file).parent_path().string());
  write_snapshot(spec.bed_file, bed, 0.0, 0);
  const nlohmann::json j = {{"bed_case", spec.bed_case},
                            {"grains", report.grains},
                            {"removed_above_cut", report.removed},
                            {"cut_height", spec.cut_height},
                            {"surface_z", report.surface_z},
                            {"surface_roughness", report.surface_roughness},
                            {"packing_fraction", report.packing_fraction},
                            {"coordination_number", report.coordination_number},
                            {"kinetic_energy_at_end_of_settling", report.kinetic_energy}};
  write_file_atomically(spec.bed_file + ".json", j.dump(2) + "\n");
  std::fprintf(stderr,
               "odem: bed ready: %zu grains (%zu removed above %.4g m), surface at %.4g m "
               "(roughness %.2g m), packing fraction %.3f, coordination %.2f\n",
               report.grains, report.removed, spec.cut_height, report.surface_z,
               report.surface_roughness, report.packing_fraction, report.coordination_number);
}

}  // namespace

// On several MPI ranks every rank takes part in the settling run; rank 0 cuts and writes the
// bed, and every rank returns once it is written (each then reads it as the case's particles).
void prepare_bed(const PrepareSpec& spec) {
  if (mpi().is_root())
    std::fprintf(stderr, "odem: preparing the bed %s with %s\n", spec.bed_file.c_str(),
                 spec.bed_case.c_str());
  SimulationConfig bed_case = load_case_file(spec.bed_case);
  const Wall container = container_of(bed_case);
  bed_case.output.dir = spec.bed_file + ".run";
  const RunResult settled = run_case(bed_case, RunOptions{});
  if (mpi().is_root()) write_bed(spec, container, settled);
  mpi().barrier();
}

}  // namespace odem
