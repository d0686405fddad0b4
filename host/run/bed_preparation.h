// Bed preparation: a case that pours and settles grains (the paper pours them into the steel
// container), then the grains above a cut height are removed for a flat surface, and the result is
// cached as an HDF5 snapshot that every impact run reuses ([prepare] in the case file).
#pragma once
#include <string>

#include "host/engine/config.h"
#include "host/engine/particle_state.h"

namespace odem {

struct BedReport {
  std::size_t grains = 0;          // after the cut
  std::size_t removed = 0;         // grains removed above the cut
  double surface_z = 0.0;          // mean top of the surface grains (m)
  double surface_roughness = 0.0;  // RMS of the top-surface height over cells of 2 mean diameters
  double packing_fraction = 0.0;   // grain volume / volume of the inner region (see .cpp)
  double coordination_number = 0.0;  // 2 contacts / grains at the end of settling (before the cut)
  double kinetic_energy = 0.0;     // J, at the end of settling
};

// Runs spec.bed_case, cuts at spec.cut_height and writes spec.bed_file (atomically) with a report
// beside it (bed_file + ".json"). Throws InputError / RunError / OutputError.
void prepare_bed(const PrepareSpec& spec);

// Removes the grains whose centre is above `cut_height`; returns how many.
std::size_t cut_bed(ParticleState& bed, double cut_height);

// Surface height, roughness and packing fraction of a bed in a vertical cylinder of radius
// `container_radius` about the z axis through (cx, cy).
BedReport describe_bed(const ParticleState& bed, double cx, double cy, double container_radius);

}  // namespace odem
