// The particle blocks of a case file ([[particles]], [[random_grains]], [[agglomerate]]):
// host/scene/case_particles.cpp.
#pragma once
#include <filesystem>

#include "host/engine/config.h"
#include "host/scene/case_toml.h"

namespace odem::case_toml {

// Global ids: [[particles]] blocks first, then [[random_grains]], then [[agglomerate]], each kind
// in file order.
void read_particles(const Table& root, const std::filesystem::path& base_dir,
                    SimulationConfig& config);

}  // namespace odem::case_toml
