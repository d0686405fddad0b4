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

Modules beside this script: campaign_file.py (the campaign file and its runs),
campaign_scheduler.py (the odem processes).

Exit status: 0 all runs done, 1 a run or the figures failed, 2 bad campaign file or arguments,
130 interrupted.
"""
import argparse
import csv
import io
import math
import os
import shlex
import signal
import subprocess
import sys

from campaign_file import Campaign, CampaignError, say, summary_with_crater
from campaign_scheduler import Scheduler, find_odem, find_odem_quiet

HERE = os.path.dirname(os.path.abspath(__file__))

CSV_COLUMNS = [
    "name", "tensile_strength", "drop_height", "spin_energy_ratio", "speed", "D_c",
    "diameter_method", "crater_depth", "rim_height", "penetration_depth", "broken_bond_percent",
    "fragment_count", "largest_fragment_fraction", "most_probable_radius", "most_probable_depth",
    "packing_before", "packing_after", "packing_change_percent", "steps", "simulated_time",
    "wall_seconds", "stopped_at_rest",
]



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


# ---------------------------------------------------------------------------------------------


def parse_arguments(argv):
    ap = argparse.ArgumentParser(
        description="Crater campaign: one odem impact run per combination of bond strength, drop "
                    "height and spin (cases/README.md, \"Crater campaigns\").",
        epilog="With --jobs N > 1 set OMP_NUM_THREADS so that N x threads <= the cores; unset, each "
               "run gets OMP_NUM_THREADS=1.")
    ap.add_argument("campaign", help="campaign file (TOML)")
    ap.add_argument("--odem", help="odem binary (default: build/none/odem of this repository, else odem on PATH)")
    ap.add_argument("--jobs", type=int, default=1, help="runs at a time (default 1)")
    ap.add_argument("--dry-run", action="store_true", help="print the runs and what would happen to each")
    return ap.parse_args(argv)


def print_dry_run(plan, given_odem):
    """The runs and what would happen to each (--dry-run)."""
    shown_odem = given_odem or find_odem_quiet()
    for run, action in plan:
        what = {"skip": "skip (done: summary.json has a crater section)",
                "resume": "resume (checkpoint.h5, no summary)",
                "start": "start"}[action]
        print("%-28s V_p = %.6g m/s  %s" % (run.name, run.speed, what))
        if action != "skip":
            print("    " + shlex.join(run.command(shown_odem)))


def job_environment(jobs):
    """The environment of the odem processes: with jobs > 1, OMP_NUM_THREADS=1 unless set."""
    env = dict(os.environ)
    if jobs > 1:
        cores = os.cpu_count() or 1
        if "OMP_NUM_THREADS" not in os.environ:
            env["OMP_NUM_THREADS"] = "1"
            say("--jobs %d: each run gets OMP_NUM_THREADS=1 (set OMP_NUM_THREADS to choose; "
                "keep jobs x threads <= %d cores)" % (jobs, cores))
        else:
            try:
                threads = int(os.environ["OMP_NUM_THREADS"].split(",")[0])
            except ValueError:
                threads = 1
            if jobs * threads > cores:
                say("warning: --jobs %d x OMP_NUM_THREADS=%d > %d cores" % (jobs, threads, cores))
    return env


def run_with_signals(sched, todo):
    """Runs `todo`, SIGINT / SIGTERM handled by the scheduler meanwhile."""
    old_int = signal.signal(signal.SIGINT, sched.on_signal)
    old_term = signal.signal(signal.SIGTERM, sched.on_signal)
    try:
        sched.run_all(todo)
    finally:
        signal.signal(signal.SIGINT, old_int)
        signal.signal(signal.SIGTERM, old_term)


def finish(campaign, sched):
    """The tally, campaign.csv and the figures; returns the exit status."""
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


def main(argv=None):
    a = parse_arguments(argv)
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
        print_dry_run(plan, a.odem)
        return 0

    env = job_environment(a.jobs)
    todo = []
    for run, action in plan:
        if action == "skip":
            run.result = "skipped"
            say("skip %s: done (summary.json has a crater section)" % run.name)
        else:
            todo.append((run, action))

    sched = Scheduler(campaign, odem, a.jobs, env)
    run_with_signals(sched, todo)
    return finish(campaign, sched)


if __name__ == "__main__":
    sys.exit(main())
