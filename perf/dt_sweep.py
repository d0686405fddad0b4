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
"""
import argparse
import concurrent.futures
import csv
import itertools
import math
import shutil
import sys
import tomllib
from pathlib import Path

import odem_runs
from odem_runs import ROOT

HERTZ_INTEGRAL = 0.4 * math.gamma(0.4) * math.gamma(0.5) / math.gamma(0.9)  # t_c = 2 I d_max / v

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


# ---- Chung & Ooi: Hertz theory and the impact recorded in timeseries.csv ------------------------

def effective_modulus(a, b):
    return 1.0 / ((1 - a["poisson_ratio"] ** 2) / a["youngs_modulus"] +
                  (1 - b["poisson_ratio"] ** 2) / b["youngs_modulus"])


def dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def vector(row, prefix):
    return [float(row[prefix + k]) for k in "xyz"]


class HertzScene:
    """Two spheres (particles block 0, two positions) or one sphere and wall 0 (a plane)."""

    def __init__(self, case):
        c = tomllib.loads(Path(case).read_text())
        materials = {m["name"]: m for m in c["material"]}
        block = c["particles"][0]
        self.radius = block["radius"]
        mat = materials[block["material"]]
        mass = 4.0 / 3.0 * math.pi * self.radius ** 3 * mat["density"]
        self.plane = c["wall"][0] if c.get("wall") else None
        if self.plane:
            e_star = effective_modulus(mat, materials[self.plane["material"]])
            r_eff, m_eff = self.radius, mass
        else:
            e_star = effective_modulus(mat, mat)
            r_eff, m_eff = self.radius / 2, mass / 2
        start = [{"x": x, "y": y, "z": z, "vx": u, "vy": v, "vz": w}
                 for (x, y, z), (u, v, w) in zip(block["position"], block["velocity"])]
        self.speed = self.approach_speed(start)
        self.max_overlap = (15 * m_eff * self.speed ** 2 / (16 * e_star * math.sqrt(r_eff))) ** 0.4
        self.max_force = 4.0 / 3.0 * e_star * math.sqrt(r_eff) * self.max_overlap ** 1.5
        self.contact_time = 2 * HERTZ_INTEGRAL * self.max_overlap / self.speed

    def overlap(self, rows):
        """rows: the timeseries rows of one step (particles 0 and 1, or 0)."""
        x0 = vector(rows[0], "")
        if self.plane:
            return self.radius - dot([a - p for a, p in zip(x0, self.plane["point"])],
                                     self.plane["normal"])
        return 2 * self.radius - math.dist(x0, vector(rows[1], ""))

    def approach_speed(self, rows):
        """Normal speed of approach (> 0 closing, < 0 separating)."""
        v0 = vector(rows[0], "v")
        if self.plane:
            return -dot(v0, self.plane["normal"])
        x0, x1 = vector(rows[0], ""), vector(rows[1], "")
        n = [(b - a) / math.dist(x0, x1) for a, b in zip(x0, x1)]
        return dot([a - b for a, b in zip(v0, vector(rows[1], "v"))], n)

    def errors(self, run_dir):
        """Relative errors of t_c, d_max, F_max and the rebound speed (e = 1); None if the bodies
        did not separate. Contact start and end interpolated linearly as in the physics test."""
        steps = {}
        for row in odem_runs.read_csv(run_dir / "timeseries.csv"):
            steps.setdefault(int(row["step"]), []).append(row)
        rows = [steps[k] for k in sorted(steps)]
        prev, t_start, d_max, f_max = self.overlap(rows[0]), None, 0.0, 0.0
        for a, b in zip(rows, rows[1:]):
            o, t = self.overlap(b), float(b[0]["t"])
            dt = t - float(a[0]["t"])
            if o > 0:
                if prev <= 0:
                    t_start = t - dt * o / (o - prev)
                d_max = max(d_max, o)
                f_max = max(f_max, math.sqrt(dot(vector(b[0], "f"), vector(b[0], "f"))))
            elif prev > 0 and t_start is not None:
                contact_time = t - dt * (-o) / (prev - o) - t_start
                rebound = -self.approach_speed(b)
                return {"t_c_error": abs(contact_time / self.contact_time - 1),
                        "d_max_error": abs(d_max / self.max_overlap - 1),
                        "F_max_error": abs(f_max / self.max_force - 1),
                        "rebound_error": abs(rebound / self.speed - 1)}
            prev = o
        return None


def chung_ooi_metrics(case, run, reference):
    errors = HertzScene(case).errors(run.out)
    if errors is None:
        return {"error": math.inf, "note": "no separation"}
    return {"error": max(errors.values()), **errors}


# ---- crater: metrics against the reference run ---------------------------------------------------

def crater_values(run):
    crater = run.summary.get("crater", {})
    number = lambda x: math.nan if x is None else float(x)
    grains = {int(r["id"]): r for r in odem_runs.read_csv(run.out / "crater" / "projectile_grains.csv")}
    return {"D_c": number(crater.get("diameter")), "depth": number(crater.get("depth")),
            "delta": number(crater.get("penetration_depth")),
            "broken_bonds": run.summary["counts"]["broken_bonds"], "grains": grains}


def relative(a, b):
    """|a - b| / |b|; NaN where the reference b has no value, inf where only a lacks one."""
    if math.isnan(b):
        return math.nan
    if math.isnan(a):
        return math.inf
    return abs(a - b) / abs(b) if b else (0.0 if a == b else math.inf)


CRATER_METRICS = ("D_c", "depth", "delta", "broken_bonds")


# The R2 low-discrepancy sequence (Roberts 2018): u_k = frac(k / g + 1/2), v_k = frac(k / g^2 + 1/2),
# g the plastic number (g^3 = g + 1). Every prefix of it covers the unit square evenly.
PLASTIC = 1.324717957244746


def member_offsets(case, members, radius):
    """--set values of ensemble member k (< members): the projectile's centre moved to a point
    spread evenly over the disc of radius `radius` (member 0 where the case puts it). Member k's
    move does not depend on `members`, and the first n members of any ensemble sample the disc
    evenly, so settings run with different ensemble sizes sample the same impacts."""
    with open(case, "rb") as f:
        agglomerates = tomllib.load(f).get("agglomerate", [])
    if not agglomerates or "center" not in agglomerates[0]:
        raise SystemExit(f"dt_sweep: --ensemble moves the projectile, but {case} has no "
                         "[[agglomerate]] with a center")
    centre = agglomerates[0]["center"]
    sets = [{}]
    for k in range(1, members):
        u, v = (k / PLASTIC + 0.5) % 1.0, (k / PLASTIC ** 2 + 0.5) % 1.0
        r, a = radius * math.sqrt(u), 2 * math.pi * v  # sqrt: uniform over the disc's area
        moved = [centre[0] + r * math.cos(a), centre[1] + r * math.sin(a), centre[2]]
        sets.append({"agglomerate.0.center": "[" + ", ".join(repr(x) for x in moved) + "]"})
    return sets


def mean_and_error(values):
    """Mean and its standard error (NaN with fewer than two finite values)."""
    v = [x for x in values if math.isfinite(x)]
    if not v:
        return math.nan, math.nan
    m = sum(v) / len(v)
    if len(v) < 2:
        return m, math.nan
    return m, math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1) / len(v))


def broken_bonds_by(run, times):
    """The broken bonds a run had reached by each of `times` (s): the count of series.csv's last
    row at or before it (a row every output.track_every steps, so up to that many steps late)."""
    rows = [(float(r["t"]), int(r["broken_bonds"])) for r in odem_runs.read_csv(run.out / "series.csv")]
    return [max((b for t, b in rows if t <= time), default=0) for time in times]


def paired_error(values, ref_values, ref):
    """|mean of x_k - r_k| / |ref| and its standard error (crater_ensemble_metrics)."""
    difference, se = mean_and_error([x - r for x, r in zip(values, ref_values)])
    return abs(difference) / abs(ref), se / abs(ref)


def crater_ensemble_metrics(members, references, times=()):
    """Ensemble means of the crater metrics (metric, metric_se) and each one's error against the
    reference ensemble's mean (metric_error, metric_error_se); error = the largest error,
    error_bound = the largest error + 2 standard errors.

    Member k of both lists is the same impact (the same sideways move), so the error is paired:
    the mean of the differences x_k - r_k over the `paired` members both ran, relative to the
    reference mean, with the standard error of those differences, sd(d) / sqrt(n). The scatter
    that two runs of one impact share cancels in d (common random numbers); where they share
    none, as after the impact's chaos has grown, that error is the two-sample one.

    For each of `times` (s, --series-times) the broken bonds reached by then are compared the same
    way (broken_bonds_t<time>, _error, _error_se): how the error grows during the run. They do
    not enter error and error_bound, which are about the end of the run."""
    m = {"members": len(members), "paired": min(len(members), len(references))}
    values = [crater_values(r) for r in members]
    ref_values = [crater_values(r) for r in references]
    errors, bounds = [], []
    for k in CRATER_METRICS:
        xs, rs = [float(v[k]) for v in values], [float(r[k]) for r in ref_values]
        m[k], m[k + "_se"] = mean_and_error(xs)
        ref = mean_and_error(rs)[0]
        if math.isnan(ref) or ref == 0:
            continue  # a metric the reference lacks (no crater yet) is left out
        m[k + "_error"], m[k + "_error_se"] = paired_error(xs, rs, ref)
        errors.append(m[k + "_error"])
        bounds.append(m[k + "_error"] + 2 * m[k + "_error_se"])
    m["error"] = max(errors) if errors else math.nan
    m["error_bound"] = max(bounds) if bounds else math.nan
    if times:
        counts = list(zip(*[broken_bonds_by(r, times) for r in members]))
        ref_counts = list(zip(*[broken_bonds_by(r, times) for r in references]))
        for time, x, r in zip(times, counts, ref_counts):
            k = f"broken_bonds_t{time:g}"
            m[k] = mean_and_error(x)[0]
            ref = mean_and_error(r)[0]
            if ref:
                m[k + "_error"], m[k + "_error_se"] = paired_error(x, r, ref)
    return m


def chi2_p_value(chi2, dof):
    """P(X >= chi2) for X chi-squared with dof degrees of freedom: the regularised upper
    incomplete gamma function Q(dof / 2, chi2 / 2) = 1 - P, P by its power series (Abramowitz &
    Stegun 6.5.29), so to an absolute accuracy of ~1e-14: enough for a test at 5 %. NaN for
    dof < 1 or chi2 NaN."""
    if dof < 1 or math.isnan(chi2):
        return math.nan
    a, x = dof / 2, chi2 / 2
    if x <= 0:
        return 1.0
    if x > 600:
        return 0.0  # the series would overflow; p is far below its accuracy here
    term = total = 1.0 / a
    n = 0
    while term > 1e-16 * total:
        n += 1
        term *= x / (a + n)
        total += term
    return max(0.0, 1.0 - math.exp(a * math.log(x) - x - math.lgamma(a)) * total)


def crater_trend(points, dt_ref):
    """Least-squares line value = a + b dt through the (dt, value) of every run of every setting
    and of the reference. An impact is chaotic, so one setting's ensemble mean scatters far more
    than dt moves it; the line pools all runs to find the dt dependence. Returns a, b, the
    standard error of b (from the residual scatter) and chi2, dof, p: the lack of fit of the
    setting means, and the chance of a chi2 that large if a line describes them.

    Lack of fit (Draper & Smith, Applied Regression Analysis, 3rd ed. 1998, sec. 2.1): chi2 =
    sum over settings of n_i (mean_i - line)^2 / s_pe^2, s_pe^2 the pure-error variance pooled
    within the settings, with (settings - 2) degrees of freedom (the F test's statistic times
    its numerator dof, chi2-distributed when the runs are many). The variance is pooled, as it
    is for the standard error of b: a setting's own standard error is unreliable for a
    heavy-tailed count such as the broken bonds (most impacts break 3 or 5, a few 6-15)."""
    points = [(t, v) for t, v in points if math.isfinite(v)]
    n = len(points)
    if n < 3 or len({t for t, _ in points}) < 2:
        return None
    tm = sum(t for t, _ in points) / n
    vm = sum(v for _, v in points) / n
    sxx = sum((t - tm) ** 2 for t, _ in points)
    b = sum((t - tm) * (v - vm) for t, v in points) / sxx
    a = vm - b * tm
    s2 = sum((v - a - b * t) ** 2 for t, v in points) / (n - 2)
    settings = {}
    for t, v in points:
        settings.setdefault(t, []).append(v)
    means = {t: sum(vs) / len(vs) for t, vs in settings.items()}
    lack = sum(len(vs) * (means[t] - a - b * t) ** 2 for t, vs in settings.items())
    pure = sum((v - means[t]) ** 2 for t, vs in settings.items() for v in vs)
    dof_pure, dof = n - len(settings), len(settings) - 2
    if dof_pure == 0:
        chi2 = math.nan  # one run per setting: no scatter to measure the lack of fit against
    elif pure == 0:
        chi2 = 0.0 if lack == 0 else math.inf
    else:
        chi2 = lack / (pure / dof_pure)
    return {"a": a, "b": b, "b_se": math.sqrt(s2 / sxx), "value_at_reference": a + b * dt_ref,
            "chi2": chi2, "dof": dof, "p": chi2_p_value(chi2, dof)}


def trend_bound(row, k):
    """A setting's bound on metric k by the fitted line: its error plus two standard errors."""
    return row[k + "_trend_error"] + 2 * row[k + "_trend_error_se"]


def crater_trend_metrics(dt, fits, dt_ref):
    """The error of a setting at dt from the fitted lines: |b (dt - dt_ref)| / |line at dt_ref|,
    its standard error |dt - dt_ref| b_se / |line at dt_ref|; error and error_bound over them."""
    m, errors, bounds = {}, [], []
    for k, fit in fits.items():
        if fit is None or fit["value_at_reference"] == 0:
            continue
        scale = abs(fit["value_at_reference"])
        m[k + "_trend_error"] = abs(fit["b"] * (dt - dt_ref)) / scale
        m[k + "_trend_error_se"] = abs(dt - dt_ref) * fit["b_se"] / scale
        errors.append(m[k + "_trend_error"])
        bounds.append(trend_bound(m, k))
    m["error"] = max(errors) if errors else math.nan
    m["error_bound"] = max(bounds) if bounds else math.nan
    return m


def crater_metrics(case, run, reference):
    v, ref = crater_values(run), crater_values(reference)
    m = {"D_c": v["D_c"], "depth": v["depth"], "delta": v["delta"], "broken_bonds": v["broken_bonds"],
         "D_c_error": relative(v["D_c"], ref["D_c"]),
         "depth_error": relative(v["depth"], ref["depth"]),
         "delta_error": relative(v["delta"], ref["delta"]),
         "broken_error": abs(v["broken_bonds"] - ref["broken_bonds"]) / max(ref["broken_bonds"], 1)}
    shared = sorted(set(v["grains"]) & set(ref["grains"]))
    if shared:
        square = [math.dist([float(v["grains"][i][k]) for k in "xyz"],
                            [float(ref["grains"][i][k]) for k in "xyz"]) ** 2 for i in shared]
        diameter = 2 * float(ref["grains"][shared[0]]["radius"])
        m["position_rms_diameters"] = math.sqrt(sum(square) / len(square)) / diameter
    # A metric the reference does not have (no crater yet: D_c is null) is left out.
    errors = [e for e in (m["D_c_error"], m["depth_error"], m["delta_error"], m["broken_error"])
              if not math.isnan(e)]
    m["error"] = max(errors) if errors else math.nan
    return m


FAMILY = {"chung-ooi": chung_ooi_metrics, "crater": crater_metrics}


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


def sweep_scene(name, args, rows, spread, trends):
    family, case, fractions, skins = SCENES[name]
    if name == "crater":
        case = Path(args.crater_case)
    if args.smoke:
        fractions, skins = SMOKE[name]
    fractions = args.fractions or fractions
    skins = args.skins if args.skins is not None else skins
    base = base_sets(args, family)
    sizes = {f: args.members.get(f, args.ensemble) for f in fractions}
    sizes["reference"] = args.reference_members or args.ensemble
    ensemble = family == "crater" and max(sizes.values()) > 1
    members = member_offsets(case, max(sizes.values()), args.ensemble_offset) if ensemble else [{}]
    scratch = args.out / "runs" / name
    if not args.reuse:
        shutil.rmtree(scratch, ignore_errors=True)
    dt_max, limiting = odem_runs.dt_limit(args.odem, case, base, scratch / "probe")
    print(f"{name}: {case.relative_to(ROOT) if case.is_relative_to(ROOT) else case}: "
          f"recommended dt <= {dt_max:.3g} s ({limiting})", flush=True)

    def run_one(tag, sets):
        threads = 1 if args.cost == "cpu" else THREADS[family]
        r = odem_runs.run(args.odem, case, scratch / tag, {**base, **sets}, threads=threads,
                          reuse=args.reuse)
        if r.exit_code != 0:
            print(f"  {tag}: exit {r.exit_code}: {r.guard_message()}", flush=True)
        return r

    reference = None

    def run_members(tag, sets, size):
        """The runs of one setting, one per ensemble member (the first `size`), --jobs at a
        time; a failed run, if any, comes last."""
        def member(k):
            return run_one(tag + (f"_m{k}" if ensemble else ""), {**sets, **members[k]})
        with concurrent.futures.ThreadPoolExecutor(args.jobs) as pool:
            runs = list(pool.map(member, range(size if ensemble else 1)))
        return sorted(runs, key=lambda r: r.exit_code != 0)

    if family == "crater":
        dt_ref = reference_dt(fractions, dt_max, args.reference_fraction)
        references = run_members("reference", {"simulation.dt": repr(dt_ref)}, sizes["reference"])
        if references[-1].exit_code != 0:
            raise SystemExit(f"dt_sweep: the reference run of {name} failed")
        reference = references[0]
        cost = sum(r.summary[args.cost_key] for r in references) / len(references)
        print(f"  reference dt {dt_ref:.3g} s: {cost:.1f} s a run, {len(references)} run(s)", flush=True)
        if args.twin:
            # The reference again with dt changed by 1e-4: a granular impact is chaotic, so this
            # twin's "error" is the spread no dt can bring the metrics below.
            twin = run_one("twin", {"simulation.dt": repr(dt_ref * (1 + 1e-4))})
            if twin.exit_code != 0:
                raise SystemExit(f"dt_sweep: the twin of the reference run of {name} failed")
            row = {"scene": name, "dt": dt_ref * (1 + 1e-4), "dt_fraction": math.nan, "skin": 0.0,
                   "exit_code": 0, "elapsed_seconds": twin.elapsed, "note": "twin of the reference",
                   "steps": twin.summary["steps"], "wall_seconds": twin.summary[args.cost_key],
                   "rebuilds": twin.summary["counts"]["neighbour_rebuilds"]}
            row.update(FAMILY[family](case, twin, reference))
            print(f"  twin dt {row['dt']:.6g} s: error {row['error']:.3g} (the chaotic spread)", flush=True)
            spread[name] = row
    extra = [[(k, v) for v in values] for k, values in args.axis]
    settings = []
    for fraction, skin, *others in itertools.product(fractions, skins, *extra):
        dt = fraction * dt_max
        sets = {"simulation.dt": repr(dt), "simulation.skin": repr(skin), **dict(others)}
        tag = f"dt{fraction:g}_skin{skin:g}" + "".join(f"_{k}={v}" for k, v in others)
        runs = run_members(tag, sets, sizes[fraction])
        r = runs[-1]
        row = {"scene": name, "dt": dt, "dt_fraction": fraction, "skin": skin,
               **dict(others), "exit_code": r.exit_code,
               "elapsed_seconds": sum(x.elapsed for x in runs) / len(runs)}
        if r.exit_code == 0:
            s = r.summary
            row.update({"steps": s["steps"],
                        "wall_seconds": sum(x.summary[args.cost_key] for x in runs) / len(runs),
                        "rebuilds": s["counts"]["neighbour_rebuilds"]})
            if ensemble:
                row.update(crater_ensemble_metrics(runs, references, args.series_times))
            else:
                row.update(FAMILY[family](case, r, reference))
        else:
            row.update({"error": math.inf, "note": r.guard_message()[:80]})
        print(f"  {tag}: error {row['error']:.3g}, stepping {row.get('wall_seconds', math.nan):.3g} s",
              flush=True)
        rows.append(row)
        settings.append((row, runs))
    if args.trend and family == "crater":
        fitted = [(row, runs) for row, runs in settings
                  if args.trend_max is None or row["dt_fraction"] <= args.trend_max]
        fit_trend(name, fitted, references, dt_ref, trends)
    return dt_max, limiting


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


def pareto(rows):
    """The rows no other row beats in both wall time and error."""
    ok = sorted((r for r in rows if math.isfinite(r["error"]) and "wall_seconds" in r),
                key=lambda r: (r["wall_seconds"], r["error"]))
    front, best = [], math.inf
    for r in ok:
        if r["error"] < best:
            front.append(r)
            best = r["error"]
    return front


def cheapest(rows, tolerance, bound=lambda r: r.get("error_bound", r["error"])):
    """The cheapest row within the tolerance by `bound`; by default an ensemble row must be within
    it by its error plus two standard errors."""
    within = [r for r in rows if "wall_seconds" in r and bound(r) <= tolerance]
    return min(within, key=lambda r: r["wall_seconds"]) if within else None


def setting(r, axes):
    return (f"dt = {r['dt']:.3g} s ({r['dt_fraction']:g} x recommended), skin {r['skin']:g} m" +
            "".join(f", {k} = {r[k]}" for k, _ in axes))


def write_outputs(rows, limits, spread, trends, args):
    fields = []
    for r in rows + list(spread.values()):
        fields += [k for k in r if k not in fields]
    with open(args.out / "dt_sweep.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields)
        w.writeheader()
        w.writerows(rows + list(spread.values()))

    lines = ["# dt sweep", "", f"odem: `{args.odem}`; tolerance {args.tolerance:g}; "
             f"wall = stepping seconds (summary.json {args.cost_key}).", ""]
    for name, (dt_max, limiting) in limits.items():
        scene_rows = [r for r in rows if r["scene"] == name]
        metrics = [k for k in fields if k.endswith(("_error", "_se")) or
                   k in ("D_c", "depth", "delta", "broken_bonds", "position_rms_diameters", "members",
                         "paired", "error_bound")]
        metrics = [k for k in metrics if any(k in r for r in scene_rows)]
        front = pareto(scene_rows)
        lines += [f"## {name}", "", f"Recommended dt <= {dt_max:.3g} s ({limiting}).", "",
                  "| dt (s) | dt/dt_max | skin (m) | " + "".join(f"{k} | " for k, _ in args.axis) +
                  "steps | wall (s) | error | " + " | ".join(metrics) + " | Pareto |",
                  "|" + "---|" * (7 + len(args.axis) + len(metrics))]
        for r in scene_rows:
            cells = [f"{r['dt']:.3g}", f"{r['dt_fraction']:g}", f"{r['skin']:g}"]
            cells += [str(r[k]) for k, _ in args.axis]
            cells += [str(r.get("steps", "")), f"{r.get('wall_seconds', math.nan):.3g}",
                      f"{r['error']:.3g}" + (f" ({r['note']})" if r.get("note") else "")]
            cells += [f"{r[k]:.3g}" if isinstance(r.get(k), float) else str(r.get(k, "")) for k in metrics]
            cells.append("*" if r in front else "")
            lines.append("| " + " | ".join(cells) + " |")
        if name in spread:
            t = spread[name]
            lines += ["", f"Chaotic spread: the reference repeated at dt x (1 + 1e-4) differs from it by "
                      f"{t['error']:.3g} (" + ", ".join(f"{k} {t[k]:.3g}" for k in metrics
                                                       if k.endswith("_error") or k == "position_rms_diameters")
                      + "): no setting can be shown closer to the reference than that."]
        if name in trends:
            lines += trend_lines(trends[name], scene_rows, args)
        best = cheapest(scene_rows, args.tolerance)
        lines += ["", f"Cheapest within {100 * args.tolerance:g} %: " +
                  (setting(best, args.axis) + f", {best['wall_seconds']:.3g} s, error "
                   f"{best['error']:.3g}" if best else "none"), ""]
        print(f"{name}: cheapest within {100 * args.tolerance:g} %: " +
              (setting(best, args.axis) if best else "none"))
    (args.out / "dt_sweep.md").write_text("\n".join(lines))
    plot(rows, limits, spread, args)


def trend_lines(trend, scene_rows, args):
    """The fitted lines and, per metric, the cheapest setting within the tolerance by them; none
    where the line does not describe the setting means (chi2 p-value below 0.05)."""
    fitted = ", ".join(f"{f:g}" for f in trend["fractions"])
    lines = ["", f"Lines value = a + b dt through the {trend['runs']} runs of the reference and of the "
             f"settings at {fitted} x recommended (--trend); error of a setting = |b (dt - dt_ref)| / "
             f"|a + b dt_ref|, dt_ref = {trend['dt_ref']:.3g} s:", "",
             "| metric | a + b dt_ref | b (per s) | b SE | lack-of-fit chi2 / dof (p) | "
             f"cheapest within {100 * args.tolerance:g} % (error + 2 SE) |", "|---|---|---|---|---|---|"]
    for k, fit in trend["fits"].items():
        if fit is None:
            lines.append(f"| {k} | no fit | | | | |")
            continue
        best = cheapest([r for r in scene_rows if k + "_trend_error" in r], args.tolerance,
                        bound=lambda r: trend_bound(r, k))
        verdict = (f"{best['dt_fraction']:g} x recommended ({best[k + '_trend_error']:.2%} "
                   f"± {best[k + '_trend_error_se']:.2%})" if best else "none")
        if fit["p"] < 0.05:
            verdict = "none: the means lie off the line (p < 0.05)"
        lines.append(f"| {k} | {fit['value_at_reference']:.4g} | {fit['b']:.3g} | {fit['b_se']:.3g} | "
                     f"{fit['chi2']:.2f} / {fit['dof']} ({fit['p']:.2g}) | {verdict} |")
    return lines


def plot(rows, limits, spread, args):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker
    fig, axes = plt.subplots(1, len(limits), figsize=(5 * len(limits), 4), squeeze=False)
    for ax, name in zip(axes[0], limits):
        scene_rows = [r for r in rows if r["scene"] == name and math.isfinite(r["error"])
                      and "wall_seconds" in r]
        ax.set_title(f"{name} (labels: dt/dt_max / skin)", fontsize=9)
        if not scene_rows:
            ax.text(0.5, 0.5, "no run with a finite error", ha="center", transform=ax.transAxes)
            continue
        floor = 1e-9  # an exact match (error 0) drawn at the bottom
        ax.scatter([r["wall_seconds"] for r in scene_rows],
                   [max(r["error"], floor) for r in scene_rows], c="tab:blue", s=18, label="runs")
        for r in scene_rows:
            ax.annotate(f"{r['dt_fraction']:g}/{r['skin']:g}", (r["wall_seconds"], max(r["error"], floor)),
                        fontsize=6, xytext=(3, 3), textcoords="offset points")
        front = pareto(scene_rows)
        ax.plot([r["wall_seconds"] for r in front], [max(r["error"], floor) for r in front],
                "o-", color="tab:red", mfc="none", ms=9, label="Pareto front")
        for k, colour in zip(CRATER_METRICS, ("tab:green", "tab:purple", "tab:brown", "tab:olive")):
            fitted = [r for r in scene_rows if k + "_trend_error" in r]
            if fitted:  # --trend: each metric's bound, the quantity held against the tolerance
                ax.plot([r["wall_seconds"] for r in fitted],
                        [trend_bound(r, k) for r in fitted],
                        "v--", ms=5, lw=0.8, color=colour, label=f"{k}: trend error + 2 SE")
        ax.axhline(args.tolerance, color="grey", ls="--", lw=0.8, label=f"{100 * args.tolerance:g} %")
        if name in spread:
            ax.axhline(max(spread[name]["error"], floor), color="tab:orange", ls=":", lw=1.2,
                       label="chaotic spread (twin of the reference)")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.xaxis.set_major_locator(matplotlib.ticker.LogLocator(subs=(1, 2, 5)))
        ax.xaxis.set_major_formatter(matplotlib.ticker.FormatStrFormatter("%g"))
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.set_xlabel("stepping CPU time, one thread (s)" if args.cost == "cpu" else "stepping wall time (s)")
        ax.set_ylabel("error")
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(args.out / "dt_sweep.png", dpi=120)
    plt.close(fig)


def main():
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
    args = p.parse_args()
    args.cost_key = "cpu_seconds" if args.cost == "cpu" else "wall_seconds"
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
