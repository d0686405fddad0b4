#!/usr/bin/python3
"""Runs a crater campaign: one odem impact run per combination of bond strength, drop height and spin.

    /usr/bin/python3 host/python/crater_campaign.py CAMPAIGN.toml [--odem PATH] [--jobs N] [--dry-run]

The campaign file (cases/README.md, "Crater campaigns"):

    case = "impact.toml"        # impact case, relative to this file: [[agglomerate]] 0 is the
                                # projectile, [bond], [analysis] crater = true
    out = "runs"                # campaign folder, relative to this file; run i in out/<name>
    checkpoint_every = 0.01     # simulated s between checkpoints (output.checkpoint_every); 0 = none
    figures = true              # per-run figures and the campaign figures (out/figures/)
    gravity = 9.81              # g (m/s^2) for V_p = sqrt(2 g h)
    [[matrix]]                  # every combination of the lists is a run
    tensile_strength = [1e7, 5e7, 1e32]   # bond.tensile_strength = bond.shear_strength (Pa)
    drop_height = [0.1, 0.5]              # h (m): agglomerate.0.velocity = [0, 0, -sqrt(2 g h)]
    spin_energy_ratio = [0.0]             # agglomerate.0.spin_energy_ratio = K_w / K_v

A run whose folder has a summary.json with a "crater" section is done and skipped; one with a
checkpoint.h5 (and no such summary) is resumed; any other is started. Every run is
`odem run CASE --out DIR --quiet --resume --set ...`, logged to DIR/odem.log. A failed run is
reported and the campaign goes on; the exit status is 1 when a run failed. SIGINT (Ctrl-C) or
SIGTERM stops the campaign: the running odem processes get SIGINT, write their checkpoints and
exit; the next invocation resumes them (exit status 130). At the end out/campaign.csv gets a row
per run, and with figures = true host/python/crater_figures.py draws out/figures/.

Exit status: 0 all runs done, 1 a run or the figures failed, 2 bad campaign file or arguments,
130 interrupted.
"""
import argparse
import csv
import difflib
import io
import json
import math
import os
import shlex
import shutil
import signal
import subprocess
import sys
import time
import tomllib
from decimal import Decimal

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))  # host/python/ -> the repository

TOP_KEYS = ("case", "out", "checkpoint_every", "figures", "gravity", "matrix")
MATRIX_KEYS = ("tensile_strength", "drop_height", "spin_energy_ratio")

CSV_COLUMNS = [
    "name", "tensile_strength", "drop_height", "spin_energy_ratio", "speed", "D_c",
    "diameter_method", "crater_depth", "rim_height", "penetration_depth", "broken_bond_percent",
    "fragment_count", "largest_fragment_fraction", "most_probable_radius", "most_probable_depth",
    "packing_before", "packing_after", "packing_change_percent", "steps", "simulated_time",
    "wall_seconds", "stopped_at_rest",
]


class CampaignError(Exception):
    """A problem with the campaign file or the command line: exit status 2."""


def say(msg):
    print("crater_campaign: " + msg, flush=True)


# ---------------------------------------------------------------------------------------------
# The campaign file


def number_text(x):
    """Shortest text of x that reads back as x, compact and filesystem-safe: 1e7, 5e7, 1e32, 0.1,
    2, 0.3, 2.5e-5 (fixed notation for 1e-3 <= |x| < 1e4, else mantissa e exponent)."""
    if x == 0:
        return "0"
    d = Decimal(repr(float(x))).normalize()
    sign, digits, _ = d.as_tuple()
    adjusted = d.adjusted()
    if -3 <= adjusted < 4:
        text = format(d, "f")
    else:
        mantissa = str(digits[0]) + ("." + "".join(map(str, digits[1:])) if len(digits) > 1 else "")
        text = "%se%d" % (mantissa, adjusted)
    return ("-" if sign else "") + text


def toml_number(x):
    """x as a TOML float (repr round-trips: 10000000.0, 1e+32, -1.4007141035914503)."""
    return repr(float(x))


def unknown_key_message(where, key, allowed):
    close = difflib.get_close_matches(key, allowed, n=1)
    hint = "; did you mean '%s'?" % close[0] if close else ""
    return "%s%s: unknown key%s (allowed: %s)" % (where, key, hint, ", ".join(allowed))


def shown(v):
    """A value as the campaign file writes it."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(shown(x) for x in v) + "]"
    return repr(v)


def is_number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)


class Run:
    def __init__(self, campaign, tensile_strength, drop_height, spin_energy_ratio):
        self.tensile_strength = float(tensile_strength)
        self.drop_height = float(drop_height)
        self.spin_energy_ratio = float(spin_energy_ratio)
        self.speed = math.sqrt(2.0 * campaign.gravity * self.drop_height)
        self.name = "s%s_h%s_k%s" % (number_text(self.tensile_strength), number_text(self.drop_height),
                                     number_text(self.spin_energy_ratio))
        self.dir = os.path.join(campaign.out, self.name)
        self.campaign = campaign
        self.result = None  # "skipped", "done", "failed", "interrupted"
        self.returncode = None

    def state(self):
        """'skip' (done: summary.json with a crater section), 'resume' (checkpoint.h5), 'start'."""
        if summary_with_crater(self.dir) is not None:
            return "skip"
        if os.path.isfile(os.path.join(self.dir, "checkpoint.h5")):
            return "resume"
        return "start"

    def overrides(self):
        c = self.campaign
        s = [
            "bond.tensile_strength=" + toml_number(self.tensile_strength),
            "bond.shear_strength=" + toml_number(self.tensile_strength),
            "agglomerate.0.velocity=[0.0, 0.0, %s]" % toml_number(-self.speed),
            "agglomerate.0.spin_energy_ratio=" + toml_number(self.spin_energy_ratio),
            "analysis.figures=" + ("true" if c.figures else "false"),
        ]
        if c.checkpoint_every > 0:
            if c.case_has_output:
                s.append("output.checkpoint_every=" + toml_number(c.checkpoint_every))
            else:  # --set may add a key to an existing table only: add the table
                s.append("output={checkpoint_every = %s}" % toml_number(c.checkpoint_every))
        return s

    def command(self, odem):
        cmd = [odem, "run", self.campaign.case, "--out", self.dir, "--quiet", "--resume"]
        for o in self.overrides():
            cmd += ["--set", o]
        return cmd


class Campaign:
    def __init__(self, path):
        self.path = os.path.abspath(path)
        base = os.path.dirname(self.path)
        label = path
        try:
            with open(self.path, "rb") as f:
                data = tomllib.load(f)
        except FileNotFoundError:
            raise CampaignError("%s: no such campaign file" % label)
        except OSError as e:
            raise CampaignError("%s: cannot read: %s" % (label, e.strerror))
        except tomllib.TOMLDecodeError as e:
            raise CampaignError("%s: TOML syntax error: %s" % (label, e))
        pre = label + ": "

        for key in data:
            if key not in TOP_KEYS:
                raise CampaignError(unknown_key_message(pre, key, TOP_KEYS))

        def get(key, kind, default, check=None, must=""):
            if key not in data:
                if default is None:
                    raise CampaignError("%s%s: missing (required)" % (pre, key))
                return default
            v = data[key]
            ok = is_number(v) if kind == "number" else isinstance(v, kind)
            if not ok:
                what = {"number": "a number", str: "a string", bool: "true or false"}[kind]
                raise CampaignError("%s%s = %s: must be %s" % (pre, key, shown(v), what))
            if check and not check(v):
                raise CampaignError("%s%s = %s: must be %s" % (pre, key, shown(v), must))
            return v

        case = get("case", str, None, lambda v: v != "", "a file name")
        self.case = os.path.normpath(os.path.join(base, case))
        out = get("out", str, "runs", lambda v: v != "", "a folder name")
        self.out = os.path.normpath(os.path.join(base, out))
        self.checkpoint_every = float(get("checkpoint_every", "number", 0.0,
                                          lambda v: math.isfinite(v) and v >= 0, ">= 0 (0 = none)"))
        self.figures = get("figures", bool, False)
        self.gravity = float(get("gravity", "number", 9.81, lambda v: math.isfinite(v) and v > 0, "> 0"))

        matrices = data.get("matrix")
        if matrices is None:
            raise CampaignError("%smatrix: missing (at least one [[matrix]] table)" % pre)
        if not isinstance(matrices, list) or not matrices or not all(isinstance(m, dict) for m in matrices):
            raise CampaignError("%smatrix: must be one or more [[matrix]] tables" % pre)

        checks = {
            "tensile_strength": (lambda v: v > 0, "> 0 (1e32 = never breaks)"),
            "drop_height": (lambda v: v > 0, "> 0"),
            "spin_energy_ratio": (lambda v: v >= 0, ">= 0"),
        }
        self.runs = []
        seen = {}
        for i, m in enumerate(matrices):
            where = "%smatrix[%d]." % (pre, i)
            for key in m:
                if key not in MATRIX_KEYS:
                    raise CampaignError(unknown_key_message(where, key, MATRIX_KEYS))
            lists = {}
            for key in MATRIX_KEYS:
                if key not in m:
                    raise CampaignError("%s%s: missing (a list of numbers)" % (where, key))
                v = m[key]
                if is_number(v):
                    v = [v]
                if not isinstance(v, list):
                    raise CampaignError("%s%s = %s: must be a list of numbers" % (where, key, shown(v)))
                if not v:
                    raise CampaignError("%s%s = []: must not be empty" % (where, key))
                check, must = checks[key]
                for j, x in enumerate(v):
                    if not is_number(x) or not math.isfinite(x) or not check(x):
                        raise CampaignError("%s%s[%d] = %s: must be a finite number %s" % (where, key, j, shown(x), must))
                lists[key] = v
            for s in lists["tensile_strength"]:
                for h in lists["drop_height"]:
                    for k in lists["spin_energy_ratio"]:
                        run = Run(self, s, h, k)
                        if run.name in seen:  # the same run in another matrix: run once
                            continue
                        seen[run.name] = run
                        self.runs.append(run)

        self.check_case(label)

    def check_case(self, label):
        """The case must exist and be an impact case with crater analysis."""
        shown = os.path.relpath(self.case)
        if not os.path.isfile(self.case):
            raise CampaignError("%s: case = %s: no such file" % (label, shown))
        try:
            with open(self.case, "rb") as f:
                case = tomllib.load(f)
        except (OSError, tomllib.TOMLDecodeError) as e:
            raise CampaignError("%s: case = %s: cannot read it: %s" % (label, shown, e))
        aggl = case.get("agglomerate")
        if not isinstance(aggl, list) or not aggl:
            raise CampaignError("%s: case = %s: has no [[agglomerate]] (the projectile)" % (label, shown))
        if not isinstance(case.get("bond"), dict):
            raise CampaignError("%s: case = %s: has no [bond] table" % (label, shown))
        analysis = case.get("analysis")
        if not isinstance(analysis, dict) or analysis.get("crater") is not True:
            raise CampaignError("%s: case = %s: needs [analysis] crater = true" % (label, shown))
        self.case_has_output = isinstance(case.get("output"), dict)
        g = case.get("simulation", {}).get("gravity", [0.0, 0.0, -9.81])
        try:
            g_case = math.sqrt(sum(float(c) ** 2 for c in g))
        except (TypeError, ValueError):
            g_case = self.gravity
        if abs(g_case - self.gravity) > 1e-9 * self.gravity:
            say("warning: the case's |gravity| is %g m/s^2, the campaign's gravity %g: V_p = sqrt(2 g h) "
                "uses %g, summary.json's drop_height the case's" % (g_case, self.gravity, self.gravity))
        # [prepare] caches a bed the runs share: several jobs must not prepare it at once.
        prepare = case.get("prepare")
        self.bed_file = None
        if isinstance(prepare, dict) and isinstance(prepare.get("bed_file"), str):
            self.bed_file = os.path.join(os.path.dirname(self.case), prepare["bed_file"])


def summary_with_crater(run_dir):
    try:
        with open(os.path.join(run_dir, "summary.json")) as f:
            summary = json.load(f)
    except (OSError, ValueError):
        return None
    if isinstance(summary, dict) and isinstance(summary.get("crater"), dict):
        return summary
    return None


# ---------------------------------------------------------------------------------------------
# Running


def find_odem(given):
    if given:
        path = given if os.sep in given else (shutil.which(given) or given)
        if not (os.path.isfile(path) and os.access(path, os.X_OK)):
            raise CampaignError("--odem %s: not an executable file" % given)
        return os.path.abspath(path)
    built = os.path.join(REPO, "build", "none", "odem")
    if os.path.isfile(built) and os.access(built, os.X_OK):
        return built
    found = shutil.which("odem")
    if found:
        return found
    raise CampaignError("odem not found: build it (cmake --build build/none) or give --odem PATH")


def log_tail(path, lines=15):
    try:
        with open(path, errors="replace") as f:
            text = f.read().splitlines()
    except OSError:
        return "    (no log)"
    return "\n".join("    " + line for line in text[-lines:])


def checkpoint_step(run_dir):
    """The step of run_dir/checkpoint.h5, when h5py can tell (for the messages only)."""
    try:
        import h5py
        with h5py.File(os.path.join(run_dir, "checkpoint.h5"), "r") as f:
            return int(f.attrs["step"])
    except Exception:  # no h5py, or another layout: the message goes without the step
        return None


class Scheduler:
    def __init__(self, campaign, odem, jobs, env):
        self.campaign = campaign
        self.odem = odem
        self.jobs = jobs
        self.env = env
        self.running = []  # (run, Popen, log file)
        self.interrupted = 0

    def on_signal(self, signum, frame):
        if not self.interrupted:
            say("%s: stopping; the running odem processes write their checkpoints"
                % signal.Signals(signum).name)
        self.interrupted = signum
        self.forward()

    def forward(self):
        """One SIGINT to each running odem not yet sent one: it checkpoints and exits with 130."""
        for run, proc, _ in self.running:
            if proc.poll() is None and not getattr(proc, "signalled", False):
                proc.signalled = True
                try:
                    proc.send_signal(signal.SIGINT)
                except ProcessLookupError:
                    pass

    def start(self, run, action):
        os.makedirs(run.dir, exist_ok=True)
        cmd = run.command(self.odem)
        log_path = os.path.join(run.dir, "odem.log")
        log = open(log_path, "a")
        if action == "resume":
            step = checkpoint_step(run.dir)
            what = "resume from checkpoint.h5" + (" at step %d" % step if step is not None else "")
        else:
            what = "start from the beginning"
        log.write("# crater_campaign %s: %s\n# %s\n" % (time.strftime("%Y-%m-%d %H:%M:%S"), what,
                                                       shlex.join(cmd)))
        log.flush()
        say("%s %s: %s" % (action, run.name, what))
        # Own process group: a terminal's Ctrl-C reaches the campaign only, which passes one
        # SIGINT on to each child (odem checkpoints on the first).
        proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                env=self.env, process_group=0)
        self.running.append((run, proc, log))

    def finish(self, run, proc, log):
        log.close()
        rc = proc.returncode
        run.returncode = rc
        log_path = os.path.join(run.dir, "odem.log")
        if rc == 0 and summary_with_crater(run.dir) is not None:
            run.result = "done"
            s = summary_with_crater(run.dir)
            c = s["crater"]
            say("done %s: D_c = %s m, penetration %s m, broken bonds %s %%, %s steps"
                % (run.name, fmt(c.get("diameter")), fmt(c.get("penetration_depth")),
                   fmt(c.get("broken_bond_percent")), s.get("steps")))
        elif rc == 130 or (self.interrupted and rc in (-signal.SIGINT, -signal.SIGTERM)):
            run.result = "interrupted"
            if rc == 130:
                say("interrupted %s: checkpoint written; run the campaign again to resume it" % run.name)
            else:
                say("interrupted %s before its step loop (killed by signal %d); it starts again next time"
                    % (run.name, -rc))
        else:
            run.result = "failed"
            why = ("exit code %d" % rc) if rc >= 0 else ("killed by signal %d" % -rc)
            if rc == 0:
                why = "exit code 0 but no summary.json with a crater section"
            say("FAILED %s: %s; the end of %s:\n%s" % (run.name, why, log_path, log_tail(log_path)))

    def gated(self):
        """While a [prepare] bed is being made by a running job, start no other."""
        bed = self.campaign.bed_file
        return bed is not None and self.running and not os.path.exists(bed)

    def run_all(self, todo):
        pending = list(todo)
        while pending or self.running:
            while (pending and not self.interrupted and len(self.running) < self.jobs
                   and not self.gated()):
                run, action = pending.pop(0)
                self.start(run, action)
            if self.interrupted:  # also a run started while the signal came
                self.forward()
            time.sleep(0.05)
            still = []
            for item in self.running:
                if item[1].poll() is None:
                    still.append(item)
                else:
                    self.finish(*item)
            self.running = still
            if self.interrupted and pending:
                for run, _ in pending:
                    run.result = "not started"
                pending = []


def fmt(v):
    return "%.4g" % v if is_number(v) else "n/a"


# ---------------------------------------------------------------------------------------------
# Results


def csv_value(v):
    if v is None:
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v) if math.isfinite(v) else ""
    return str(v)


def csv_row(run):
    row = {"name": run.name, "tensile_strength": run.tensile_strength, "drop_height": run.drop_height,
           "spin_energy_ratio": run.spin_energy_ratio}
    s = summary_with_crater(run.dir)
    if s is None:
        return row
    c = s.get("crater", {})
    impact = s.get("impact") if isinstance(s.get("impact"), dict) else {}
    packing = c.get("packing") if isinstance(c.get("packing"), dict) else {}
    row.update({
        "speed": impact.get("speed", run.speed),
        "D_c": c.get("diameter"),
        "diameter_method": c.get("diameter_method"),
        "crater_depth": c.get("depth"),
        "rim_height": c.get("rim_height"),
        "penetration_depth": c.get("penetration_depth"),
        "broken_bond_percent": c.get("broken_bond_percent", s.get("broken_bonds_percent")),
        "fragment_count": c.get("fragment_count"),
        "largest_fragment_fraction": c.get("largest_fragment_fraction"),
        "most_probable_radius": c.get("most_probable_radius"),
        "most_probable_depth": c.get("most_probable_depth"),
        "packing_before": packing.get("before"),
        "packing_after": packing.get("after"),
        "packing_change_percent": packing.get("change_percent"),
        "steps": s.get("steps"),
        "simulated_time": s.get("simulated_time"),
        "wall_seconds": s.get("wall_seconds"),
        "stopped_at_rest": s.get("stopped_at_rest"),
    })
    return row


def write_csv(campaign):
    os.makedirs(campaign.out, exist_ok=True)
    path = os.path.join(campaign.out, "campaign.csv")
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(CSV_COLUMNS)
    for run in campaign.runs:
        row = csv_row(run)
        w.writerow([csv_value(row.get(k)) for k in CSV_COLUMNS])
    tmp = path + ".tmp.%d" % os.getpid()
    with open(tmp, "w") as f:
        f.write(buf.getvalue())
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)
    return path


def draw_figures(campaign):
    out = os.path.join(campaign.out, "figures")
    dirs = [r.dir for r in campaign.runs if summary_with_crater(r.dir) is not None]
    if not dirs:
        say("no finished run: no campaign figures")
        return True
    cmd = [sys.executable, os.path.join(HERE, "crater_figures.py")] + dirs + ["--out", out]
    say("figures: %s" % shlex.join(cmd))
    rc = subprocess.call(cmd)
    if rc != 0:
        say("FAILED: crater_figures.py exited with %d" % rc)
        return False
    return True


# ---------------------------------------------------------------------------------------------


def main(argv=None):
    ap = argparse.ArgumentParser(
        description="Crater campaign: one odem impact run per combination of bond strength, drop "
                    "height and spin (cases/README.md, \"Crater campaigns\").",
        epilog="With --jobs N > 1 set OMP_NUM_THREADS so that N x threads <= the cores; unset, each "
               "run gets OMP_NUM_THREADS=1.")
    ap.add_argument("campaign", help="campaign file (TOML)")
    ap.add_argument("--odem", help="odem binary (default: build/none/odem of this repository, else odem on PATH)")
    ap.add_argument("--jobs", type=int, default=1, help="runs at a time (default 1)")
    ap.add_argument("--dry-run", action="store_true", help="print the runs and what would happen to each")
    a = ap.parse_args(argv)
    try:
        if a.jobs < 1:
            raise CampaignError("--jobs %d: must be >= 1" % a.jobs)
        campaign = Campaign(a.campaign)
        odem = None
        if not a.dry_run:
            odem = find_odem(a.odem)
    except CampaignError as e:
        print("crater_campaign: error: %s" % e, file=sys.stderr)
        return 2

    plan = [(run, run.state()) for run in campaign.runs]
    say("%d runs of %s in %s" % (len(plan), os.path.relpath(campaign.case), os.path.relpath(campaign.out)))
    if a.dry_run:
        shown_odem = a.odem or find_odem_quiet()
        for run, action in plan:
            what = {"skip": "skip (done: summary.json has a crater section)",
                    "resume": "resume (checkpoint.h5, no summary)",
                    "start": "start"}[action]
            print("%-28s V_p = %.6g m/s  %s" % (run.name, run.speed, what))
            if action != "skip":
                print("    " + shlex.join(run.command(shown_odem)))
        return 0

    env = dict(os.environ)
    if a.jobs > 1:
        cores = os.cpu_count() or 1
        if "OMP_NUM_THREADS" not in os.environ:
            env["OMP_NUM_THREADS"] = "1"
            say("--jobs %d: each run gets OMP_NUM_THREADS=1 (set OMP_NUM_THREADS to choose; "
                "keep jobs x threads <= %d cores)" % (a.jobs, cores))
        else:
            try:
                threads = int(os.environ["OMP_NUM_THREADS"].split(",")[0])
            except ValueError:
                threads = 1
            if a.jobs * threads > cores:
                say("warning: --jobs %d x OMP_NUM_THREADS=%d > %d cores" % (a.jobs, threads, cores))

    todo = []
    for run, action in plan:
        if action == "skip":
            run.result = "skipped"
            say("skip %s: done (summary.json has a crater section)" % run.name)
        else:
            todo.append((run, action))

    sched = Scheduler(campaign, odem, a.jobs, env)
    old_int = signal.signal(signal.SIGINT, sched.on_signal)
    old_term = signal.signal(signal.SIGTERM, sched.on_signal)
    try:
        sched.run_all(todo)
    finally:
        signal.signal(signal.SIGINT, old_int)
        signal.signal(signal.SIGTERM, old_term)

    counts = {}
    for run in campaign.runs:
        counts[run.result] = counts.get(run.result, 0) + 1
    tally = ", ".join("%d %s" % (n, k) for k, n in sorted(counts.items()))
    if sched.interrupted:
        say("interrupted (%s); run the same command again to resume" % tally)
        return 130

    failed = [r for r in campaign.runs if r.result == "failed"]
    path = write_csv(campaign)
    say("wrote %s" % os.path.relpath(path))
    ok = True
    if campaign.figures:
        ok = draw_figures(campaign)
    say("%d runs: %s" % (len(campaign.runs), tally))
    if failed:
        say("failed runs: %s" % ", ".join("%s (exit %s)" % (r.name, r.returncode) for r in failed))
    return 1 if failed or not ok else 0


def find_odem_quiet():
    try:
        return find_odem(None)
    except CampaignError:
        return "odem"


if __name__ == "__main__":
    sys.exit(main())
