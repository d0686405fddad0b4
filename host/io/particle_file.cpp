#include "host/io/particle_file.h"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "host/common/errors.h"
#include "host/io/snapshot.h"

namespace odem {
namespace {

// One number of a text line; false unless the whole token is a finite number.
bool parse_number(const std::string& token, double& value) {
  const char* first = token.data();
  const char* last = first + token.size();
  if (first != last && *first == '+') ++first;
  const auto [end, error] = std::from_chars(first, last, value);
  return error == std::errc() && end == last && std::isfinite(value);
}

ParticleFileData read_text_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError("cannot open particle file '" + path + "'");
  ParticleFileData data;
  std::string line;
  for (long line_number = 1; std::getline(in, line); ++line_number) {
    const std::string content = line.substr(0, line.find('#'));
    std::istringstream tokens(content);
    std::vector<std::string> words;
    for (std::string w; tokens >> w;) words.push_back(w);
    if (words.empty()) continue;

    const std::string where = path + ":" + std::to_string(line_number) + ": ";
    if (words.size() != 4)
      throw InputError(where + "expected 4 numbers 'x y z radius', got " +
                       std::to_string(words.size()) + " fields: '" + content + "'");
    double v[4];
    for (int k = 0; k < 4; ++k)
      if (!parse_number(words[k], v[k]))
        throw InputError(where + "'" + words[k] + "' is not a finite number");
    if (v[3] <= 0.0) throw InputError(where + "radius " + words[3] + " must be > 0");
    data.position.push_back({v[0], v[1], v[2]});
    data.radius.push_back(v[3]);
  }
  if (in.bad()) throw InputError("error reading particle file '" + path + "'");
  if (data.size() == 0) throw InputError("particle file '" + path + "' has no particles");
  data.velocity.assign(data.size(), Vec3{0, 0, 0});
  data.angular_velocity.assign(data.size(), Vec3{0, 0, 0});
  return data;
}

ParticleFileData read_snapshot_file(const std::string& path) {
  ParticleState s = read_snapshot(path);
  if (s.size() == 0) throw InputError("snapshot '" + path + "' has no particles");
  for (std::size_t i = 0; i < s.size(); ++i)
    if (!(s.radius[i] > 0.0))
      throw InputError("snapshot '" + path + "': particle " + std::to_string(s.id[i]) +
                       " has radius " + std::to_string(s.radius[i]) + " (must be > 0)");
  return {std::move(s.position), std::move(s.radius), std::move(s.velocity),
          std::move(s.angular_velocity)};
}

}  // namespace

ParticleFileData read_particle_file(const std::string& path) {
  const std::string extension = std::filesystem::path(path).extension().string();
  if (extension == ".txt") return read_text_file(path);
  if (extension == ".h5") return read_snapshot_file(path);
  throw InputError("particle file '" + path + "': unsupported type '" + extension +
                   "' (use .txt with columns x y z radius, or an odem .h5 snapshot)");
}

}  // namespace odem
