// Particle files named by a [[particles]] block's `file` key (cases/README.md):
//   .txt  one particle per line, columns `x y z radius` in metres, whitespace separated;
//         lines starting with '#' (and anything after a '#') are comments, blank lines skipped
//   .h5   a snapshot written by odem (host/io/snapshot.h), read in global-id order
#pragma once
#include <string>
#include <vector>

#include "kernels/core/vec3.h"

namespace odem {

struct ParticleFileData {
  std::vector<Vec3> position;
  std::vector<double> radius;
  std::vector<Vec3> velocity, angular_velocity;  // zero for .txt files
  std::size_t size() const { return radius.size(); }
};

// Reads the file by its extension. Throws InputError naming the file (and for .txt the line).
ParticleFileData read_particle_file(const std::string& path);

}  // namespace odem
