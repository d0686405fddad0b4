// perf/dt_sweep.py --ensemble: the statistics of ensemble means (checked against values worked
// out by hand from the definitions: mean, standard error s / sqrt(n), the mean of the paired
// differences of the same impacts and its standard error sd(d) / sqrt(n)), the --trend lines
// (ordinary least squares: b = Sxy / Sxx, se(b) = sqrt(s^2 / Sxx), s^2 = residual sum of squares /
// (n - 2)), the members' sideways moves, the case keys every run gets, the refusal of bad options
// and of a case without a projectile, and a whole smoke sweep with this build's odem.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include "tests/shell_command.h"

namespace {

namespace fs = std::filesystem;

const std::string kPython = "/usr/bin/python3";
const std::string kPerf = std::string(ODEM_SOURCE_DIR) + "/perf";

int run(const std::string& command, std::string& output) {
  return odem::test::run_shell(command, output);
}

// fake_run(out, summary, series_rows): a finished run's directory as dt_sweep reads it (an empty
// projectile_grains.csv, series.csv rows (t, broken_bonds) if given) and its odem_runs.Run.
const std::string kFakeRun = R"(
def fake_run(out, summary, series_rows=()):
    import odem_runs
    (out / "crater").mkdir(parents=True)
    (out / "crater" / "projectile_grains.csv").write_text("id,x,y,z,radius\n")
    if series_rows:
        (out / "series.csv").write_text("step,t,broken_bonds\n" +
                                        "".join(f"{i},{t},{b}\n" for i, (t, b) in enumerate(series_rows)))
    return odem_runs.Run(0, "", 0.0, out, summary)
)";

class DtSweep : public ::testing::Test {
 protected:
  void SetUp() override {
    if (std::system((kPython + " -c 'import tomllib' >/dev/null 2>&1").c_str()) != 0)
      GTEST_SKIP() << kPython << " with tomllib (Python >= 3.11) is needed";
  }
  // Runs a Python script (its asserts are the checks) that ends by printing "ok", with perf/ on
  // its module path (dt_sweep, odem_runs).
  static void expect_script_passes(const std::string& script) {
    std::string out;
    const std::string prelude = "import sys\nsys.path.insert(0, \"" + kPerf + "\")\n" + kFakeRun;
    ASSERT_EQ(run(kPython + " -c '" + prelude + script + "'", out), 0) << out;
    EXPECT_NE(out.find("ok"), std::string::npos) << out;
  }
};

// Three members with D_c 1, 2, 3 mm against two reference impacts with 2 and 4 mm: mean 2 mm,
// se 1/sqrt(3) mm; reference mean 3 mm. The error is paired over the two members both ran:
// differences -1, -2 mm, mean -1.5 mm, sd 1/sqrt(2) mm, se 0.5 mm; relative to 3 mm: error 1/2,
// se 1/6, bound 1/2 + 2/6. (The two-sample difference of the means would give 1/3.) Broken bonds
// 5, 5, 5 against 4, 6: differences +1, -1, error 0, se 1/5. Two runs of one impact that move
// together (D_c 1, 2 against 2, 3 mm) give error 1/2.5 and se 0: the scatter they share cancels.
// A metric the reference lacks (delta null in every reference) is left out.
TEST_F(DtSweep, EnsembleMeansAndStandardErrors) {
  const std::string script = R"(
import math, sys, tempfile
from pathlib import Path
import dt_sweep_metrics
root = Path(tempfile.mkdtemp())
def fake(k, d_c, delta, broken):
    return fake_run(root / f"run{k}", {"crater": {"diameter": d_c, "penetration_depth": delta},
                                       "counts": {"broken_bonds": broken}})
members = [fake(0, 1e-3, 1e-3, 5), fake(1, 2e-3, 2e-3, 5), fake(2, 3e-3, 3e-3, 5)]
refs = [fake(3, 2e-3, None, 4), fake(4, 4e-3, None, 6)]
m = dt_sweep_metrics.crater_ensemble_metrics(members, refs)
close = lambda a, b: abs(a - b) < 1e-12 * max(1.0, abs(b))
assert m["members"] == 3, m
assert close(m["D_c"], 2e-3) and close(m["D_c_se"], 1e-3 / math.sqrt(3)), m
assert m["paired"] == 2, m
assert close(m["D_c_error"], 1 / 2), m
assert close(m["D_c_error_se"], 1 / 6), m
assert close(m["broken_bonds_error"], 0.0) and close(m["broken_bonds_error_se"], 0.2), m
assert "delta_error" not in m, m
assert close(m["error"], 1 / 2), m
assert close(m["error_bound"], 1 / 2 + 2 / 6), m
together = dt_sweep_metrics.crater_ensemble_metrics([fake(5, 1e-3, 1e-3, 5), fake(6, 2e-3, 1e-3, 5)],
                                            [fake(7, 2e-3, 1e-3, 5), fake(8, 3e-3, 1e-3, 5)])
assert close(together["D_c_error"], 1 / 2.5) and together["D_c_error_se"] == 0.0, together
print("ok")
)";
  expect_script_passes(script);
}

// --series-times: the broken bonds a run had reached by a time are those of series.csv's last row
// at or before it. Two members reach 2, 3 and 4, 6 bonds by 1 ms (rows at 0, 0.4, 0.9, 1.6 ms)
// against references at 2, 2 (rows at 0, 0.5, 1.0 ms: the row at exactly 1 ms counts): paired
// differences 0, 2 -> error 1 / 2 = 0.5, se 1 / 2 = 0.5 (sd sqrt(2), n 2); by 0.1 ms nothing has
// broken in the reference, so there is no relative error. The final metrics' error ignores them.
TEST_F(DtSweep, BrokenBondsByATimeArePairedToo) {
  const std::string script = R"(
import math, tempfile
from pathlib import Path
import dt_sweep_metrics
root = Path(tempfile.mkdtemp())
def fake(k, rows):
    return fake_run(root / f"run{k}", {"crater": {"diameter": 1e-3}, "counts": {"broken_bonds": rows[-1][1]}},
                    rows)
members = [fake(0, [(0, 0), (4e-4, 1), (9e-4, 2), (1.6e-3, 5)]),
           fake(1, [(0, 0), (4e-4, 3), (9e-4, 4), (1.6e-3, 6)])]
refs = [fake(2, [(0, 0), (5e-4, 1), (1e-3, 2)]), fake(3, [(0, 0), (5e-4, 1), (1e-3, 2)])]
assert dt_sweep_metrics.broken_bonds_by(members[0], [1e-4, 4e-4, 1e-3, 1.0]) == [0, 1, 2, 5]
assert dt_sweep_metrics.broken_bonds_by(refs[0], [1e-3]) == [2]
m = dt_sweep_metrics.crater_ensemble_metrics(members, refs, times=[1e-4, 1e-3])
close = lambda a, b: abs(a - b) < 1e-12 * max(1.0, abs(b))
assert close(m["broken_bonds_t0.001"], 3.0), m
assert close(m["broken_bonds_t0.001_error"], 0.5) and close(m["broken_bonds_t0.001_error_se"], 0.5), m
assert m["broken_bonds_t0.0001"] == 0.0 and "broken_bonds_t0.0001_error" not in m, m
assert close(m["broken_bonds_error"], 1.75) and close(m["error"], 1.75), m
print("ok")
)";
  expect_script_passes(script);
}

// Six runs at dt 1, 2, 3 with values 1, 3 | 3, 5 | 5, 7: the line is 0 + 2 dt through the three
// means (chi2 0 for 1 degree of freedom), residuals +-1, so s^2 = 6 / 4 and Sxx = 4:
// se(b) = sqrt(1.5 / 4). With dt_ref = 1 the line there is 2, so the setting at dt 3 has error
// |2 (3 - 1)| / 2 = 2 and standard error 2 se(b) / 2. NaN values are left out; fewer than three
// runs, or a single dt, give no line. The line's chi2 p-value is checked against the chi2 table.
// Lack of fit (Draper & Smith sec. 2.1), worked by hand: values 1, 3 | 3, 5 | 5, 7 | 7, 13 at
// dt 1 | 2 | 3 | 4 have means 2, 4, 6, 10; the line through the 8 runs is -1 + 2.6 dt (Sxx 10,
// Sxy 26), off the means by 0.4, -0.2, -0.8, 0.6: lack-of-fit sum 2 (0.16 + 0.04 + 0.64 + 0.36)
// = 2.4. The pure-error variance pooled within the settings is (2 + 2 + 2 + 18) / (8 - 4) = 6,
// so chi2 = 0.4 with 2 dof, p = exp(-0.2). (Each setting's own standard error would give 0.88:
// the wide setting at dt 4 would weigh less.) One run per setting leaves no pure error: no p.
TEST_F(DtSweep, TrendLinesPoolEveryRun) {
  const std::string script = R"(
import math, sys
import dt_sweep_metrics
nan = float("nan")
points = [(1, 1.0), (1, 3.0), (2, 3.0), (2, 5.0), (3, 5.0), (3, 7.0), (3, nan)]
fit = dt_sweep_metrics.crater_trend(points, 1.0)
close = lambda a, b: abs(a - b) < 1e-12 * max(1.0, abs(b))
assert close(fit["a"], 0.0) and close(fit["b"], 2.0), fit
assert close(fit["b_se"], math.sqrt(1.5 / 4)), fit
assert close(fit["value_at_reference"], 2.0), fit
assert close(fit["chi2"], 0.0) and fit["dof"] == 1 and fit["p"] == 1.0, fit
# chi2 p-values at the tabulated 5 % points (chi2 table, e.g. Abramowitz & Stegun 26.8):
# 3.841 (1 dof), 5.991 (2), 18.307 (10); and P(X >= 0.5) = 0.9189 for 3 dof.
for x, dof, want in ((3.841459, 1, 0.05), (5.991465, 2, 0.05), (18.307038, 10, 0.05), (0.5, 3, 0.918891)):
    assert abs(dt_sweep_metrics.chi2_p_value(x, dof) - want) < 1e-6, (x, dof, dt_sweep_metrics.chi2_p_value(x, dof))
assert math.isnan(dt_sweep_metrics.chi2_p_value(1.0, 0))
m = dt_sweep_metrics.crater_trend_metrics(3.0, {"D_c": fit, "delta": None}, 1.0)
assert close(m["D_c_trend_error"], 2.0), m
assert close(m["D_c_trend_error_se"], math.sqrt(1.5 / 4)), m
assert "delta_trend_error" not in m, m
assert close(m["error"], 2.0) and close(m["error_bound"], 2.0 + 2 * math.sqrt(1.5 / 4)), m
wide = dt_sweep_metrics.crater_trend([(1, 1.0), (1, 3.0), (2, 3.0), (2, 5.0), (3, 5.0), (3, 7.0),
                              (4, 7.0), (4, 13.0)], 1.0)
assert close(wide["a"], -1.0) and close(wide["b"], 2.6), wide
assert close(wide["chi2"], 0.4) and wide["dof"] == 2 and close(wide["p"], math.exp(-0.2)), wide
single = dt_sweep_metrics.crater_trend([(1, 1.0), (2, 2.5), (3, 3.0)], 1.0)
assert math.isnan(single["chi2"]) and math.isnan(single["p"]) and single["dof"] == 1, single
assert dt_sweep_metrics.crater_trend([(1, 1.0), (2, 2.0)], 1.0) is None
assert dt_sweep_metrics.crater_trend([(1, 1.0), (1, 2.0), (1, 3.0)], 1.0) is None
print("ok")
)";
  expect_script_passes(script);
}

// Member 0 keeps the case's centre; the others are moved sideways (z kept), to distinct places
// no farther than the offset. A member's move does not depend on the ensemble's size, and the
// moves cover the disc evenly: the mean squared move of 200 members is that of a uniform disc,
// offset^2 / 2, within 2 %.
TEST_F(DtSweep, EnsembleMembersMoveTheProjectileSideways) {
  const std::string script = R"(
import math, sys, tempfile
from pathlib import Path
import dt_sweep_metrics
case = Path(tempfile.mkdtemp()) / "case.toml"
case.write_text("[[agglomerate]]\ncenter = [0.001, -0.002, 0.01]\n")
sets = dt_sweep_metrics.member_offsets(case, 6, 5e-4)
assert len(sets) == 6 and sets[0] == {}, sets
moved = [[float(x) for x in s["agglomerate.0.center"].strip("[]").split(",")] for s in sets[1:]]
shift = [math.hypot(c[0] - 0.001, c[1] + 0.002) for c in moved]
assert all(c[2] == 0.01 for c in moved), moved
assert all(0 < d <= 5e-4 * (1 + 1e-12) for d in shift), shift
assert len({(round(c[0], 12), round(c[1], 12)) for c in moved}) == 5, moved
more = dt_sweep_metrics.member_offsets(case, 200, 5e-4)
assert more[:6] == sets, (more[:6], sets)
square = [sum((float(x) - c) ** 2 for x, c in zip(s["agglomerate.0.center"].strip("[]").split(",")[:2],
                                                  (0.001, -0.002))) for s in more[1:]]
assert abs(sum(square) / len(square) / (5e-4 ** 2 / 2) - 1) < 0.02, sum(square) / len(square)
print("ok")
)";
  expect_script_passes(script);
}

// --reuse: a finished run (summary.json) is reused only when its recorded command is the same (the
// same run reached through a linked folder too); another --set value, or no summary (a failed
// run), runs odem again. The odem here is a script that counts its calls and writes a summary.
TEST_F(DtSweep, ReuseSkipsOnlyFinishedRunsOfTheSameCommand) {
  const std::string script = R"(
import json, os, stat, sys, tempfile
from pathlib import Path
import odem_runs
root = Path(tempfile.mkdtemp())
calls = root / "calls"
fake = root / "odem"
fake.write_text("#!/bin/sh\necho x >> " + str(calls) + "\nout=$4\nmkdir -p $out\n"
                "[ \"$6\" = simulation.dt=fail ] && exit 3\n"
                "echo {\\\"wall_seconds\\\": 2.5} > $out/summary.json\n")
fake.chmod(fake.stat().st_mode | stat.S_IEXEC)
count = lambda: len(calls.read_text().split()) if calls.exists() else 0
out = root / "run"
r = odem_runs.run(str(fake), "case.toml", out, {"simulation.dt": "1e-7"}, threads=1, reuse=True)
assert r.exit_code == 0 and r.summary == {"wall_seconds": 2.5} and count() == 1, (r, count())
r = odem_runs.run(str(fake), "case.toml", out, {"simulation.dt": "1e-7"}, threads=1, reuse=True)
assert r.exit_code == 0 and r.summary["wall_seconds"] == 2.5 and count() == 1, (r, count())
linked = root / "linked"
linked.symlink_to(root)
r = odem_runs.run(str(fake), "case.toml", linked / "run", {"simulation.dt": "1e-7"}, threads=1, reuse=True)
assert r.exit_code == 0 and count() == 1, (r, count())
r = odem_runs.run(str(fake), "case.toml", out, {"simulation.dt": "1e-7"}, threads=1)
assert count() == 2, count()
r = odem_runs.run(str(fake), "case.toml", out, {"simulation.dt": "2e-7"}, threads=1, reuse=True)
assert count() == 3, count()
failed = root / "failed"
for _ in range(2):
    r = odem_runs.run(str(fake), "case.toml", failed, {"simulation.dt": "fail"}, threads=1, reuse=True)
    assert r.exit_code == 3 and not (failed / "command.json").exists(), r
assert count() == 5, count()
print("ok")
)";
  expect_script_passes(script);
}

// The reference's dt: a quarter of the smallest swept dt by default (the issue's dt/4), or
// --reference-fraction x recommended, which must lie below every swept dt.
TEST_F(DtSweep, ReferenceDtIsAQuarterOfTheSmallestOrTheGivenFraction) {
  const std::string script = R"(
import dt_sweep
assert dt_sweep.reference_dt([4, 2, 1], 3e-7, None) == 0.25 * 3e-7
assert dt_sweep.reference_dt([4, 0.5, 1], 3e-7, None) == 0.125 * 3e-7
assert dt_sweep.reference_dt([4, 2, 1, 0.5], 3e-7, 0.25) == 0.25 * 3e-7
for fraction in (0.5, 0.7):
    try:
        dt_sweep.reference_dt([4, 2, 1, 0.5], 3e-7, fraction)
        raise AssertionError(f"{fraction} accepted")
    except SystemExit as e:
        assert "must lie below every swept dt fraction (the smallest is 0.5" in str(e), e
print("ok")
)";
  expect_script_passes(script);
}

// The case keys every run gets: the --set keys, and for a crater run also the fixed end time with
// no early stop, figures or snapshots.
TEST_F(DtSweep, BaseSetsAreTheSetKeysPlusTheCraterRunKeys) {
  const std::string script = R"(
from argparse import Namespace
import dt_sweep
args = Namespace(set=[("bond.tensile_strength", "1.4e7")], end_time=0.05)
assert dt_sweep.base_sets(args, "chung-ooi") == {"bond.tensile_strength": "1.4e7"}
assert dt_sweep.base_sets(args, "crater") == {
    "bond.tensile_strength": "1.4e7", "simulation.end_time": "0.05", "simulation.stop_kinetic_energy": "0.0",
    "analysis.figures": "false", "output.snapshot_every": "0.0"}, dt_sweep.base_sets(args, "crater")
print("ok")
)";
  expect_script_passes(script);
}

// A whole --smoke sweep of Chung & Ooi Test 1 with this build's odem: it names a dt within 1 %, and
// the --set key reaches every odem command it ran, the dt probe's included. A key odem does not know
// and an odem that is not there end the sweep with odem's message or the path, not a traceback.
TEST_F(DtSweep, SmokeSweepPassesSetKeysToEveryRun) {
  const fs::path dir = fs::temp_directory_path() / ("odem_dt_sweep_smoke_" + std::to_string(getpid()));
  const std::string sweep = kPython + " '" + kPerf + "/dt_sweep.py' --scenes test1 --smoke --out '" +
                            dir.string() + "'";
  std::string out;
  ASSERT_EQ(run(sweep + " --odem '" + ODEM_BINARY + "' --set output.progress_every=1e-5", out), 0) << out;
  EXPECT_NE(out.find("test1: cheapest within 1 %"), std::string::npos) << out;
  int commands = 0;
  for (const auto& run_dir : fs::directory_iterator(dir / "runs" / "test1")) {
    std::ifstream f(run_dir.path() / "command.json");
    std::stringstream command;
    command << f.rdbuf();
    EXPECT_NE(command.str().find("\"output.progress_every=1e-5\""), std::string::npos)
        << run_dir.path() << ": " << command.str();
    ++commands;
  }
  EXPECT_EQ(commands, 3) << "the probe and the two smoke dt";  // SMOKE["test1"]: dt 1x and 0.1x
  EXPECT_EQ(run(sweep + " --odem '" + ODEM_BINARY + "' --set output.series_every=1e-5", out), 1) << out;
  EXPECT_NE(out.find("output.series_every: unknown key"), std::string::npos) << out;
  EXPECT_EQ(out.find("Traceback"), std::string::npos) << out;
  EXPECT_EQ(run(sweep + " --odem /nonexistent/odem", out), 1) << out;
  EXPECT_NE(out.find("/nonexistent/odem: cannot run it"), std::string::npos) << out;
  EXPECT_EQ(out.find("Traceback"), std::string::npos) << out;
  fs::remove_all(dir);
}

TEST_F(DtSweep, BadEnsembleOptionsAreRefused) {
  const std::string sweep = kPython + " '" + kPerf + "/dt_sweep.py' --odem /nonexistent/odem";
  std::string out;
  // Each is refused by the argument check (exit 2) with a message naming the option.
  const std::pair<std::string, std::string> refused[] = {
      {"--ensemble 0", "--ensemble must be at least 1"},
      {"--ensemble-offset -1", "--ensemble-offset must be >= 0"},
      {"--members 4:0", "--members and --reference-members must be at least 1"},
      {"--members 4-60", "expected FRACTION:MEMBERS"},
      {"--set bond.tensile_strength", "expected KEY=VALUE"},
      {"--jobs 0", "--jobs must be at least 1"},
      {"--series-times 0.002,0", "--series-times must be > 0"},
      {"--reference-fraction 0", "--reference-fraction must be > 0"},
      {"--reference-members -1", "--members and --reference-members must be at least 1"},
      {"--jobs 2", "time them with --cost cpu"},
      {"--trend --skins 0,5e-5", "--trend fits the metrics against dt alone"},
      {"--set simulation.dt=1e-7", "--set simulation.dt: the sweep sets this key itself (--fractions)"},
      {"--set simulation.end_time=1", "--set simulation.end_time: the sweep sets this key itself (--end-time)"},
      {"--axis simulation.steps=1,2 --set simulation.steps=3", "the sweep sets this key itself (--axis)"}};
  for (const auto& [options, message] : refused) {
    EXPECT_EQ(run(sweep + " " + options + " --out " + fs::temp_directory_path().string(), out), 2)
        << options << "\n" << out;
    EXPECT_NE(out.find(message), std::string::npos) << options << "\n" << out;
  }
  // A case without a projectile: refused before any run (the odem given does not exist).
  const fs::path dir = fs::temp_directory_path() / ("odem_dt_sweep_case_" + std::to_string(getpid()));
  EXPECT_NE(run(sweep + " --scenes crater --ensemble 2 --crater-case '" + std::string(ODEM_SOURCE_DIR) +
                    "/perf/cases/chung_ooi_test1.toml' --out '" + dir.string() + "'", out), 0) << out;
  EXPECT_NE(out.find("has no [[agglomerate]] with a center"), std::string::npos) << out;
  fs::remove_all(dir);
}

}  // namespace
