// HDF5 files as odem writes and reads them (snapshots, host/io/snapshot.h; checkpoints,
// host/common/checkpoint_file.h): handles that close themselves, the element types, a writer that
// builds the file in memory and a reader whose messages name the file and what is wrong.
#pragma once
#include <fcntl.h>
#include <hdf5.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "host/common/errors.h"
#include "kernels/core/vec3.h"

namespace odem::hdf5 {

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
inline std::string hdf5_detail() {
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
struct Type;
template <>
struct Type<int64_t> {
  static hid_t memory() { return H5T_NATIVE_INT64; }
  static hid_t file() { return H5T_STD_I64LE; }
  static constexpr H5T_class_t type_class = H5T_INTEGER;
};
template <>
struct Type<int32_t> {
  static hid_t memory() { return H5T_NATIVE_INT32; }
  static hid_t file() { return H5T_STD_I32LE; }
  static constexpr H5T_class_t type_class = H5T_INTEGER;
};
template <>
struct Type<uint8_t> {
  static hid_t memory() { return H5T_NATIVE_UINT8; }
  static hid_t file() { return H5T_STD_U8LE; }
  static constexpr H5T_class_t type_class = H5T_INTEGER;
};
template <>
struct Type<double> {
  static hid_t memory() { return H5T_NATIVE_DOUBLE; }
  static hid_t file() { return H5T_IEEE_F64LE; }
  static constexpr H5T_class_t type_class = H5T_FLOAT;
};

// ---- writing -----------------------------------------------------------------------------

// What a snapshot and a checkpoint are made of while they are written: attributes, groups and
// the file's messages. FileImageWriter (below) builds the file in memory; SharedFileWriter
// (hdf5_shared_file.h) writes one file with every MPI rank.
class FileWriter {
 public:
  template <class T>
  void attribute(const char* name, T value) {
    write_attribute(name, Type<T>::file(), Type<T>::memory(), &value);
  }

  void string_attribute(const char* name, const std::string& value) {
    Handle type(check(H5Tcopy(H5T_C_S1), "create string type"), H5Tclose);
    check(H5Tset_size(type.get(), value.size() + 1), "size string type");
    check(H5Tset_strpad(type.get(), H5T_STR_NULLTERM), "terminate string type");
    write_attribute(name, type.get(), type.get(), value.c_str());
  }

  // A group for the datasets that follow; end_group closes it (before the file is closed).
  void begin_group(const char* name) {
    group_ = Handle(check(H5Gcreate2(file_.get(), name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                          std::string("create group ") + name),
                    H5Gclose);
  }
  void end_group() { check(group_.close(), "close group"); }

 protected:
  // `kind` names the file in messages: "snapshot", "checkpoint".
  FileWriter(const std::string& path, const char* kind) : path_(path), kind_(kind) {}

  template <class Id>
  Id check(Id rc, const std::string& what) const {
    if (rc < 0) {
      throw OutputError("cannot write " + kind_ + " " + path_ + ": " + what + " failed" + hdf5_detail());
    }
    return rc;
  }

  // A dataset of `dims` in the current group, created (collectively, in a shared file).
  Handle create_dataset(const char* name, hid_t file_type, int rank, const hsize_t* dims) {
    const std::string what = std::string("dataset ") + name;
    Handle space(check(H5Screate_simple(rank, dims, nullptr), "create dataspace for " + what),
                 H5Sclose);
    return Handle(check(H5Dcreate2(group_.get(), name, file_type, space.get(), H5P_DEFAULT,
                                   H5P_DEFAULT, H5P_DEFAULT),
                        "create " + what),
                  H5Dclose);
  }

  std::string path_;
  std::string kind_;
  Handle file_{-1, H5Fclose};
  Handle group_{-1, H5Gclose};

 private:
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
};

// Builds the file in memory (HDF5's core driver) and hands back its bytes, which the caller
// writes with write_file_atomically. HDF5 thus never touches the disk: a write error (disk full)
// surfaces as a plain errno from our own write, and never leaves HDF5 with a file it can neither
// flush nor close. The cost is memory: about twice the file size while writing.
class FileImageWriter : public FileWriter {
 public:
  FileImageWriter(const std::string& path, std::size_t expected_bytes, const char* kind)
      : FileWriter(path, kind) {
    Handle access(check(H5Pcreate(H5P_FILE_ACCESS), "create file access list"), H5Pclose);
    check(H5Pset_fapl_core(access.get(), expected_bytes, false), "select the in-memory driver");
    file_ = Handle(check(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, access.get()),
                         "create file"),
                   H5Fclose);
  }

  template <class T>
  void column(const char* name, const std::vector<T>& values) {
    const hsize_t dims[1] = {values.size()};
    write_dataset(name, Type<T>::file(), Type<T>::memory(), 1, dims, values.data());
  }

  // An N x 3 dataset of doubles.
  void vectors(const char* name, const std::vector<Vec3>& values) {
    const hsize_t dims[2] = {values.size(), 3};
    write_dataset(name, Type<double>::file(), Type<double>::memory(), 2, dims,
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
  void write_dataset(const char* name, hid_t file_type, hid_t memory_type, int rank,
                     const hsize_t* dims, const void* data) {
    const std::string what = std::string("dataset ") + name;
    Handle dataset = create_dataset(name, file_type, rank, dims);
    if (dims[0] > 0) {
      check(H5Dwrite(dataset.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data),
            "write " + what);
    }
    check(dataset.close(), "close " + what);
  }
};

// ---- reading -----------------------------------------------------------------------------

class FileReader {
 public:
  // `kind` names the file in messages: "snapshot", "checkpoint".
  FileReader(const std::string& path, const char* kind)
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
    if (H5Aread(attribute.get(), Type<T>::memory(), &value) < 0) unreadable_attribute(name);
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
    read_dataset(name, Type<T>::memory(), Type<T>::type_class, 1, values);
  }

  // An N x 3 dataset of doubles.
  void vectors(const char* name, std::vector<Vec3>& values) {
    read_dataset(name, Type<double>::memory(), Type<double>::type_class, 3, values);
  }

  // A byte array of any length (checkpoint blobs: not tied to the group's row count).
  void bytes(const char* name, std::vector<uint8_t>& values) {
    const std::string first = first_dataset_;
    const std::size_t rows = particles_;
    first_dataset_.clear();
    read_dataset(name, Type<uint8_t>::memory(), H5T_INTEGER, 1, values);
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

}  // namespace odem::hdf5
