// The crater campaign command, host/python/crater_campaign.py: a 2 x 1 x 1 campaign of a tiny impact case
// runs both runs and writes campaign.csv; a second invocation skips both; a run whose summary.json
// is gone but whose checkpoint.h5 is there is resumed and ends exactly as before; a campaign file
// with an unknown key is refused with exit status 2.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "tests/small_crater_case.h"

namespace {

namespace fs = std::filesystem;

const std::string kPython = "/usr/bin/python3";
const std::string kScript = std::string(ODEM_SOURCE_DIR) + "/host/python/crater_campaign.py";

// The small bonded impact of tests/small_crater_case.h; the campaign sets the projectile's
// velocity, spin and bond strengths.
const char* const kCase = odem::test::small_crater_case();

// Checkpoints at steps 2000 and 4000 of 5000.
const char* kCampaign = R"(case = "impact.toml"
out = "runs"
checkpoint_every = 0.002
figures = false
[[matrix]]
tensile_strength = [1e5, 1e32]
drop_height = [0.05]
spin_energy_ratio = [0.5]
[[matrix]]                      # a duplicate of a run above: it runs once
tensile_strength = [1e32]
drop_height = [0.05]
spin_energy_ratio = [0.5]
)";

void write_file(const fs::path& p, const std::string& text) {
  std::ofstream f(p);
  f << text;
}

std::string read_file(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

nlohmann::json read_json(const fs::path& p) { return nlohmann::json::parse(read_file(p)); }

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string item;
  std::istringstream in(s);
  while (std::getline(in, item, sep)) out.push_back(item);
  if (!s.empty() && s.back() == sep) out.emplace_back();
  return out;
}

class Campaign : public ::testing::Test {
 protected:
  void SetUp() override {
    if (std::system((kPython + " -c 'import tomllib' >/dev/null 2>&1").c_str()) != 0)
      GTEST_SKIP() << kPython << " with tomllib (Python >= 3.11) is needed";
    dir_ = fs::temp_directory_path() / ("odem_campaign_test_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    write_file(dir_ / "impact.toml", kCase);
    write_file(dir_ / "campaign.toml", kCampaign);
  }
  void TearDown() override {
    if (!dir_.empty() && !HasFailure()) fs::remove_all(dir_);
  }

  // Runs the campaign script; its exit status, its stdout + stderr in `output`.
  int campaign(const std::string& file, const std::string& extra, std::string& output) {
    const fs::path log = dir_ / "campaign.out";
    const std::string cmd = kPython + " '" + kScript + "' '" + (dir_ / file).string() + "' --odem '" +
                            ODEM_BINARY + "' " + extra + " > '" + log.string() + "' 2>&1";
    const int status = std::system(cmd.c_str());
    output = read_file(log);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  fs::path dir_;
};

// The stages of RunsSkipsAndResumes, in order: each works on what the ones before left in the
// campaign folder.
class CampaignRuns : public Campaign {
 protected:
  // 1. Both runs start and finish.
  void both_runs_start_and_finish() {
    ASSERT_EQ(campaign("campaign.toml", "", out_), 0) << out_;
    EXPECT_NE(out_.find("start s1e5_h0.05_k0.5"), std::string::npos) << out_;
    EXPECT_NE(out_.find("start s1e32_h0.05_k0.5"), std::string::npos) << out_;
    ASSERT_TRUE(fs::exists(a() / "summary.json")) << out_;
    ASSERT_TRUE(fs::exists(b() / "summary.json")) << out_;
    EXPECT_TRUE(fs::exists(a() / "odem.log"));
    summary_a_ = read_json(a() / "summary.json");
    summary_b_ = read_json(b() / "summary.json");
    ASSERT_TRUE(summary_a_.contains("crater"));
    EXPECT_EQ(summary_a_["steps"], 5000);
    EXPECT_DOUBLE_EQ(summary_a_["impact"]["tensile_strength"].get<double>(), 1e5);
    EXPECT_DOUBLE_EQ(summary_b_["impact"]["tensile_strength"].get<double>(), 1e32);
    EXPECT_NEAR(summary_a_["impact"]["spin_energy_ratio"].get<double>(), 0.5, 1e-9);
    EXPECT_NEAR(summary_a_["impact"]["speed"].get<double>(), std::sqrt(2 * 9.81 * 0.05), 1e-9);
  }

  // campaign.csv: a header and one row per run (the duplicate ran once).
  void campaign_csv_has_a_row_per_run() {
    const std::vector<std::string> lines = split(read_file(dir_ / "runs" / "campaign.csv"), '\n');
    ASSERT_GE(lines.size(), 3u);
    std::vector<std::string> rows(lines.begin() + 1, lines.end());
    while (!rows.empty() && rows.back().empty()) rows.pop_back();
    ASSERT_EQ(rows.size(), 2u) << read_file(dir_ / "runs" / "campaign.csv");
    const std::vector<std::string> header = split(lines[0], ',');
    std::map<std::string, std::size_t> col;
    for (std::size_t i = 0; i < header.size(); ++i) col[header[i]] = i;
    for (const char* c : {"name", "tensile_strength", "drop_height", "spin_energy_ratio", "D_c",
                          "penetration_depth", "broken_bond_percent", "steps"})
      ASSERT_TRUE(col.count(c)) << "campaign.csv has no column " << c << ": " << lines[0];
    std::set<double> strengths;
    for (const std::string& r : rows) {
      const std::vector<std::string> v = split(r, ',');
      ASSERT_EQ(v.size(), header.size()) << r;
      strengths.insert(std::stod(v[col["tensile_strength"]]));
      EXPECT_EQ(std::stod(v[col["drop_height"]]), 0.05) << r;
      EXPECT_EQ(std::stod(v[col["spin_energy_ratio"]]), 0.5) << r;
      EXPECT_EQ(v[col["steps"]], "5000") << r;
      const nlohmann::json& s = v[col["name"]] == "s1e5_h0.05_k0.5" ? summary_a_ : summary_b_;
      EXPECT_EQ(std::stod(v[col["penetration_depth"]]), s["crater"]["penetration_depth"].get<double>());
    }
    EXPECT_EQ(strengths, (std::set<double>{1e5, 1e32}));
  }

  // 2. Again: both done, skipped, nothing re-run.
  void again_both_are_skipped() {
    const auto mtime_a = fs::last_write_time(a() / "summary.json");
    mtime_b_ = fs::last_write_time(b() / "summary.json");
    ASSERT_EQ(campaign("campaign.toml", "", out_), 0) << out_;
    EXPECT_NE(out_.find("skip s1e5_h0.05_k0.5"), std::string::npos) << out_;
    EXPECT_NE(out_.find("skip s1e32_h0.05_k0.5"), std::string::npos) << out_;
    EXPECT_EQ(out_.find("start "), std::string::npos) << out_;
    EXPECT_EQ(fs::last_write_time(a() / "summary.json"), mtime_a);
    EXPECT_EQ(fs::last_write_time(b() / "summary.json"), mtime_b_);
  }

  // 3. An interrupted run (checkpoint.h5 of step 4000, no summary.json) is resumed, and ends as
  //    the run that never stopped: the checkpoint is not rewritten (a restart would rewrite it
  //    at steps 2000 and 4000).
  void interrupted_run_is_resumed() {
    ASSERT_TRUE(fs::exists(a() / "checkpoint.h5"));
    const auto checkpoint_mtime = fs::last_write_time(a() / "checkpoint.h5");
    fs::remove(a() / "summary.json");
    ASSERT_EQ(campaign("campaign.toml", "--dry-run", out_), 0) << out_;
    EXPECT_NE(out_.find("resume (checkpoint.h5"), std::string::npos) << out_;
    EXPECT_FALSE(fs::exists(a() / "summary.json")) << "--dry-run ran something";
    ASSERT_EQ(campaign("campaign.toml", "", out_), 0) << out_;
    EXPECT_NE(out_.find("resume s1e5_h0.05_k0.5"), std::string::npos) << out_;
    EXPECT_NE(out_.find("skip s1e32_h0.05_k0.5"), std::string::npos) << out_;
    EXPECT_NE(read_file(a() / "odem.log").find("resume from checkpoint.h5"), std::string::npos);
    EXPECT_TRUE(fs::last_write_time(a() / "checkpoint.h5") == checkpoint_mtime)
        << "the run started again instead of resuming:\n" << read_file(a() / "odem.log");
    EXPECT_EQ(fs::last_write_time(b() / "summary.json"), mtime_b_);
    ASSERT_TRUE(fs::exists(a() / "summary.json")) << out_;
    const nlohmann::json resumed = read_json(a() / "summary.json");
    EXPECT_EQ(resumed["steps"], summary_a_["steps"]);
    EXPECT_EQ(resumed["crater"]["diameter"], summary_a_["crater"]["diameter"]);  // null when no crater
    EXPECT_EQ(resumed["crater"], summary_a_["crater"]);  // every crater metric, bitwise
  }

  // 4. The campaign figures of host/python/crater_figures.py over both runs (spinning, one height): the
  //    table, the metrics against K_w/K_v and the spreading of the projectile's grains, as PNG.
  void campaign_figures_are_drawn() {
    const fs::path figures = dir_ / "figures";
    const std::string cmd = kPython + " '" + std::string(ODEM_SOURCE_DIR) + "/host/python/crater_figures.py' '" +
                            a().string() + "' '" + b().string() + "' --out '" + figures.string() + "' > '" +
                            (dir_ / "figures.out").string() + "' 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << read_file(dir_ / "figures.out");
    std::vector<std::string> table = split(read_file(figures / "campaign.csv"), '\n');
    while (!table.empty() && table.back().empty()) table.pop_back();
    EXPECT_EQ(table.size(), 3u);  // header + 2 runs
    for (const char* png : {"campaign_vs_spin.png", "campaign_spreading.png"}) {
      ASSERT_TRUE(fs::exists(figures / png)) << png << "\n" << read_file(dir_ / "figures.out");
      EXPECT_EQ(read_file(figures / png).substr(0, 8), "\x89PNG\r\n\x1a\n") << png;
    }
    EXPECT_FALSE(fs::exists(figures / "campaign_vs_h.png"));  // no run without spin
  }

  // 5. `odem analyse` measures a finished run again with a changed [analysis]: only the packing
  //    region changes (the default 20 mm reaches above this bed, about one grain deep: null;
  //    0.5 mm: a fraction),
  //    every other metric is as the run wrote it; a folder without a finished run is refused.
  void analyse_measures_a_run_again() {
    auto analyse = [&](const fs::path& run, const std::string& extra) {
      const std::string c = std::string(ODEM_BINARY) + " analyse '" + (dir_ / "impact.toml").string() +
                            "' --out '" + run.string() + "' --quiet " + extra + " > '" +
                            (dir_ / "analyse.out").string() + "' 2>&1";
      const int status = std::system(c.c_str());
      return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    };
    const nlohmann::json original = read_json(b() / "summary.json");
    EXPECT_TRUE(original["crater"]["packing"]["before"].is_null());
    ASSERT_EQ(analyse(b(), "--set analysis.bottom_height=0.0005"), 0) << read_file(dir_ / "analyse.out");
    const nlohmann::json again = read_json(b() / "summary.json");
    EXPECT_EQ(again["crater"]["packing"]["height"], 0.0005);
    ASSERT_TRUE(again["crater"]["packing"]["before"].is_number()) << again["crater"]["packing"];
    EXPECT_GT(again["crater"]["packing"]["before"].get<double>(), 0.2);
    EXPECT_LT(again["crater"]["packing"]["before"].get<double>(), 0.75);
    nlohmann::json a_crater = again["crater"], o_crater = original["crater"];
    a_crater.erase("packing");
    o_crater.erase("packing");
    EXPECT_EQ(a_crater, o_crater);
    EXPECT_EQ(again["steps"], original["steps"]);
    fs::create_directories(dir_ / "empty");
    EXPECT_EQ(analyse(dir_ / "empty", ""), 2);
    EXPECT_NE(read_file(dir_ / "analyse.out").find("no summary.json"), std::string::npos)
        << read_file(dir_ / "analyse.out");
  }

  fs::path a() const { return dir_ / "runs" / "s1e5_h0.05_k0.5"; }   // the run with bonds that break
  fs::path b() const { return dir_ / "runs" / "s1e32_h0.05_k0.5"; }  // the unbreakable one
  std::string out_;                            // the last campaign invocation's output
  nlohmann::json summary_a_, summary_b_;       // as the first invocation wrote them
  fs::file_time_type mtime_b_;                 // of b's summary.json after the first invocation
};

TEST_F(CampaignRuns, RunsSkipsAndResumes) {
  ASSERT_NO_FATAL_FAILURE(both_runs_start_and_finish());
  ASSERT_NO_FATAL_FAILURE(campaign_csv_has_a_row_per_run());
  ASSERT_NO_FATAL_FAILURE(again_both_are_skipped());
  ASSERT_NO_FATAL_FAILURE(interrupted_run_is_resumed());
  ASSERT_NO_FATAL_FAILURE(campaign_figures_are_drawn());
  ASSERT_NO_FATAL_FAILURE(analyse_measures_a_run_again());
}

TEST_F(Campaign, BadCampaignFileIsExitStatus2) {
  std::string out;
  write_file(dir_ / "bad.toml", R"(case = "impact.toml"
[[matrix]]
tensile_strenght = [1e7]
drop_height = [0.1]
spin_energy_ratio = [0.0]
)");
  EXPECT_EQ(campaign("bad.toml", "", out), 2) << out;
  EXPECT_NE(out.find("matrix[0].tensile_strenght: unknown key"), std::string::npos) << out;
  EXPECT_NE(out.find("did you mean 'tensile_strength'"), std::string::npos) << out;

  write_file(dir_ / "bad2.toml", R"(case = "impact.toml"
[[matrix]]
tensile_strength = [1e7]
drop_height = [0.1, -0.5]
spin_energy_ratio = [0.0]
)");
  EXPECT_EQ(campaign("bad2.toml", "", out), 2) << out;
  EXPECT_NE(out.find("drop_height[1] = -0.5: must be"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir_ / "runs")) << "a bad campaign file started runs";
}

}  // namespace
