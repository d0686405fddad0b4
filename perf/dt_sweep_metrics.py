"""The error of a perf/dt_sweep.py run (perf/README.md): Chung & Ooi Tests 1 and 2 against Hertz
theory (contact time t_c = 2 I d_max / v, I = 0.4 Gamma(0.4) Gamma(0.5) / Gamma(0.9); largest
overlap and force; rebound speed), and a crater impact against its reference run: the relative
change of D_c, depth, delta and broken bonds, for single runs, for ensembles (paired member
differences, standard errors) and for least-squares lines of each metric against dt (--trend,
lack of fit by chi2). FAMILY maps each scene family to its metric function."""
import math
import tomllib
from pathlib import Path

import odem_runs

HERTZ_INTEGRAL = 0.4 * math.gamma(0.4) * math.gamma(0.5) / math.gamma(0.9)  # t_c = 2 I d_max / v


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
