#include "snapshot.h"

#include <fcntl.h>
#include <hdf5.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <iomanip>
#include <sstream>
#include <type_traits>
#include <utility>

#include "atomic_file.h"
#include "errors.h"

namespace odem {

static_assert(sizeof(Vec3) == 3 * sizeof(double) && std::is_standard_layout_v<Vec3>,
              "a std::vector<Vec3> is written as an N x 3 array of doubles");

namespace {

constexpr const char* kFormat = "odem-snapshot";
constexpr const char* kCheckpointFormat = "odem-checkpoint";
constexpr int32_t kVersion = 1;

// Owns an HDF5 identifier and closes it with the matching H5*close function.
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Handle() { close(); }
  Handle(Handle&& other) noexcept : id_(other.id_), close_(other.close_) { other.id_ = -1; }
  Handle& operator=(Handle&& other) noexcept {
    std::swap(id_, other.id_);
    std::swap(close_, other.close_);
    return *this;
  }
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  herr_t close() {
    const herr_t rc = id_ >= 0 ? close_(id_) : 0;
    id_ = -1;
    return rc;
  }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

// Turns off HDF5's printing of its error stack while alive (we report errors ourselves).
class QuietHdf5 {
 public:
  QuietHdf5() {
    H5Eget_auto2(H5E_DEFAULT, &handler_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietHdf5() { H5Eset_auto2(H5E_DEFAULT, handler_, data_); }
  QuietHdf5(const QuietHdf5&) = delete;
  QuietHdf5& operator=(const QuietHdf5&) = delete;

 private:
  H5E_auto2_t handler_ = nullptr;
  void* data_ = nullptr;
};

// " (<the most specific message on HDF5's error stack>)", or "" when the stack is empty.
std::string hdf5_detail() {
  std::string reason;
  auto innermost = [](unsigned n, const H5E_error2_t* error, void* out) -> herr_t {
    if (n == 0 && error->desc) *static_cast<std::string*>(out) = error->desc;
    return 0;
  };
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, innermost, &reason);
  return reason.empty() ? "" : " (" + reason + ")";
}

// HDF5 memory type, file type and type class of the element types in a snapshot.
template <class T>
struct Hdf5Type;
template <>
struct Hdf5Type<int64_t> {
  static hid_t memory() { return H5T_NATIVE_INT64; }
  static hid_t file() { return H5T_STD_I64LE; }
  static constexpr H5T_class_t type_class = H5T_INTEGER;
};
template <>
struct Hdf5Type<int32_t> {
  static hid_t memory() { return H5T_NATIVE_INT32; }
  static hid_t file() { return H5T_STD_I32LE; }
  static constexpr H5T_class_t type_class = H5T_INTEGER;
};
template <>
struct Hdf5Type<uint8_t> {
  static hid_t memory() { return H5T_NATIVE_UINT8; }
  static hid_t file() { return H5T_STD_U8LE; }
  static constexpr H5T_class_t type_class = H5T_INTEGER;
};
template <>
struct Hdf5Type<double> {
  static hid_t memory() { return H5T_NATIVE_DOUBLE; }
  static hid_t file() { return H5T_IEEE_F64LE; }
  static constexpr H5T_class_t type_class = H5T_FLOAT;
};

bool lengths_consistent(const ParticleState& s) {
  const std::size_t n = s.id.size();
  return s.position.size() == n && s.velocity.size() == n && s.angular_velocity.size() == n &&
         s.force.size() == n && s.torque.size() == n && s.radius.size() == n &&
         s.material.size() == n && s.flags.size() == n;
}

// ---- writing -----------------------------------------------------------------------------

// Builds the snapshot file in memory (HDF5's core driver) and hands back its bytes, which the
// caller writes with write_file_atomically. HDF5 thus never touches the disk: a write error (disk
// full) surfaces as a plain errno from our own write, and never leaves HDF5 with a file it can
// neither flush nor close. The cost is memory: about twice the file size while writing.
class SnapshotWriter {
 public:
  SnapshotWriter(const std::string& path, std::size_t expected_bytes) : path_(path) {
    Handle access(check(H5Pcreate(H5P_FILE_ACCESS), "create file access list"), H5Pclose);
    check(H5Pset_fapl_core(access.get(), expected_bytes, false), "select the in-memory driver");
    file_ = Handle(check(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, access.get()),
                         "create file"),
                   H5Fclose);
  }

  template <class T>
  void attribute(const char* name, T value) {
    write_attribute(name, Hdf5Type<T>::file(), Hdf5Type<T>::memory(), &value);
  }

  void string_attribute(const char* name, const std::string& value) {
    Handle type(check(H5Tcopy(H5T_C_S1), "create string type"), H5Tclose);
    check(H5Tset_size(type.get(), value.size() + 1), "size string type");
    check(H5Tset_strpad(type.get(), H5T_STR_NULLTERM), "terminate string type");
    write_attribute(name, type.get(), type.get(), value.c_str());
  }

  // A group for the datasets that follow; end_group closes it (before finish()).
  void begin_group(const char* name) {
    group_ = Handle(check(H5Gcreate2(file_.get(), name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                          std::string("create group ") + name),
                    H5Gclose);
  }
  void end_group() { check(group_.close(), "close group"); }

  template <class T>
  void column(const char* name, const std::vector<T>& values) {
    const hsize_t dims[1] = {values.size()};
    write_dataset(name, Hdf5Type<T>::file(), Hdf5Type<T>::memory(), 1, dims, values.data());
  }

  // An N x 3 dataset of doubles.
  void vectors(const char* name, const std::vector<Vec3>& values) {
    const hsize_t dims[2] = {values.size(), 3};
    write_dataset(name, Hdf5Type<double>::file(), Hdf5Type<double>::memory(), 2, dims,
                  values.data());
  }

  // The complete file; closes it.
  std::string finish() {
    check(H5Fflush(file_.get(), H5F_SCOPE_GLOBAL), "flush file");
    const ssize_t size = check(H5Fget_file_image(file_.get(), nullptr, 0), "measure file image");
    std::string image(static_cast<std::size_t>(size), '\0');
    check(H5Fget_file_image(file_.get(), image.data(), image.size()), "copy file image");
    check(file_.close(), "close file");
    return image;
  }

 private:
  template <class Id>
  Id check(Id rc, const std::string& what) const {
    if (rc < 0) {
      throw OutputError("cannot write snapshot " + path_ + ": " + what + " failed" + hdf5_detail());
    }
    return rc;
  }

  void write_attribute(const char* name, hid_t file_type, hid_t memory_type, const void* value) {
    const std::string what = std::string("attribute ") + name;
    Handle space(check(H5Screate(H5S_SCALAR), "create dataspace for " + what), H5Sclose);
    Handle attribute(check(H5Acreate2(file_.get(), name, file_type, space.get(), H5P_DEFAULT,
                                      H5P_DEFAULT),
                           "create " + what),
                     H5Aclose);
    check(H5Awrite(attribute.get(), memory_type, value), "write " + what);
    check(attribute.close(), "close " + what);
  }

  void write_dataset(const char* name, hid_t file_type, hid_t memory_type, int rank,
                     const hsize_t* dims, const void* data) {
    const std::string what = std::string("dataset ") + name;
    Handle space(check(H5Screate_simple(rank, dims, nullptr), "create dataspace for " + what),
                 H5Sclose);
    Handle dataset(check(H5Dcreate2(group_.get(), name, file_type, space.get(), H5P_DEFAULT,
                                    H5P_DEFAULT, H5P_DEFAULT),
                         "create " + what),
                   H5Dclose);
    if (dims[0] > 0) {
      check(H5Dwrite(dataset.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data),
            "write " + what);
    }
    check(dataset.close(), "close " + what);
  }

  std::string path_;
  Handle file_{-1, H5Fclose};
  Handle group_{-1, H5Gclose};
};

std::string snapshot_image(const std::string& path, const ParticleState& state, double time,
                           long step, const BondState* bonds) {
  const std::size_t bytes_per_particle = sizeof(int64_t) + 5 * sizeof(Vec3) + sizeof(double) +
                                         2 * sizeof(int32_t);
  SnapshotWriter out(path, state.size() * bytes_per_particle + (64 << 10));
  out.string_attribute("format", kFormat);
  out.attribute<int32_t>("version", kVersion);
  out.attribute<double>("time", time);
  out.attribute<int64_t>("step", step);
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

// ---- reading -----------------------------------------------------------------------------

class SnapshotReader {
 public:
  // `kind` names the file in messages: "snapshot", "checkpoint".
  explicit SnapshotReader(const std::string& path, const char* kind = "snapshot")
      : path_(path), kind_(kind) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
      const int err = errno;
      fail(std::string("cannot open: ") + std::strerror(err));
    }
    ::close(fd);
    if (H5Fis_hdf5(path.c_str()) <= 0) fail("not an HDF5 file");
    file_ = Handle(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
    if (!file_.valid()) fail("cannot open as HDF5" + hdf5_detail());
  }

  std::string string_attribute(const char* name) {
    Handle attribute = open_scalar_attribute(name);
    Handle type(H5Aget_type(attribute.get()), H5Tclose);
    if (!type.valid() || H5Tget_class(type.get()) != H5T_STRING) {
      fail(std::string("attribute '") + name + "' is not a string");
    }
    std::string value;
    if (H5Tis_variable_str(type.get()) > 0) {
      char* text = nullptr;
      if (H5Aread(attribute.get(), type.get(), &text) < 0) unreadable_attribute(name);
      value = text ? text : "";
      H5free_memory(text);
    } else {
      value.assign(H5Tget_size(type.get()), '\0');
      if (H5Aread(attribute.get(), type.get(), value.data()) < 0) unreadable_attribute(name);
      value.resize(std::strlen(value.c_str()));
    }
    return value;
  }

  template <class T>
  T attribute(const char* name) {
    Handle attribute = open_scalar_attribute(name);
    T value{};
    if (H5Aread(attribute.get(), Hdf5Type<T>::memory(), &value) < 0) unreadable_attribute(name);
    return value;
  }

  bool has_group(const char* name) const { return H5Lexists(file_.get(), name, H5P_DEFAULT) > 0; }
  bool has_dataset(const char* name) const { return H5Lexists(group_.get(), name, H5P_DEFAULT) > 0; }

  void open_group(const char* name) {
    if (H5Lexists(file_.get(), name, H5P_DEFAULT) <= 0) fail(std::string("missing group /") + name);
    group_ = Handle(H5Gopen2(file_.get(), name, H5P_DEFAULT), H5Gclose);
    if (!group_.valid()) fail(std::string("/") + name + " is not a group");
    group_name_ = name;
  }

  // The first dataset read fixes the particle count; every later one must match it.
  template <class T>
  void column(const char* name, std::vector<T>& values) {
    read_dataset(name, Hdf5Type<T>::memory(), Hdf5Type<T>::type_class, 1, values);
  }

  // An N x 3 dataset of doubles.
  void vectors(const char* name, std::vector<Vec3>& values) {
    read_dataset(name, Hdf5Type<double>::memory(), Hdf5Type<double>::type_class, 3, values);
  }

  // A byte array of any length (checkpoint blobs: not tied to the group's row count).
  void bytes(const char* name, std::vector<uint8_t>& values) {
    const std::string first = first_dataset_;
    const std::size_t rows = particles_;
    first_dataset_.clear();
    read_dataset(name, Hdf5Type<uint8_t>::memory(), H5T_INTEGER, 1, values);
    first_dataset_ = first;
    particles_ = rows;
  }

 private:
  [[noreturn]] void fail(const std::string& problem) const {
    throw InputError(kind_ + " " + path_ + ": " + problem);
  }
  [[noreturn]] void unreadable_attribute(const char* name) const {
    fail(std::string("cannot read attribute '") + name + "'" + hdf5_detail());
  }

  Handle open_scalar_attribute(const char* name) {
    if (H5Aexists(file_.get(), name) <= 0) fail(std::string("missing attribute '") + name + "'");
    Handle attribute(H5Aopen(file_.get(), name, H5P_DEFAULT), H5Aclose);
    if (!attribute.valid()) unreadable_attribute(name);
    Handle space(H5Aget_space(attribute.get()), H5Sclose);
    if (!space.valid() || H5Sget_simple_extent_npoints(space.get()) != 1) {
      fail(std::string("attribute '") + name + "' is not a single value");
    }
    return attribute;
  }

  // Reads an N (width 1) or N x width dataset into `values` (elements of `width` numbers).
  template <class Element>
  void read_dataset(const char* name, hid_t memory_type, H5T_class_t type_class, hsize_t width,
                    std::vector<Element>& values) {
    const std::string dataset_name = "/" + group_name_ + "/" + name;
    if (H5Lexists(group_.get(), name, H5P_DEFAULT) <= 0) fail("missing dataset " + dataset_name);
    Handle dataset(H5Dopen2(group_.get(), name, H5P_DEFAULT), H5Dclose);
    if (!dataset.valid()) fail(dataset_name + " is not a dataset");

    Handle type(H5Dget_type(dataset.get()), H5Tclose);
    if (!type.valid() || H5Tget_class(type.get()) != type_class) {
      fail("dataset " + dataset_name + " has the wrong type (expected " +
           (type_class == H5T_INTEGER ? "integers" : "floating point numbers") + ")");
    }

    Handle space(H5Dget_space(dataset.get()), H5Sclose);
    const int rank = space.valid() ? H5Sget_simple_extent_ndims(space.get()) : -1;
    const int expected_rank = width == 1 ? 1 : 2;
    hsize_t dims[2] = {0, 0};
    if (rank != expected_rank || H5Sget_simple_extent_dims(space.get(), dims, nullptr) < 0 ||
        (width > 1 && dims[1] != width)) {
      fail("dataset " + dataset_name + " has the wrong shape (expected " +
           (width == 1 ? "[N]" : "[N][" + std::to_string(width) + "]") + ")");
    }
    if (first_dataset_.empty()) {
      first_dataset_ = dataset_name;
      particles_ = dims[0];
    } else if (dims[0] != particles_) {
      fail("inconsistent lengths: dataset " + dataset_name + " has " + std::to_string(dims[0]) +
           " rows, " + first_dataset_ + " has " + std::to_string(particles_));
    }

    values.resize(particles_);
    if (particles_ > 0 &&
        H5Dread(dataset.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0) {
      fail("cannot read dataset " + dataset_name + hdf5_detail());
    }
  }

  std::string path_;
  std::string kind_;
  Handle file_{-1, H5Fclose};
  Handle group_{-1, H5Gclose};
  std::string group_name_;
  std::string first_dataset_;
  std::size_t particles_ = 0;
};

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
  SnapshotReader in(path);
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
  SnapshotReader in(path);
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

void write_checkpoint_file(const std::string& path, const CheckpointData& data) {
  QuietHdf5 quiet;
  std::size_t bytes = 64 << 10;
  for (const auto& [name, blob] : data.blobs) bytes += blob.size() + 1024;
  SnapshotWriter out(path, bytes);
  out.string_attribute("format", kCheckpointFormat);
  out.attribute<int32_t>("version", kVersion);
  for (const auto& [name, value] : data.integers) out.attribute<int64_t>(name.c_str(), value);
  out.begin_group("state");
  for (const auto& [name, blob] : data.blobs) out.column(name.c_str(), blob);
  out.end_group();
  write_file_atomically(path, out.finish());
}

CheckpointData read_checkpoint_file(const std::string& path,
                                    const std::vector<std::string>& integer_names,
                                    const std::vector<std::string>& blob_names,
                                    const std::vector<std::string>& optional_blob_names) {
  QuietHdf5 quiet;
  SnapshotReader in(path, "checkpoint");
  const std::string format = in.string_attribute("format");
  if (format != kCheckpointFormat)
    throw InputError("checkpoint " + path + ": attribute 'format' is '" + format +
                     "', expected '" + kCheckpointFormat + "'");
  const int32_t version = in.attribute<int32_t>("version");
  if (version != kVersion)
    throw InputError("checkpoint " + path + ": unsupported version " + std::to_string(version) +
                     " (this odem reads version " + std::to_string(kVersion) +
                     "); delete it to start the run afresh");
  CheckpointData data;
  for (const std::string& name : integer_names)
    data.integers[name] = in.attribute<int64_t>(name.c_str());
  in.open_group("state");
  for (const std::string& name : blob_names) in.bytes(name.c_str(), data.blobs[name]);
  for (const std::string& name : optional_blob_names)
    if (in.has_dataset(name.c_str())) in.bytes(name.c_str(), data.blobs[name]);
  return data;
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
