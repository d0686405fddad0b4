// Run outputs: HDF5 snapshots and their XDMF index, atomic replacement, timeseries.csv and
// summary.json.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <signal.h>
#include <sys/resource.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "host/common/atomic_file.h"
#include "host/common/checkpoint_file.h"
#include "host/common/errors.h"
#include "host/common/hdf5_file.h"
#include "host/io/run_output.h"
#include "host/io/snapshot.h"

namespace odem {
namespace {

namespace fs = std::filesystem;

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// A state whose values exercise the bit patterns a text or lossy path would change.
ParticleState awkward_state(std::size_t n) {
  const double specials[] = {-0.0,
                             0.1,
                             1.0 / 3.0,
                             std::numeric_limits<double>::denorm_min(),
                             std::numeric_limits<double>::max(),
                             -std::numeric_limits<double>::infinity(),
                             std::numeric_limits<double>::quiet_NaN(),
                             6.02214076e23};
  auto value = [&](std::size_t i, int k) { return specials[(i + k) % 8] + (k % 3) * 1e-300; };
  ParticleState s;
  s.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    s.id[i] = (int64_t{1} << 40) + 7 * static_cast<int64_t>(i);
    s.position[i] = {value(i, 0), value(i, 1), value(i, 2)};
    s.velocity[i] = {value(i, 3), value(i, 4), value(i, 5)};
    s.angular_velocity[i] = {value(i, 6), value(i, 7), value(i, 8)};
    s.force[i] = {value(i, 9), value(i, 10), value(i, 11)};
    s.torque[i] = {value(i, 12), value(i, 13), value(i, 14)};
    s.radius[i] = 1e-3 * (1.0 + 1.0 / static_cast<double>(i + 3));
    s.material[i] = static_cast<int32_t>(i % 3);
    s.flags[i] = i % 2 ? -1 : static_cast<int32_t>(i);
  }
  return s;
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

void expect_same_bits(const ParticleState& a, const ParticleState& b) {
  EXPECT_TRUE(same_bits(a.id, b.id));
  EXPECT_TRUE(same_bits(a.position, b.position));
  EXPECT_TRUE(same_bits(a.velocity, b.velocity));
  EXPECT_TRUE(same_bits(a.angular_velocity, b.angular_velocity));
  EXPECT_TRUE(same_bits(a.force, b.force));
  EXPECT_TRUE(same_bits(a.torque, b.torque));
  EXPECT_TRUE(same_bits(a.radius, b.radius));
  EXPECT_TRUE(same_bits(a.material, b.material));
  EXPECT_TRUE(same_bits(a.flags, b.flags));
}

// Runs `action`, expects it to throw E, and returns the message.
template <class E, class F>
std::string error_of(F&& action) {
  try {
    action();
  } catch (const E& e) {
    return e.what();
  }
  ADD_FAILURE() << "no exception thrown";
  return "";
}

// Lowers the process's file size limit while alive, so that writes past `bytes` fail with EFBIG
// (which root cannot bypass, unlike permissions).
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    old_handler_ = ::signal(SIGXFSZ, SIG_IGN);
    ::getrlimit(RLIMIT_FSIZE, &old_);
    rlimit limit = old_;
    limit.rlim_cur = bytes;
    EXPECT_EQ(::setrlimit(RLIMIT_FSIZE, &limit), 0);
  }
  ~FileSizeLimit() {
    ::setrlimit(RLIMIT_FSIZE, &old_);
    ::signal(SIGXFSZ, old_handler_);
  }

 private:
  rlimit old_{};
  sighandler_t old_handler_;
};

class OutputTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "odem_output_XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string path(const std::string& name) const { return (fs::path(dir_) / name).string(); }

  // Names in the test directory (tree walk), to spot leftover temporary files.
  std::vector<std::string> leftover_temporaries() const {
    std::vector<std::string> found;
    for (const auto& entry : fs::recursive_directory_iterator(dir_)) {
      const std::string name = entry.path().filename().string();
      if (name.find(".tmp.") != std::string::npos) found.push_back(name);
    }
    return found;
  }

  std::string dir_;
};

// ---- snapshots ---------------------------------------------------------------------------

TEST_F(OutputTest, SnapshotRoundTripIsBitwiseExact) {
  const ParticleState written = awkward_state(17);
  write_snapshot(path("s.h5"), written, 0.1 + 0.2, 123456789012L);
  double time = 0.0;
  long step = 0;
  const ParticleState read = read_snapshot(path("s.h5"), &time, &step);
  expect_same_bits(written, read);
  EXPECT_EQ(time, 0.1 + 0.2);
  EXPECT_EQ(step, 123456789012L);
  EXPECT_TRUE(leftover_temporaries().empty());
}

// Snapshots and checkpoints name the odem that wrote them (attribute odem_version).
TEST_F(OutputTest, SnapshotAndCheckpointNameTheOdemVersion) {
  write_snapshot(path("s.h5"), awkward_state(3), 0.0, 0);
  CheckpointData data;
  data.integers["step"] = 1;
  write_checkpoint_file(path("c.h5"), data);
  for (const char* file : {"s.h5", "c.h5"}) {
    hdf5::FileReader in(path(file), "test");
    EXPECT_EQ(in.string_attribute("odem_version"), ODEM_VERSION) << file;
  }
}

TEST_F(OutputTest, SnapshotOfNoParticlesRoundTrips) {
  write_snapshot(path("empty.h5"), ParticleState{}, 0.0, 0);
  EXPECT_EQ(read_snapshot(path("empty.h5")).size(), 0u);
}

TEST_F(OutputTest, SnapshotOverwriteReplacesTheFile) {
  write_snapshot(path("s.h5"), awkward_state(5), 1.0, 1);
  const ParticleState second = awkward_state(9);
  write_snapshot(path("s.h5"), second, 2.0, 2);
  long step = 0;
  expect_same_bits(second, read_snapshot(path("s.h5"), nullptr, &step));
  EXPECT_EQ(step, 2);
  EXPECT_TRUE(leftover_temporaries().empty());
}

TEST_F(OutputTest, SnapshotWriteFailureKeepsThePreviousFile) {
  const ParticleState old_state = awkward_state(4);
  write_snapshot(path("s.h5"), old_state, 1.0, 1);
  const ParticleState big = awkward_state(100000);  // ~40 MB, far over the limit
  const std::string message = error_of<OutputError>([&] {
    FileSizeLimit limit(1 << 20);
    write_snapshot(path("s.h5"), big, 2.0, 2);
  });
  EXPECT_NE(message.find(path("s.h5")), std::string::npos) << message;
  expect_same_bits(old_state, read_snapshot(path("s.h5")));
  EXPECT_TRUE(leftover_temporaries().empty());
}

TEST_F(OutputTest, SnapshotWriteIntoMissingDirectoryIsOutputError) {
  const std::string target = path("no/such/dir/s.h5");
  const std::string message =
      error_of<OutputError>([&] { write_snapshot(target, awkward_state(2), 0.0, 0); });
  EXPECT_NE(message.find(target), std::string::npos) << message;
}

TEST_F(OutputTest, SnapshotWithUnequalArraysIsRefused) {
  ParticleState state = awkward_state(3);
  state.radius.pop_back();
  EXPECT_THROW(write_snapshot(path("s.h5"), state, 0.0, 0), OutputError);
  EXPECT_FALSE(fs::exists(path("s.h5")));
}

// Edits a valid snapshot with the HDF5 API to produce a broken one.
class BrokenSnapshotTest : public OutputTest {
 protected:
  void SetUp() override {
    OutputTest::SetUp();
    file_ = path("broken.h5");
    write_snapshot(file_, awkward_state(6), 0.5, 10);
  }

  template <class Edit>
  void edit(Edit&& change) {
    const hid_t file = H5Fopen(file_.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(file, 0);
    change(file);
    ASSERT_GE(H5Fclose(file), 0);
  }

  static void replace_dataset(hid_t file, const char* name, int rank, const hsize_t* dims) {
    ASSERT_GE(H5Ldelete(file, name, H5P_DEFAULT), 0);
    const hid_t space = H5Screate_simple(rank, dims, nullptr);
    const hid_t dataset = H5Dcreate2(file, name, H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT,
                                     H5P_DEFAULT);
    ASSERT_GE(dataset, 0);
    H5Dclose(dataset);
    H5Sclose(space);
  }

  std::string read_error() {
    return error_of<InputError>([&] { read_snapshot(file_); });
  }

  std::string file_;
};

TEST_F(OutputTest, ReadingAMissingSnapshotNamesTheFile) {
  const std::string missing = path("missing.h5");
  const std::string message = error_of<InputError>([&] { read_snapshot(missing); });
  EXPECT_NE(message.find(missing), std::string::npos) << message;
  EXPECT_NE(message.find("No such file"), std::string::npos) << message;
}

TEST_F(OutputTest, ReadingATextFileIsNotHdf5) {
  write_text(path("text.h5"), "step,t\n1,0.5\n");
  const std::string message = error_of<InputError>([&] { read_snapshot(path("text.h5")); });
  EXPECT_NE(message.find(path("text.h5")), std::string::npos) << message;
  EXPECT_NE(message.find("not an HDF5 file"), std::string::npos) << message;
}

TEST_F(BrokenSnapshotTest, WrongFormatAttribute) {
  edit([](hid_t file) {
    // A variable-length string, as h5py writes it.
    ASSERT_GE(H5Adelete(file, "format"), 0);
    const hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, H5T_VARIABLE);
    const hid_t space = H5Screate(H5S_SCALAR);
    const hid_t attribute = H5Acreate2(file, "format", type, space, H5P_DEFAULT, H5P_DEFAULT);
    const char* value = "vtk-particles";
    ASSERT_GE(H5Awrite(attribute, type, &value), 0);
    H5Aclose(attribute);
    H5Sclose(space);
    H5Tclose(type);
  });
  const std::string message = read_error();
  EXPECT_NE(message.find(file_), std::string::npos) << message;
  EXPECT_NE(message.find("'format'"), std::string::npos) << message;
  EXPECT_NE(message.find("vtk-particles"), std::string::npos) << message;
}

TEST_F(BrokenSnapshotTest, MissingFormatAttribute) {
  edit([](hid_t file) { ASSERT_GE(H5Adelete(file, "format"), 0); });
  EXPECT_NE(read_error().find("missing attribute 'format'"), std::string::npos);
}

TEST_F(BrokenSnapshotTest, UnsupportedVersion) {
  edit([](hid_t file) {
    const hid_t attribute = H5Aopen(file, "version", H5P_DEFAULT);
    const int32_t version = 2;
    ASSERT_GE(H5Awrite(attribute, H5T_NATIVE_INT32, &version), 0);
    H5Aclose(attribute);
  });
  const std::string message = read_error();
  EXPECT_NE(message.find("unsupported version 2"), std::string::npos) << message;
}

TEST_F(BrokenSnapshotTest, MissingDataset) {
  edit([](hid_t file) { ASSERT_GE(H5Ldelete(file, "/particles/radius", H5P_DEFAULT), 0); });
  const std::string message = read_error();
  EXPECT_NE(message.find(file_), std::string::npos) << message;
  EXPECT_NE(message.find("missing dataset /particles/radius"), std::string::npos) << message;
}

TEST_F(BrokenSnapshotTest, InconsistentLengths) {
  edit([](hid_t file) {
    const hsize_t dims[1] = {7};
    replace_dataset(file, "/particles/radius", 1, dims);
  });
  const std::string message = read_error();
  EXPECT_NE(message.find("inconsistent lengths"), std::string::npos) << message;
  EXPECT_NE(message.find("/particles/radius has 7"), std::string::npos) << message;
}

TEST_F(BrokenSnapshotTest, WrongShape) {
  edit([](hid_t file) {
    const hsize_t dims[2] = {6, 4};
    replace_dataset(file, "/particles/velocity", 2, dims);
  });
  const std::string message = read_error();
  EXPECT_NE(message.find("/particles/velocity has the wrong shape"), std::string::npos) << message;
}

TEST_F(BrokenSnapshotTest, WrongType) {
  edit([](hid_t file) {
    const hsize_t dims[1] = {6};
    replace_dataset(file, "/particles/id", 1, dims);  // doubles where integers belong
  });
  const std::string message = read_error();
  EXPECT_NE(message.find("/particles/id has the wrong type"), std::string::npos) << message;
}

// ---- XDMF index --------------------------------------------------------------------------

TEST_F(OutputTest, SnapshotSeriesWritesFilesAndIndex) {
  SnapshotSeries series(path("run"));
  series.write(awkward_state(5), 0.0, 0);
  series.write(awkward_state(5), 0.25, 2500);
  series.write(awkward_state(5), 0.25, 2500);  // same step again: replaced, not repeated
  const SnapshotInfo& last = series.write(awkward_state(3), 0.5, 5000);

  EXPECT_EQ(last.file, "snapshot_000005000.h5");
  EXPECT_EQ(last.particles, 3u);
  ASSERT_EQ(series.snapshots().size(), 3u);
  EXPECT_TRUE(fs::exists(path("run/snapshot_000000000.h5")));
  EXPECT_TRUE(fs::exists(path("run/snapshot_000002500.h5")));

  const std::string xml = read_text(path("run/snapshots.xdmf"));
  EXPECT_NE(xml.find("<Xdmf Version=\"3.0\">"), std::string::npos);
  EXPECT_EQ(count(xml, "CollectionType=\"Temporal\""), 1u);
  EXPECT_EQ(count(xml, "GridType=\"Uniform\""), 3u);
  EXPECT_EQ(count(xml, "<Time Value="), 3u);
  EXPECT_NE(xml.find("<Time Value=\"0.25\"/>"), std::string::npos);
  EXPECT_EQ(count(xml, "TopologyType=\"Polyvertex\""), 3u);
  EXPECT_EQ(count(xml, "<Geometry GeometryType=\"XYZ\">"), 3u);
  EXPECT_NE(xml.find(">snapshot_000005000.h5:/particles/position</DataItem>"), std::string::npos);
  EXPECT_NE(xml.find("Dimensions=\"3 3\""), std::string::npos);
  EXPECT_EQ(count(xml, "<Attribute "), 3u * 8u);
  EXPECT_EQ(count(xml, "<Attribute "), count(xml, "</Attribute>"));
  EXPECT_EQ(count(xml, "<DataItem "), count(xml, "</DataItem>"));
  EXPECT_TRUE(leftover_temporaries().empty());
}

// Parses the index as XML and checks every HDF reference against the file (h5py), as a reader
// such as ParaView would resolve it. Skipped where python3 with h5py is not installed.
TEST_F(OutputTest, XdmfReferencesResolveToDatasetsOfTheStatedShape) {
  if (std::system("/usr/bin/python3 -c 'import h5py' >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "needs /usr/bin/python3 with h5py";
  }
  SnapshotSeries series(path("run"));
  series.write(awkward_state(4), 0.0, 0);
  series.write(awkward_state(4), 1.5, 10);

  write_text(path("check.py"), R"(import sys, os, xml.etree.ElementTree as ET, h5py
index = sys.argv[1]
root = ET.parse(index).getroot()
series = root.find("Domain/Grid")
assert series.get("CollectionType") == "Temporal"
grids = series.findall("Grid")
assert [float(g.find("Time").get("Value")) for g in grids] == [0.0, 1.5]
for grid in grids:
    n = int(grid.find("Topology").get("NumberOfElements"))
    items = grid.findall("Geometry/DataItem") + grid.findall("Attribute/DataItem")
    assert len(items) == 9
    for item in items:
        name, dataset = item.text.split(":")
        with h5py.File(os.path.join(os.path.dirname(index), name), "r") as f:
            shape = tuple(int(d) for d in item.get("Dimensions").split())
            assert f[dataset].shape == shape, (dataset, f[dataset].shape, shape)
            assert shape[0] == n
            assert f[dataset].dtype.itemsize == int(item.get("Precision")), dataset
print("ok")
)");
  const std::string command =
      "/usr/bin/python3 " + path("check.py") + " " + path("run/snapshots.xdmf");
  EXPECT_EQ(std::system(command.c_str()), 0);
}

// ---- atomic replacement ------------------------------------------------------------------

TEST_F(OutputTest, AtomicWriteReplacesContentAndLeavesNoTemporary) {
  write_file_atomically(path("a.txt"), "old");
  write_file_atomically(path("a.txt"), "new content");
  EXPECT_EQ(read_text(path("a.txt")), "new content");
  EXPECT_TRUE(leftover_temporaries().empty());
}

TEST_F(OutputTest, AtomicWriteOntoADirectoryFailsCleanly) {
  fs::create_directory(path("taken"));
  const std::string message =
      error_of<OutputError>([&] { write_file_atomically(path("taken"), "content"); });
  EXPECT_NE(message.find(path("taken")), std::string::npos) << message;
  EXPECT_NE(message.find(std::strerror(EISDIR)), std::string::npos) << message;
  EXPECT_TRUE(fs::is_directory(path("taken")));
  EXPECT_TRUE(leftover_temporaries().empty());
}

TEST_F(OutputTest, AtomicWriteFailureKeepsTheOldContent) {
  write_file_atomically(path("a.txt"), "old");
  const std::string big(1 << 20, 'x');
  const std::string message = error_of<OutputError>([&] {
    FileSizeLimit limit(4096);
    write_file_atomically(path("a.txt"), big);
  });
  EXPECT_NE(message.find(std::strerror(EFBIG)), std::string::npos) << message;
  EXPECT_EQ(read_text(path("a.txt")), "old");
  EXPECT_TRUE(leftover_temporaries().empty());
}

TEST_F(OutputTest, AtomicWriteIntoMissingDirectoryNamesThePath) {
  const std::string target = path("missing/a.txt");
  const std::string message = error_of<OutputError>([&] { write_file_atomically(target, "x"); });
  EXPECT_NE(message.find(target), std::string::npos) << message;
  EXPECT_NE(message.find("No such file"), std::string::npos) << message;
}

TEST_F(OutputTest, EnsureDirectoryCreatesParentsAndRejectsFiles) {
  ensure_directory(path("a/b/c"));
  ensure_directory(path("a/b/c"));  // already there: fine
  EXPECT_TRUE(fs::is_directory(path("a/b/c")));
  write_text(path("file"), "x");
  EXPECT_THROW(ensure_directory(path("file")), OutputError);
  EXPECT_THROW(ensure_directory(path("file/sub")), OutputError);
}

// ---- timeseries.csv and summary.json -----------------------------------------------------

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::stringstream stream(text);
  for (std::string part; std::getline(stream, part, separator);) parts.push_back(part);
  return parts;
}

TEST_F(OutputTest, TimeseriesHeaderAndRows) {
  ParticleState tracked;
  tracked.resize(2);
  tracked.id = {7, 42};
  tracked.position = {{1, 2, 3}, {0.1, -0.0, 1e-300}};
  tracked.velocity = {{4, 5, 6}, {1.0 / 3.0, 2, 3}};
  tracked.angular_velocity = {{7, 8, 9}, {0, 0, 0}};
  tracked.force = {{10, 11, 12}, {0, 0, -9.81}};
  tracked.torque = {{13, 14, 15}, {0, 0, 0}};

  TimeseriesWriter writer(path("run"));
  EXPECT_EQ(writer.path(), path("run/timeseries.csv"));
  writer.append(3, 0.5, tracked);
  writer.append(4, 0.625, ParticleState{});  // nothing tracked: no rows

  // Rows are on disk after append, while the writer is still open.
  const std::vector<std::string> lines = split(read_text(writer.path()), '\n');
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0], "step,t,id,x,y,z,vx,vy,vz,wx,wy,wz,fx,fy,fz,tx,ty,tz");
  EXPECT_EQ(lines[1], "3,0.5,7,1,2,3,4,5,6,7,8,9,10,11,12,13,14,15");

  const std::vector<std::string> fields = split(lines[2], ',');
  ASSERT_EQ(fields.size(), 18u);
  EXPECT_EQ(fields[2], "42");
  const double expected[] = {0.1, -0.0, 1e-300, 1.0 / 3.0, 2, 3, 0, 0, 0, 0, 0, -9.81};
  for (int k = 0; k < 12; ++k) {
    const double parsed = std::strtod(fields[3 + k].c_str(), nullptr);
    EXPECT_EQ(std::memcmp(&parsed, &expected[k], sizeof parsed), 0) << fields[3 + k];
  }
}

TEST_F(OutputTest, TimeseriesWriteFailureIsOutputError) {
  TimeseriesWriter writer(path("run"));
  const ParticleState many = awkward_state(1000);  // ~300 kB of rows
  const std::string message = error_of<OutputError>([&] {
    FileSizeLimit limit(64 << 10);
    writer.append(1, 0.0, many);
  });
  EXPECT_NE(message.find(writer.path()), std::string::npos) << message;
  EXPECT_NE(message.find(std::strerror(EFBIG)), std::string::npos) << message;
}

TEST_F(OutputTest, TimeseriesIntoAFileNamedLikeTheDirectoryFails) {
  write_text(path("run"), "not a directory");
  EXPECT_THROW(TimeseriesWriter(path("run")), OutputError);
}

TEST_F(OutputTest, SummaryRoundTrip) {
  const nlohmann::json summary = {
      {"case", "hopper"},
      {"steps", 100000},
      {"wall_seconds", 12.625},
      {"energy", {{"kinetic", 1.0 / 3.0}, {"potential", -2.5e-7}}},
      {"warnings", nlohmann::json::array({"dt close to the Rayleigh limit"})},
  };
  write_summary(path("summary.json"), summary);
  const std::string text = read_text(path("summary.json"));
  EXPECT_EQ(text, summary.dump(2) + "\n");
  EXPECT_EQ(text.rfind("{\n  \"", 0), 0u);  // indent of 2
  EXPECT_EQ(nlohmann::json::parse(text), summary);
  EXPECT_TRUE(leftover_temporaries().empty());
}

}  // namespace
}  // namespace odem
