#!/usr/bin/python3
"""Run time against error (perf/README.md).

Sweeps the time step, as fractions of the largest dt odem recommends for the case (the Rayleigh,
Hertz and bond time scales of host/engine/timestep_check.h, read from odem's --strict refusal), the
neighbour skin (simulation.skin; 0 = the engine's default; a rebuild follows when a grain has moved
half the skin) and any other --set key (--axis), on:

  chung-ooi  Chung & Ooi Tests 1 and 2 (perf/cases/chung_ooi_test*.toml): error = the largest
             relative error of the contact time, largest overlap, largest force and rebound speed
             against Hertz theory (tests/physics_helpers.h: hertz_impact).
  crater     a small crater impact (default cases/crater/demo.toml, run to a fixed end time without
             the early stop, no figures): error = the largest relative change of the crater
             diameter D_c, the crater depth, the penetration depth delta and the broken bonds
             against a reference run at a quarter of the smallest dt (engine's skin; or at
             --reference-fraction x recommended); the RMS
             distance of the final projectile-grain positions from the reference (in grain
             diameters) is reported too.
             With --ensemble N every crater setting and the reference run N times, member k
             with the projectile's centre moved sideways by up to --ensemble-offset (k = 0 not
             moved): an impact is chaotic, so a setting's error is then the mean difference
             of its members from the reference's same members (paired), relative to the
             reference's ensemble mean, given with its standard error, and "within the
             tolerance" means error + 2 standard errors below it.
             With --trend that error comes instead from least-squares lines of each metric
             against dt through every run (crater_trend).

Writes OUT/dt_sweep.csv, OUT/dt_sweep.md and OUT/dt_sweep.png (stepping wall time, or with
--cost cpu the CPU time of one-thread runs, against error,
Pareto front marked) and names, per scene, the cheapest setting within the tolerance.

Modules beside this script: dt_sweep_metrics.py (the errors), dt_sweep_report.py (the outputs),
odem_runs.py (running odem).
"""
import argparse
import concurrent.futures
import itertools
import math
import shutil
import sys
from pathlib import Path

import odem_runs
from dt_sweep_metrics import (CRATER_METRICS, FAMILY, crater_ensemble_metrics, crater_trend,
                              crater_trend_metrics, crater_values, member_offsets)
from dt_sweep_report import write_outputs
from odem_runs import ROOT

# Two spheres run on one thread: a parallel region per kernel costs more than it saves there.
THREADS = {"chung-ooi": 1, "crater": None}
SCENES = {
    # name: (family, case, dt fractions, skins)
    "test1": ("chung-ooi", ROOT / "perf/cases/chung_ooi_test1.toml",
              [2, 1, 0.5, 0.2, 0.1, 0.05, 0.02], [0.0]),
    "test2": ("chung-ooi", ROOT / "perf/cases/chung_ooi_test2.toml",
              [2, 1, 0.5, 0.2, 0.1, 0.05, 0.02], [0.0]),
    "crater": ("crater", ROOT / "cases/crater/demo.toml", [2, 1, 0.5], [0.0, 5e-5, 2e-4, 4e-4]),
}
SMOKE = {"test1": ([1, 0.1], [0.0]), "test2": ([1, 0.1], [0.0]), "crater": ([2, 1], [0.0])}


# ---- the sweep ---------------------------------------------------------------------------------

def parse_axis(text):
    key, _, values = text.partition("=")
    if not key or not values:
        raise argparse.ArgumentTypeError(f"{text}: expected KEY=V1,V2,...")
    return key, values.split(",")


def parse_set(text):
    key, _, value = text.partition("=")
    if not key or not value:
        raise argparse.ArgumentTypeError(f"{text}: expected KEY=VALUE")
    return key, value


def floats(text):
    return [float(x) for x in text.split(",")]


def fraction_sizes(text):
    """'4:60,2:40' -> {4.0: 60, 2.0: 40}."""
    try:
        return {float(f): int(n) for f, n in (item.split(":") for item in text.split(","))}
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text}: expected FRACTION:MEMBERS,...") from None


# The swept keys and the option that sets each (--set may not give them).
SWEPT_KEYS = {"simulation.dt": "--fractions", "simulation.skin": "--skins"}


def crater_run_sets(end_time):
    """The keys fixed for every crater run: the end time, no early stop, no figures or snapshots."""
    return {"simulation.end_time": repr(end_time), "simulation.stop_kinetic_energy": "0.0",
            "analysis.figures": "false", "output.snapshot_every": "0.0"}


def base_sets(args, family):
    """The case keys every run of a scene gets, the dt probe's included: the --set keys and, for a
    crater run, crater_run_sets."""
    return {**dict(args.set), **(crater_run_sets(args.end_time) if family == "crater" else {})}



class SceneSweep:
    """The runs of one scene: the dt probe, the crater reference ensemble (and its twin), and one
    row per setting."""

    def __init__(self, name, args):
        family, case, fractions, skins = SCENES[name]
        if name == "crater":
            case = Path(args.crater_case)
        if args.smoke:
            fractions, skins = SMOKE[name]
        self.name, self.args, self.family, self.case = name, args, family, case
        self.fractions = args.fractions or fractions
        self.skins = args.skins if args.skins is not None else skins
        self.base = base_sets(args, family)
        self.sizes = {f: args.members.get(f, args.ensemble) for f in self.fractions}
        self.sizes["reference"] = args.reference_members or args.ensemble
        self.ensemble = family == "crater" and max(self.sizes.values()) > 1
        self.members = (member_offsets(case, max(self.sizes.values()), args.ensemble_offset)
                        if self.ensemble else [{}])
        self.scratch = args.out / "runs" / name
        if not args.reuse:
            shutil.rmtree(self.scratch, ignore_errors=True)
        self.dt_max, self.limiting = odem_runs.dt_limit(args.odem, case, self.base, self.scratch / "probe")
        print(f"{name}: {case.relative_to(ROOT) if case.is_relative_to(ROOT) else case}: "
              f"recommended dt <= {self.dt_max:.3g} s ({self.limiting})", flush=True)
        self.reference = None
        self.references = None
        self.dt_ref = None

    def run_one(self, tag, sets):
        args = self.args
        threads = 1 if args.cost == "cpu" else THREADS[self.family]
        r = odem_runs.run(args.odem, self.case, self.scratch / tag, {**self.base, **sets}, threads=threads,
                          reuse=args.reuse)
        if r.exit_code != 0:
            print(f"  {tag}: exit {r.exit_code}: {r.guard_message()}", flush=True)
        return r

    def run_members(self, tag, sets, size):
        """The runs of one setting, one per ensemble member (the first `size`), --jobs at a
        time; a failed run, if any, comes last."""
        def member(k):
            return self.run_one(tag + (f"_m{k}" if self.ensemble else ""), {**sets, **self.members[k]})
        with concurrent.futures.ThreadPoolExecutor(self.args.jobs) as pool:
            runs = list(pool.map(member, range(size if self.ensemble else 1)))
        return sorted(runs, key=lambda r: r.exit_code != 0)

    def run_reference(self):
        """crater: the reference runs at dt_ref."""
        name, args = self.name, self.args
        self.dt_ref = reference_dt(self.fractions, self.dt_max, args.reference_fraction)
        self.references = self.run_members("reference", {"simulation.dt": repr(self.dt_ref)},
                                           self.sizes["reference"])
        if self.references[-1].exit_code != 0:
            raise SystemExit(f"dt_sweep: the reference run of {name} failed")
        self.reference = self.references[0]
        cost = sum(r.summary[args.cost_key] for r in self.references) / len(self.references)
        print(f"  reference dt {self.dt_ref:.3g} s: {cost:.1f} s a run, {len(self.references)} run(s)",
              flush=True)

    def twin_row(self):
        """--twin: the reference again with dt changed by 1e-4: a granular impact is chaotic, so
        this twin's "error" is the spread no dt can bring the metrics below."""
        name, args, dt_ref = self.name, self.args, self.dt_ref
        twin = self.run_one("twin", {"simulation.dt": repr(dt_ref * (1 + 1e-4))})
        if twin.exit_code != 0:
            raise SystemExit(f"dt_sweep: the twin of the reference run of {name} failed")
        row = {"scene": name, "dt": dt_ref * (1 + 1e-4), "dt_fraction": math.nan, "skin": 0.0,
               "exit_code": 0, "elapsed_seconds": twin.elapsed, "note": "twin of the reference",
               "steps": twin.summary["steps"], "wall_seconds": twin.summary[args.cost_key],
               "rebuilds": twin.summary["counts"]["neighbour_rebuilds"]}
        row.update(FAMILY[self.family](self.case, twin, self.reference))
        print(f"  twin dt {row['dt']:.6g} s: error {row['error']:.3g} (the chaotic spread)", flush=True)
        return row

    def run_setting(self, fraction, skin, others):
        """The runs of one setting and its row."""
        name, args = self.name, self.args
        dt = fraction * self.dt_max
        sets = {"simulation.dt": repr(dt), "simulation.skin": repr(skin), **dict(others)}
        tag = f"dt{fraction:g}_skin{skin:g}" + "".join(f"_{k}={v}" for k, v in others)
        runs = self.run_members(tag, sets, self.sizes[fraction])
        r = runs[-1]
        row = {"scene": name, "dt": dt, "dt_fraction": fraction, "skin": skin,
               **dict(others), "exit_code": r.exit_code,
               "elapsed_seconds": sum(x.elapsed for x in runs) / len(runs)}
        if r.exit_code == 0:
            s = r.summary
            row.update({"steps": s["steps"],
                        "wall_seconds": sum(x.summary[args.cost_key] for x in runs) / len(runs),
                        "rebuilds": s["counts"]["neighbour_rebuilds"]})
            if self.ensemble:
                row.update(crater_ensemble_metrics(runs, self.references, args.series_times))
            else:
                row.update(FAMILY[self.family](self.case, r, self.reference))
        else:
            row.update({"error": math.inf, "note": r.guard_message()[:80]})
        print(f"  {tag}: error {row['error']:.3g}, stepping {row.get('wall_seconds', math.nan):.3g} s",
              flush=True)
        return row, runs


def sweep_scene(name, args, rows, spread, trends):
    sweep = SceneSweep(name, args)
    if sweep.family == "crater":
        sweep.run_reference()
        if args.twin:
            spread[name] = sweep.twin_row()
    extra = [[(k, v) for v in values] for k, values in args.axis]
    settings = []
    for fraction, skin, *others in itertools.product(sweep.fractions, sweep.skins, *extra):
        row, runs = sweep.run_setting(fraction, skin, others)
        rows.append(row)
        settings.append((row, runs))
    if args.trend and sweep.family == "crater":
        fitted = [(row, runs) for row, runs in settings
                  if args.trend_max is None or row["dt_fraction"] <= args.trend_max]
        fit_trend(name, fitted, sweep.references, sweep.dt_ref, trends)
    return sweep.dt_max, sweep.limiting


def reference_dt(fractions, dt_max, reference_fraction):
    """The reference run's dt: a quarter of the smallest swept dt, or reference_fraction x the
    recommended dt_max, which must lie below every swept dt."""
    if reference_fraction is None:
        return min(fractions) * dt_max / 4
    if reference_fraction >= min(fractions):
        raise SystemExit(f"dt_sweep: --reference-fraction {reference_fraction:g} must lie below every "
                         f"swept dt fraction (the smallest is {min(fractions):g})")
    return reference_fraction * dt_max


def fit_trend(name, settings, references, dt_ref, trends):
    """--trend: replaces each setting's error by that of the lines fitted through all runs."""
    done = [(row, runs) for row, runs in settings if row["exit_code"] == 0]
    points = {k: [] for k in CRATER_METRICS}
    for dt, runs in [(dt_ref, references)] + [(row["dt"], runs) for row, runs in done]:
        for r in runs:
            values = crater_values(r)  # once per run: it reads the run's projectile_grains.csv
            for k in CRATER_METRICS:
                points[k].append((dt, float(values[k])))
    fits = {k: crater_trend(v, dt_ref) for k, v in points.items()}
    trends[name] = {"dt_ref": dt_ref, "runs": len(references) + sum(len(r) for _, r in done), "fits": fits,
                    "fractions": [row["dt_fraction"] for row, _ in done]}
    for row, _ in done:
        row.update(crater_trend_metrics(row["dt"], fits, dt_ref))
        print(f"  trend dt {row['dt']:.3g} s: error {row['error']:.3g}, bound {row['error_bound']:.3g}",
              flush=True)



def argument_parser():
    p = argparse.ArgumentParser(prog="perf/dt_sweep.py", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--odem", default=odem_runs.default_odem())
    p.add_argument("--scenes", default="test1,test2,crater",
                   help="comma-separated: test1, test2 (chung-ooi), crater")
    p.add_argument("--out", type=Path, default=ROOT / "perf/results/dt_sweep")
    p.add_argument("--fractions", type=floats, help="dt / recommended dt, e.g. 2,1,0.5 (all scenes)")
    p.add_argument("--skins", type=floats, help="simulation.skin values (m), 0 = engine default")
    p.add_argument("--axis", type=parse_axis, action="append", default=[],
                   help="another swept --set key: KEY=V1,V2,... (repeatable)")
    p.add_argument("--set", type=parse_set, action="append", default=[], metavar="KEY=VALUE",
                   help="a case key set for every run of every scene (repeatable), e.g. a weaker "
                        "bond: --set bond.tensile_strength=1.4e7")
    p.add_argument("--crater-case", default=str(ROOT / "cases/crater/demo.toml"))
    p.add_argument("--end-time", type=float, default=0.05, help="crater: simulated s (default 0.05)")
    p.add_argument("--tolerance", type=float, default=0.01, help="error bound (default 0.01)")
    p.add_argument("--cost", choices=("wall", "cpu"), default="wall",
                   help="run time measure: stepping wall time (default; the machine must be idle) "
                        "or, with every run on one thread, its CPU time (robust when other jobs "
                        "share the cores)")
    p.add_argument("--twin", action="store_true",
                   help="crater: also run the reference at dt x (1 + 1e-4): the chaotic spread of the "
                        "metrics, which no dt can go below (as much time as the reference)")
    p.add_argument("--ensemble", type=int, default=1, metavar="N",
                   help="crater: run the reference and every setting N times, the projectile moved "
                        "sideways (--ensemble-offset), and compare ensemble means (default 1)")
    p.add_argument("--ensemble-offset", type=float, default=5e-4, metavar="M",
                   help="crater: the largest sideways move of the projectile's centre in an "
                        "ensemble (m; default 5e-4, half a grain diameter)")
    p.add_argument("--members", type=fraction_sizes, default={}, metavar="F:N,...",
                   help="crater: ensemble size per dt fraction, e.g. 4:60,2:40,1:20 (others --ensemble)")
    p.add_argument("--reference-members", type=int, default=0, metavar="N",
                   help="crater: ensemble size of the reference (default --ensemble)")
    p.add_argument("--reference-fraction", type=float, metavar="F",
                   help="crater: the reference run's dt / recommended dt (default a quarter of the "
                        "smallest --fractions value), to add settings between it and the others")
    p.add_argument("--series-times", type=floats, default=[], metavar="T,...",
                   help="crater ensembles: also compare the broken bonds reached by each of these "
                        "times (s, from series.csv), paired, to see when the runs part")
    p.add_argument("--trend", action="store_true",
                   help="crater ensembles: a setting's error from least-squares lines of every metric "
                        "against dt through all runs (reference included) instead of from its own "
                        "ensemble mean: one skin, no --axis")
    p.add_argument("--trend-max", type=float, metavar="F",
                   help="--trend: fit the lines through the settings up to F x recommended only "
                        "(and the reference)")
    p.add_argument("--reuse", action="store_true",
                   help="keep the runs in OUT/runs and reuse every finished one run with the same "
                        "command (to resume a sweep or fit it again) instead of starting afresh")
    p.add_argument("--jobs", type=int, default=1, metavar="J",
                   help="ensemble members run J at a time (with --cost cpu, one thread each)")
    p.add_argument("--smoke", action="store_true",
                   help="tiny settings: two dt per scene, one skin, crater to 0.4 ms")
    return p


def check_arguments(p, args):
    """Refuses inconsistent options (p.error); returns the scenes."""
    if args.ensemble < 1:
        p.error("--ensemble must be at least 1")
    if args.ensemble_offset < 0:
        p.error("--ensemble-offset must be >= 0")
    if args.reference_members < 0 or any(n < 1 for n in args.members.values()):
        p.error("--members and --reference-members must be at least 1")
    if args.reference_fraction is not None and not args.reference_fraction > 0:
        p.error("--reference-fraction must be > 0")
    if args.jobs < 1:
        p.error("--jobs must be at least 1")
    if any(not t > 0 for t in args.series_times):
        p.error("--series-times must be > 0")
    if args.jobs > 1 and args.cost != "cpu":
        p.error("--jobs > 1 shares the cores between runs: time them with --cost cpu")
    if args.trend and ((args.skins and len(args.skins) > 1) or args.axis):
        p.error("--trend fits the metrics against dt alone: give one --skins value and no --axis")
    if args.trend and args.skins is None:
        args.skins = [0.0]
    scenes = args.scenes.split(",")
    for s in scenes:
        if s not in SCENES:
            p.error(f"unknown scene '{s}' (test1, test2, crater)")
    owned = {**SWEPT_KEYS, **{k: "--axis" for k, _ in args.axis}}
    if "crater" in scenes:
        owned.update({k: "fixed for every crater run" for k in crater_run_sets(args.end_time)})
        owned["simulation.end_time"] = "--end-time"
    for key, _ in args.set:
        if key in owned:
            p.error(f"--set {key}: the sweep sets this key itself ({owned[key]})")
    return scenes


def main():
    p = argument_parser()
    args = p.parse_args()
    args.cost_key = "cpu_seconds" if args.cost == "cpu" else "wall_seconds"
    scenes = check_arguments(p, args)
    if args.smoke and args.end_time == p.get_default("end_time"):
        args.end_time = 4e-4
    args.out.mkdir(parents=True, exist_ok=True)
    rows, limits, spread, trends = [], {}, {}, {}
    for name in scenes:
        limits[name] = sweep_scene(name, args, rows, spread, trends)
    write_outputs(rows, limits, spread, trends, args)
    print(f"wrote {args.out}/dt_sweep.csv, dt_sweep.md, dt_sweep.png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
