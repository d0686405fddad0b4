#include "host/io/snapshot.h"

#include <cstring>
#include <iomanip>
#include <sstream>
#include <type_traits>
#include <utility>

#include "host/common/atomic_file.h"
#include "host/common/errors.h"
#include "host/common/hdf5_file.h"
#include "host/io/snapshot_layout.h"

namespace odem {

static_assert(sizeof(Vec3) == 3 * sizeof(double) && std::is_standard_layout_v<Vec3>,
              "a std::vector<Vec3> is written as an N x 3 array of doubles");

using hdf5::FileImageWriter;
using hdf5::FileReader;
using hdf5::QuietHdf5;

namespace {

constexpr const char* kFormat = "odem-snapshot";
constexpr int32_t kVersion = 1;

bool lengths_consistent(const ParticleState& s) {
  const std::size_t n = s.id.size();
  return s.position.size() == n && s.velocity.size() == n && s.angular_velocity.size() == n &&
         s.force.size() == n && s.torque.size() == n && s.radius.size() == n &&
         s.material.size() == n && s.flags.size() == n;
}

std::string snapshot_image(const std::string& path, const ParticleState& state, double time,
                           long step, const BondState* bonds) {
  const std::size_t bytes_per_particle = sizeof(int64_t) + 5 * sizeof(Vec3) + sizeof(double) +
                                         2 * sizeof(int32_t);
  FileImageWriter out(path, state.size() * bytes_per_particle + (64 << 10), "snapshot");
  write_snapshot_attributes(out, time, step);
  out.begin_group("particles");
  out.column("id", state.id);
  out.vectors("position", state.position);
  out.vectors("velocity", state.velocity);
  out.vectors("angular_velocity", state.angular_velocity);
  out.vectors("force", state.force);
  out.vectors("torque", state.torque);
  out.column("radius", state.radius);
  out.column("material", state.material);
  out.column("flags", state.flags);
  out.end_group();
  if (bonds && bonds->size() > 0) {
    out.begin_group("bonds");
    out.column("a", bonds->a);
    out.column("b", bonds->b);
    out.column("broken_step", bonds->broken_step);
    out.end_group();
  }
  return out.finish();
}


}  // namespace

void write_snapshot_attributes(hdf5::FileWriter& out, double time, long step) {
  out.string_attribute("format", kFormat);
  out.attribute<int32_t>("version", kVersion);
  out.string_attribute("odem_version", ODEM_VERSION);  // the odem that wrote it
  out.attribute<double>("time", time);
  out.attribute<int64_t>("step", step);
}

namespace {

std::string xml_escaped(const std::string& text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

}  // namespace

void write_snapshot(const std::string& path, const ParticleState& state, double time, long step,
                    const BondState* bonds) {
  if (!lengths_consistent(state)) {
    throw OutputError("cannot write snapshot " + path + ": the particle arrays differ in length");
  }
  if (bonds && (bonds->b.size() != bonds->size() || bonds->broken_step.size() != bonds->size())) {
    throw OutputError("cannot write snapshot " + path + ": the bond arrays differ in length");
  }
  QuietHdf5 quiet;
  write_file_atomically(path, snapshot_image(path, state, time, step, bonds));
}

BondState read_snapshot_bonds(const std::string& path) {
  QuietHdf5 quiet;
  FileReader in(path, "snapshot");
  BondState bonds;
  if (!in.has_group("bonds")) return bonds;
  in.open_group("bonds");
  in.column("a", bonds.a);
  in.column("b", bonds.b);
  in.column("broken_step", bonds.broken_step);
  if (bonds.b.size() != bonds.a.size() || bonds.broken_step.size() != bonds.a.size())
    throw InputError("snapshot " + path + ": the datasets of /bonds differ in length");
  return bonds;
}

ParticleState read_snapshot(const std::string& path, double* time, long* step) {
  QuietHdf5 quiet;
  FileReader in(path, "snapshot");
  const std::string format = in.string_attribute("format");
  if (format != kFormat) {
    throw InputError("snapshot " + path + ": attribute 'format' is '" + format + "', expected '" +
                     kFormat + "'");
  }
  const int32_t version = in.attribute<int32_t>("version");
  if (version != kVersion) {
    throw InputError("snapshot " + path + ": unsupported version " + std::to_string(version) +
                     " (this odem reads version " + std::to_string(kVersion) + ")");
  }
  const double snapshot_time = in.attribute<double>("time");
  const int64_t snapshot_step = in.attribute<int64_t>("step");

  ParticleState state;
  in.open_group("particles");
  in.column("id", state.id);
  in.vectors("position", state.position);
  in.vectors("velocity", state.velocity);
  in.vectors("angular_velocity", state.angular_velocity);
  in.vectors("force", state.force);
  in.vectors("torque", state.torque);
  in.column("radius", state.radius);
  in.column("material", state.material);
  in.column("flags", state.flags);
  if (time) *time = snapshot_time;
  if (step) *step = static_cast<long>(snapshot_step);
  return state;
}

void write_xdmf(const std::string& path, const std::vector<SnapshotInfo>& snapshots) {
  struct Field {
    const char* name;
    bool vector;  // N x 3, else N
    const char* number_type;
    int precision;  // bytes
  };
  static const Field kPosition = {"position", true, "Float", 8};
  static const Field kAttributes[] = {
      {"id", false, "Int", 8},        {"radius", false, "Float", 8},
      {"material", false, "Int", 4},  {"flags", false, "Int", 4},
      {"velocity", true, "Float", 8}, {"angular_velocity", true, "Float", 8},
      {"force", true, "Float", 8},    {"torque", true, "Float", 8},
  };

  std::ostringstream xml;
  xml << std::setprecision(17);
  xml << "<?xml version=\"1.0\" ?>\n"
         "<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
         "<Xdmf Version=\"3.0\">\n"
         "  <Domain>\n"
         "    <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (const SnapshotInfo& s : snapshots) {
    const std::string n = std::to_string(s.particles);
    auto data_item = [&](const Field& f) {
      xml << "          <DataItem Dimensions=\"" << n << (f.vector ? " 3" : "")
          << "\" NumberType=\"" << f.number_type << "\" Precision=\"" << f.precision
          << "\" Format=\"HDF\">" << xml_escaped(s.file) << ":/particles/" << f.name
          << "</DataItem>\n";
    };
    xml << "      <Grid Name=\"step " << s.step << "\" GridType=\"Uniform\">\n"
        << "        <Time Value=\"" << s.time << "\"/>\n"
        << "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n
        << "\" NodesPerElement=\"1\"/>\n"
        << "        <Geometry GeometryType=\"XYZ\">\n";
    data_item(kPosition);
    xml << "        </Geometry>\n";
    for (const Field& f : kAttributes) {
      xml << "        <Attribute Name=\"" << f.name << "\" AttributeType=\""
          << (f.vector ? "Vector" : "Scalar") << "\" Center=\"Node\">\n";
      data_item(f);
      xml << "        </Attribute>\n";
    }
    xml << "      </Grid>\n";
  }
  xml << "    </Grid>\n"
         "  </Domain>\n"
         "</Xdmf>\n";
  write_file_atomically(path, xml.str());
}

}  // namespace odem
