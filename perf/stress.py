#!/usr/bin/python3
"""Stability stress test (perf/README.md).

On a bonded projectile hitting a sand bed (default perf/cases/stress_impact.toml), each scene (an
impact speed, agglomerate.0.velocity, and a bond/bed stiffness contrast, bond.youngs_modulus over
material 0's) runs at time steps of several multiples of the largest dt odem recommends for it
(host/engine/timestep_check.h). Per run it records:
  warned   the run printed the time-step warning; strict: exit status of --strict (2 = refused)
  exit     0 finished, 3 a run guard stopped it (its message is shown, whichever guard it was)
  finite   no NaN or infinity in series.csv, timeseries.csv, the snapshots or summary.json
  KE       the largest total kinetic energy in series.csv over that at the start
and judges: stable (exit 0, finite, KE <= --energy-factor), stopped (exit 3 with finite outputs:
the guard caught it before non-finite numbers were written), or UNCAUGHT (non-finite numbers
written, or an energy blow-up that finished with exit 0). The check column compares with the
prediction (dt above the recommended maximum = unstable): ok, conservative (predicted unstable but
stable) or MISSED (predicted stable but unstable). Prints the table, writes OUT/stress.csv.
Exit status 1 when a run was UNCAUGHT or MISSED, else 0.
"""
import argparse
import csv
import json
import math
import shutil
import sys
import tomllib
from pathlib import Path

import odem_runs
from odem_runs import ROOT


def snapshots_finite(out):
    import h5py
    import numpy as np
    for path in sorted(Path(out).glob("snapshot_*.h5")):
        with h5py.File(path, "r") as f:
            p = f["particles"]
            for name in ("position", "velocity", "angular_velocity", "force", "torque"):
                if not np.isfinite(p[name][...]).all():
                    return False
    return True


def summary_finite(out):
    """summary.json writes a non-finite number as null; only the crater metrics may be null."""
    path = Path(out) / "summary.json"

    def finite(x):
        if isinstance(x, dict):
            return all(finite(v) for k, v in x.items() if k != "crater")
        if isinstance(x, list):
            return all(finite(v) for v in x)
        return x is not None and (not isinstance(x, float) or math.isfinite(x))
    return not path.exists() or finite(json.loads(path.read_text()))


def energy_ratio(out):
    rows = odem_runs.read_csv(Path(out) / "series.csv")
    if not rows:
        return math.nan
    total = [float(r["kinetic_translational"]) + float(r["kinetic_rotational"]) for r in rows]
    return max(total) / total[0] if total[0] > 0 else math.nan


def judge(exit_code, finite, ke, energy_factor):
    if not finite:
        return "UNCAUGHT"
    if exit_code == 3:
        return "stopped"
    if exit_code != 0:
        return f"error {exit_code}"
    return "stable" if ke <= energy_factor else "UNCAUGHT"


def prediction(factor, verdict):
    unstable = verdict != "stable"
    if factor > 1.0:
        return "ok" if unstable else "conservative"
    return "MISSED" if unstable else "ok"


def floats(text):
    return [float(x) for x in text.split(",")]


def argument_parser():
    p = argparse.ArgumentParser(prog="perf/stress.py", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--odem", default=odem_runs.default_odem())
    p.add_argument("--case", default=str(ROOT / "perf/cases/stress_impact.toml"))
    p.add_argument("--factors", type=floats, default=[0.5, 1, 2, 4, 8, 16, 32],
                   help="dt / recommended dt (default 0.5,1,2,4,8,16,32)")
    p.add_argument("--speeds", type=floats, default=[1.4, 5, 10], help="impact speeds (m/s)")
    p.add_argument("--contrasts", type=floats, default=[20, 200, 2000, 20000],
                   help="bond E / bed E (the first speed with every contrast, every speed with "
                        "the case's contrast); the bonds set the limit from about 20000 on")
    p.add_argument("--end-time", type=float, help="simulated s (default: the case's)")
    p.add_argument("--energy-factor", type=float, default=2.0,
                   help="largest kinetic energy over the initial one still called stable")
    p.add_argument("--out", type=Path, default=ROOT / "perf/results/stress")
    p.add_argument("--smoke", action="store_true",
                   help="tiny settings: factors 1,32, speeds 1.4,10, contrast 200, 0.3 ms")
    return p


def run_scene(args, speed, contrast, bed_e):
    """The rows of one scene: every dt factor, with the strict-mode check of each."""
    rows = []
    sets = {"agglomerate.0.velocity": odem_runs.toml_vector([0, 0, -speed]),
            "bond.youngs_modulus": repr(contrast * bed_e)}
    if args.end_time:
        sets["simulation.end_time"] = repr(args.end_time)
    scene = f"v{speed:g}_c{contrast:g}"
    runs = args.out / "runs" / scene
    dt_max, limiting = odem_runs.dt_limit(args.odem, args.case, sets, runs / "probe")
    print(f"{scene}: recommended dt <= {dt_max:.3g} s ({limiting})", flush=True)
    for factor in args.factors:
        dt = factor * dt_max
        at = {**sets, "simulation.dt": repr(dt)}
        strict = odem_runs.run(args.odem, args.case, runs / f"strict{factor:g}",
                               {**at, "simulation.steps": "1"}, strict=True)
        r = odem_runs.run(args.odem, args.case, runs / f"dt{factor:g}", at)
        finite = (odem_runs.finite_csv(r.out / "series.csv") and
                  odem_runs.finite_csv(r.out / "timeseries.csv") and
                  snapshots_finite(r.out) and summary_finite(r.out))
        ke = energy_ratio(r.out) if (r.out / "series.csv").exists() else math.nan
        verdict = judge(r.exit_code, finite, ke, args.energy_factor)
        row = {"scene": scene, "speed": speed, "contrast": contrast, "dt_factor": factor,
               "dt": dt, "dt_max": dt_max, "warned": r.warned_dt(),
               "strict_exit": strict.exit_code, "exit": r.exit_code, "finite": finite,
               "ke_ratio": ke, "verdict": verdict, "check": prediction(factor, verdict),
               "message": r.guard_message() if r.exit_code else ""}
        rows.append(row)
        print(f"  dt {factor:g} x: exit {r.exit_code} {verdict} {row['message'][:100]}", flush=True)
    return rows


def write_report(args, rows):
    """stress.csv, the table of every run and the stable range of each scene."""
    args.out.mkdir(parents=True, exist_ok=True)
    with open(args.out / "stress.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    print()
    print(f"{'scene':<14} {'dt/max':>6} {'dt (s)':>9} {'warned':>6} {'strict':>6} {'exit':>4} "
          f"{'finite':>6} {'KE/KE0':>8} {'verdict':<9} {'check':<12} message")
    for r in rows:
        print(f"{r['scene']:<14} {r['dt_factor']:6g} {r['dt']:9.3g} {str(r['warned']):>6} "
              f"{r['strict_exit']:6d} {r['exit']:4d} {str(r['finite']):>6} {r['ke_ratio']:8.3g} "
              f"{r['verdict']:<9} {r['check']:<12} {r['message'][:90]}")
    print()
    for scene in dict.fromkeys(r["scene"] for r in rows):
        mine = [r for r in rows if r["scene"] == scene]
        stable = [r["dt_factor"] for r in mine if r["verdict"] == "stable"]
        unstable = [r["dt_factor"] for r in mine if r["verdict"] != "stable"]
        note = (": unstable at every dt tried, the scene itself exceeds a guard"
                if not stable else "")
        print(f"{scene}: stable up to {f'{max(stable):g}' if stable else '-'} x the recommended "
              f"dt, unstable from {f'{min(unstable):g}' if unstable else '-'} x{note}")
    print(f"wrote {args.out}/stress.csv")


def main():
    p = argument_parser()
    args = p.parse_args()
    if args.smoke:
        args.factors, args.speeds, args.contrasts = [1, 32], [1.4, 10], [200]
        args.end_time = args.end_time or 3e-4
    case = tomllib.loads(Path(args.case).read_text())
    bed_e = case["material"][0]["youngs_modulus"]
    base_contrast = case["bond"]["youngs_modulus"] / bed_e
    scenes = [(args.speeds[0], c) for c in args.contrasts]
    scenes += [(v, base_contrast) for v in args.speeds[1:] if (v, base_contrast) not in scenes]

    shutil.rmtree(args.out / "runs", ignore_errors=True)
    rows = []
    for speed, contrast in scenes:
        rows += run_scene(args, speed, contrast, bed_e)

    write_report(args, rows)
    bad = [r for r in rows if r["verdict"] == "UNCAUGHT" or r["check"] == "MISSED"]
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
