// Corrupted and truncated input files through the command line: a particle file (.h5 snapshot)
// or a checkpoint that was cut short, overwritten with random bytes, lost its wall history or
// carries a newer format version, and a case file of random bytes, each end `odem run` with exit
// code 2 (bad input, cases/README.md) and a message that names the file and what is wrong with
// it. (Damaged snapshots read through the API: tests/io/test_unit_output.cpp; a checkpoint of
// another case: tests/test_unit_checkpoint.cpp.)
#include <gtest/gtest.h>
#include <hdf5.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "host/io/snapshot.h"
#include "odem_process.h"
#include "small_case.h"

namespace {

namespace fs = std::filesystem;
using odem::test::OdemResult;
using odem::test::small_case;

class CorruptInput : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = (fs::temp_directory_path() / ("odem_corrupt_" + std::to_string(getpid()))).string();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string path(const std::string& name) const { return dir_ + "/" + name; }

  void write(const std::string& name, const std::string& content) const {
    std::ofstream(path(name), std::ios::binary) << content;
  }
  std::string read(const std::string& name) const {
    std::ifstream in(path(name), std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }
  // `bytes` random bytes (fixed seed), after `prefix`.
  static std::string garbage(std::size_t bytes, const std::string& prefix = "") {
    std::mt19937 random(7u);
    std::string s = prefix;
    while (s.size() < bytes) s.push_back(static_cast<char>(random() & 0xff));
    return s;
  }

  OdemResult odem_run(const std::string& case_name, const std::vector<std::string>& more = {}) {
    std::vector<std::string> args{"run", path(case_name), "--out", path("out"), "--quiet"};
    args.insert(args.end(), more.begin(), more.end());
    return odem::test::run_odem(args, path("log.txt"));
  }

  // A case whose second [[particles]] block reads `name` (written beforehand).
  OdemResult run_with_particle_file(const std::string& name) {
    write("case.toml", small_case("[[particles]]\nmaterial = \"glass\"\nfile = \"" + name +
                                  "\"\n"));
    return odem_run("case.toml");
  }

  // Runs the small case to its end, leaving out/checkpoint.h5 (of step 300).
  void make_checkpoint() {
    write("case.toml", small_case());
    ASSERT_EQ(odem_run("case.toml").code, 0);
    ASSERT_TRUE(fs::exists(path("out/checkpoint.h5")));
  }

  std::string dir_;
};

// A valid snapshot of three grains, as `odem run` writes them, to be damaged.
std::string bed_snapshot(const std::string& path) {
  odem::ParticleState s;
  for (int i = 0; i < 3; ++i) {
    s.id.push_back(i);
    s.position.push_back({0.03 * (i - 1), 0.05, 0.02});
    s.velocity.push_back({0, 0, 0});
    s.angular_velocity.push_back({0, 0, 0});
    s.force.push_back({0, 0, 0});
    s.torque.push_back({0, 0, 0});
    s.radius.push_back(0.005);
    s.material.push_back(0);
    s.flags.push_back(0);
  }
  odem::write_snapshot(path, s, 0.0, 0);
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Exit code 2, "odem: error: ..." and each of `parts` in the message.
void expect_input_error(const OdemResult& r, const std::vector<std::string>& parts) {
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("odem: error: "), std::string::npos) << r.output;
  for (const std::string& part : parts)
    EXPECT_NE(r.output.find(part), std::string::npos) << "no '" << part << "' in: " << r.output;
}

TEST_F(CorruptInput, IntactSnapshotIsAParticleFile) {  // the damaged ones below start from it
  bed_snapshot(path("bed.h5"));
  EXPECT_EQ(run_with_particle_file("bed.h5").code, 0);
}

TEST_F(CorruptInput, TruncatedSnapshotAsParticleFile) {
  const std::string whole = bed_snapshot(path("bed.h5"));
  write("bed.h5", whole.substr(0, whole.size() / 2));
  expect_input_error(run_with_particle_file("bed.h5"),
                     {"particles[1].file", "snapshot " + path("bed.h5") + ": "});
}

TEST_F(CorruptInput, RandomBytesAsParticleFile) {
  write("bed.h5", garbage(4096));
  expect_input_error(run_with_particle_file("bed.h5"),
                     {"particles[1].file", "snapshot " + path("bed.h5") + ": not an HDF5 file"});
}

// The HDF5 signature followed by random bytes: HDF5 itself must reject it (no crash).
TEST_F(CorruptInput, HdfSignatureThenRandomBytesAsParticleFile) {
  write("bed.h5", garbage(4096, "\x89HDF\r\n\x1a\n"));
  expect_input_error(run_with_particle_file("bed.h5"),
                     {"particles[1].file", "snapshot " + path("bed.h5") + ": "});
}

TEST_F(CorruptInput, TruncatedCheckpoint) {
  make_checkpoint();
  const std::string whole = read("out/checkpoint.h5");
  write("out/checkpoint.h5", whole.substr(0, whole.size() / 2));
  expect_input_error(odem_run("case.toml", {"--resume"}), {path("out/checkpoint.h5")});
}

TEST_F(CorruptInput, RandomBytesAsCheckpoint) {
  make_checkpoint();
  write("out/checkpoint.h5", garbage(read("out/checkpoint.h5").size()));
  expect_input_error(odem_run("case.toml", {"--resume"}),
                     {path("out/checkpoint.h5") + ": not an HDF5 file"});
}

// A checkpoint written by a later odem (format version 3) is refused, not misread.
TEST_F(CorruptInput, CheckpointOfANewerFormatVersion) {
  make_checkpoint();
  const hid_t file = H5Fopen(path("out/checkpoint.h5").c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  const hid_t attribute = H5Aopen(file, "version", H5P_DEFAULT);
  ASSERT_GE(attribute, 0);
  const int32_t version = 3;
  ASSERT_GE(H5Awrite(attribute, H5T_NATIVE_INT32, &version), 0);
  H5Aclose(attribute);
  H5Fclose(file);
  expect_input_error(odem_run("case.toml", {"--resume"}),
                     {"checkpoint " + path("out/checkpoint.h5") + ": unsupported version 3"});
}

// A checkpoint that lost its wall contact rows (host/engine/checkpoint_state.h) is refused with
// a message naming what is missing.
TEST_F(CorruptInput, CheckpointWithoutWallHistory) {
  make_checkpoint();
  const hid_t file = H5Fopen(path("out/checkpoint.h5").c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  ASSERT_GE(H5Ldelete(file, "state/wall_contacts.gid", H5P_DEFAULT), 0);
  H5Fclose(file);
  expect_input_error(odem_run("case.toml", {"--resume"}),
                     {"checkpoint " + path("out/checkpoint.h5") +
                      ": missing dataset /state/wall_contacts.gid"});
}

// A snapshot is not a checkpoint.
TEST_F(CorruptInput, SnapshotInPlaceOfTheCheckpoint) {
  make_checkpoint();
  bed_snapshot(path("out/checkpoint.h5"));
  expect_input_error(odem_run("case.toml", {"--resume"}),
                     {"checkpoint " + path("out/checkpoint.h5") +
                      ": attribute 'format' is 'odem-snapshot', expected 'odem-checkpoint'"});
}

TEST_F(CorruptInput, RandomBytesAsCaseFile) {
  write("case.toml", garbage(2048));
  expect_input_error(odem_run("case.toml"), {path("case.toml") + ":", "TOML syntax error"});
}


// Bad command lines (host/cli/main.cpp, CLI11): exit status 2 and a message naming what is wrong
// and where the options are listed, for both commands.
TEST(CommandLine, BadArgumentsAreExitStatus2WithAMessage) {
  const std::string log = (fs::temp_directory_path() / ("odem_cli_" + std::to_string(getpid()))).string();
  const std::string case_file = std::string(ODEM_SOURCE_DIR) + "/cases/examples/two_spheres.toml";
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{}, "A subcommand is required (odem --help lists the options)"},
      {{"run"}, "case is required (odem run --help lists the options)"},
      {{"analyse"}, "case is required (odem analyse --help lists the options)"},
      {{"run", case_file, "--bogus"}, "not expected: --bogus (odem run --help"},
      {{"analyse", case_file, "--device", "0"}, "--device (odem analyse --help"},
      {{"analyse", case_file, "--resume"}, "not expected: --resume (odem analyse --help"},
      {{"run", case_file, "--out"}, "--out: 1 required TEXT missing"},
      {{"analyse", case_file, "--quiet"}, "odem analyse needs [analysis] crater = true"},
      {{"frobnicate"}, "unknown command 'frobnicate' (odem run, odem analyse, odem info"},
  };
  for (const auto& [args, expected] : cases) {
    const odem::test::OdemResult r = odem::test::run_odem(args, log);
    EXPECT_EQ(r.code, 2) << expected << ": " << r.output;
    EXPECT_NE(r.output.find(expected), std::string::npos) << r.output;
  }
}

// Help for the tool and each command (exit 0, every option named), the version, and options
// given as --opt=value as well as --opt value.
TEST(CommandLine, HelpVersionAndEqualsSyntax) {
  const std::string dir = (fs::temp_directory_path() / ("odem_cli_help_" + std::to_string(getpid()))).string();
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string log = dir + "/log";
  odem::test::OdemResult r = odem::test::run_odem({"--help"}, log);
  EXPECT_EQ(r.code, 0);
  for (const char* word : {"run", "analyse", "info", "--version", "Exit codes"})
    EXPECT_NE(r.output.find(word), std::string::npos) << word << "\n" << r.output;
  r = odem::test::run_odem({"run", "--help"}, log);
  EXPECT_EQ(r.code, 0);
  for (const char* word : {"CASE.toml", "--out DIR", "--set KEY=VALUE", "--quiet", "--strict",
                           "--resume", "--device host|N"})
    EXPECT_NE(r.output.find(word), std::string::npos) << word << "\n" << r.output;
  r = odem::test::run_odem({"analyse", "--help"}, log);
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.output.find("--out DIR"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("--strict"), std::string::npos) << "analyse has no --strict";
  EXPECT_EQ(r.output.find("--device"), std::string::npos) << "analyse has no --device";
  r = odem::test::run_odem({"--version"}, log);
  EXPECT_EQ(r.code, 0);
  EXPECT_EQ(r.output, "odem " ODEM_VERSION "\n");
  const std::string case_file = std::string(ODEM_SOURCE_DIR) + "/cases/examples/two_spheres.toml";
  r = odem::test::run_odem({"run", case_file, "--out=" + dir + "/out", "--quiet",
                            "--set=simulation.steps=10"}, log);
  EXPECT_EQ(r.code, 0) << r.output;
  std::ifstream summary(dir + "/out/summary.json");
  EXPECT_NE(std::string(std::istreambuf_iterator<char>(summary), {}).find("\"steps\": 10"),
            std::string::npos);
  fs::remove_all(dir);
}
}  // namespace
