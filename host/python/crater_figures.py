#!/usr/bin/python3
"""Figures of odem crater runs (Carvalho, Lima & Franklin, Phys. Rev. E 108, 054904, 2023).

    /usr/bin/python3 host/python/crater_figures.py RUN_DIR [RUN_DIR ...] --out DIR [--per-run]

One run directory: PNG figures of that run in DIR
    top_view.png     final grains seen from above, coloured by the elevation of their tops
    topography.png   elevation maps with and without projectile grains
    profiles.png     vertical sections through the crater centre along x and y
    projectile.png   final positions of the projectile grains: r-theta map, theta, r, depth histograms
Several run directories (a campaign): from each summary.json's "crater" and "impact" sections
    campaign_vs_h.png     D_c, delta and broken bonds (%) vs drop height h (runs without spin)
    campaign_vs_spin.png  the same vs K_w/K_v (spinning runs and the non-spinning run at their h)
    campaign.csv          the values plotted
grouped by bond strength (impact.tensile_strength). --per-run also draws each run's figures in
DIR/<run name>/.

Inputs: the last snapshot_*.h5 of the run (host/io/snapshot.h layout) and, when the run was analysed
(host/analysis/crater_analysis.h), the analysis outputs in RUN_DIR/crater/ or RUN_DIR/ (crater.json,
topography_*.csv, profile_*.csv, projectile_grains.csv, rim_points.csv); without them the maps,
profiles and histograms are computed here from the snapshot with the same definitions
(cases/README.md, "Crater analysis") about the nominal centre.

Sign convention: odem's z points up; the paper's vertical coordinate y points down from the
undisturbed surface. Colour bars and profile axes show the paper's y (> 0 below the surface).

The run folders are read by crater_run.py beside this script.

Needs only Debian's python3-numpy, python3-matplotlib (Agg) and python3-h5py.
"""
import argparse
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from crater_run import Run, analysis_dir, crater_section, note, num, read_csv, sample  # noqa: E402


def save_figure(fig, path, dpi):
    """Writes a figure as PNG and frees it."""
    fig.savefig(path, dpi=dpi, bbox_inches="tight")
    plt.close(fig)


def circle_overlay(ax, run):
    c = run.crater
    fc, d = c.get("fit_center"), num(c.get("diameter"))
    if fc and fc[0] is not None and d > 0:
        ax.add_patch(plt.Circle((fc[0], fc[1]), d / 2, fill=False, color="k", lw=0.8, ls="--"))
    if run.center and not math.isnan(run.center[0]):
        ax.plot([run.center[0]], [run.center[1]], "k+", ms=8)
    if run.adir:
        rim = read_csv(os.path.join(run.adir, "rim_points.csv"))
        if rim is not None and len(rim["x"]):
            ax.plot(rim["x"], rim["y"], ".", color="k", ms=2)


def fig_top_view(run, out):
    s = run.snap
    if s is None or len(s["radius"]) == 0:
        note("%s: no snapshot, no top view" % run.name)
        return None
    pos, rad = s["position"], s["radius"]
    order = np.argsort(pos[:, 2] + rad)  # highest drawn last, as seen from above
    y_paper = run.surface_z - (pos[:, 2] + rad)
    fig, ax = plt.subplots(figsize=(6.4, 5.4))
    xmin, xmax = float(np.min(pos[:, 0] - rad)), float(np.max(pos[:, 0] + rad))
    ymin, ymax = float(np.min(pos[:, 1] - rad)), float(np.max(pos[:, 1] + rad))
    span = max(xmax - xmin, ymax - ymin, 1e-12)
    pts_per_m = 0.72 * 5.0 * 72.0 / span  # ~ axes width in points over the span
    sizes = (2 * rad[order] * pts_per_m) ** 2
    sc = ax.scatter(pos[order, 0], pos[order, 1], c=y_paper[order], s=sizes, cmap="viridis_r",
                    linewidths=0, rasterized=True)
    ax.set_aspect("equal")
    ax.set_xlim(xmin, xmax)
    ax.set_ylim(ymin, ymax)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m, horizontal)")
    ax.locator_params(nbins=6)
    cb = fig.colorbar(sc, ax=ax)
    cb.set_label("elevation of grain tops, paper's y (m, > 0 below the surface)")
    circle_overlay(ax, run)
    ax.set_title("%s: final grains (%d)" % (run.name, len(rad)))
    path = os.path.join(out, "top_view.png")
    save_figure(fig, path, 150)
    return path


def fig_topography(run, maps, out):
    if not maps.get("with") and not maps.get("bed"):
        note("%s: no topography" % run.name)
        return None
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.8), constrained_layout=True)
    vals = [m["elevation"] for m in (maps.get("with"), maps.get("bed")) if m is not None]
    finite = np.concatenate([v[np.isfinite(v)] for v in vals]) if vals else np.zeros(0)
    lim = float(np.max(np.abs(finite))) if finite.size else 1.0
    lim = lim if lim > 0 else 1.0
    for ax, key, title in ((axes[0], "with", "with projectile grains"), (axes[1], "bed", "bed grains only")):
        m = maps.get(key)
        if m is None:
            ax.set_axis_off()
            continue
        c = m["cell"]
        ext = (m["x"][0] - c / 2, m["x"][-1] + c / 2, m["y"][0] - c / 2, m["y"][-1] + c / 2)
        im = ax.imshow(-m["elevation"], origin="lower", extent=ext, cmap="RdBu", vmin=-lim, vmax=lim,
                       interpolation="nearest")
        circle_overlay(ax, run)
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m, horizontal)")
        ax.locator_params(nbins=6)
        ax.set_title(title)
        cb = fig.colorbar(im, ax=ax)
        cb.set_label("paper's y (m, > 0 below the surface)")
    fig.suptitle("%s: topography (cell %.3g mm)" % (run.name, run.cell * 1e3))
    path = os.path.join(out, "topography.png")
    save_figure(fig, path, 150)
    return path


def fig_profiles(run, maps, out):
    fig, axes = plt.subplots(1, 2, figsize=(11, 4), sharey=True, constrained_layout=True)
    drew = False
    for ax, axis, name in ((axes[0], 0, "x"), (axes[1], 1, "y")):
        table = read_csv(os.path.join(run.adir, "profile_%s.csv" % name)) if run.adir else None
        if table is not None and len(table["r"]):
            s, yw, yb = table["r"], table["y_paper_with"], table["y_paper_bed_only"]
        elif maps.get("with") is not None:
            m = maps["with"]
            line = m["x"] if axis == 0 else m["y"]
            cx, cy = run.center
            xs = line if axis == 0 else np.full(len(line), cx)
            ys = np.full(len(line), cy) if axis == 0 else line
            s = line - (cx if axis == 0 else cy)
            yw = -sample(m, xs, ys)
            yb = -sample(maps["bed"], xs, ys) if maps.get("bed") is not None else np.full(len(s), np.nan)
        else:
            continue
        drew = True
        ax.plot(s, yw, "-", color="C0", label="with projectile grains")
        ax.plot(s, yb, "--", color="C1", label="bed only")
        ax.axhline(0, color="0.6", lw=0.6)
        ax.set_xlabel("distance from the crater centre along %s (m)" % name)
        ax.set_title("plane through the centre along %s" % name)
        ax.legend(fontsize=8)
    if not drew:
        plt.close(fig)
        note("%s: no profiles" % run.name)
        return None
    axes[0].set_ylabel("paper's y (m, down)")
    axes[0].invert_yaxis()  # the paper's y points down: the crater floor is at the bottom
    fig.suptitle("%s: profiles" % run.name)
    path = os.path.join(out, "profiles.png")
    save_figure(fig, path, 150)
    return path


def fig_projectile(run, out):
    g = run.projectile_grains()
    if g is None or len(g["r"]) == 0:
        note("%s: no projectile grains, no r-theta map or histograms" % run.name)
        return None
    r, th, depth = g["r"], g["theta_deg"], g["depth"]
    d = 2 * float(np.mean(g["radius"])) if len(g["radius"]) else 1e-3
    rbin = num(run.crater.get("r_bin"))
    rbin = rbin if rbin > 0 else 2 * d
    dbin = num(run.crater.get("depth_bin"))
    dbin = dbin if dbin > 0 else d
    rmax = max(float(r.max()) + rbin, run.radius if run.radius > 0 else 0.0)
    redges = np.arange(0.0, rmax + rbin, rbin)
    tedges = np.arange(0.0, 360.0 + 1e-9, 10.0)
    dedges = np.arange(math.floor(depth.min() / dbin) * dbin, depth.max() + dbin, dbin)
    if len(dedges) < 2:
        dedges = np.array([depth.min() - dbin / 2, depth.min() + dbin / 2])
    fig = plt.figure(figsize=(12, 9), constrained_layout=True)
    ax0 = fig.add_subplot(2, 2, 1, projection="polar")
    H, _, _ = np.histogram2d(np.radians(th), r, bins=[np.radians(tedges), redges])
    T, Rr = np.meshgrid(np.radians(tedges), redges, indexing="ij")
    ax0.grid(False)
    pc = ax0.pcolormesh(T, Rr, H, cmap="magma_r", shading="flat")
    ax0.set_ylim(0, float(r.max()) + rbin)
    ax0.set_title("projectile grains in the r-theta plane (counts)")
    fig.colorbar(pc, ax=ax0, pad=0.1)
    ax1 = fig.add_subplot(2, 2, 2)
    ax1.hist(th, bins=tedges, color="C0")
    ax1.set_xlabel("theta (degrees)")
    ax1.set_ylabel("grains")
    ax2 = fig.add_subplot(2, 2, 3)
    counts, _, _ = ax2.hist(r, bins=redges, color="C1")
    k = int(np.argmax(counts))
    mode = num(run.crater.get("most_probable_radius"))
    mode = mode if not math.isnan(mode) else 0.5 * (redges[k] + redges[k + 1])
    ax2.axvline(mode, color="k", ls="--", lw=0.8, label="most probable r = %.4g m" % mode)
    ax2.set_xlabel("r from the crater centre (m), bins of %.3g mm" % (rbin * 1e3))
    ax2.set_ylabel("grains")
    ax2.legend(fontsize=8)
    ax3 = fig.add_subplot(2, 2, 4)
    ax3.hist(depth, bins=dedges, color="C2", orientation="horizontal")
    ax3.invert_yaxis()
    ax3.set_ylabel("depth, paper's y (m, > 0 below the surface)")
    ax3.set_xlabel("grains")
    fig.suptitle("%s: final positions of %d projectile grains" % (run.name, len(r)))
    path = os.path.join(out, "projectile.png")
    save_figure(fig, path, 120)
    return path


def run_figures(run_dir, out):
    os.makedirs(out, exist_ok=True)
    run = Run(run_dir)
    made = []
    if run.snap is None and not run.adir:
        note("%s: no snapshot_*.h5 and no crater analysis outputs; nothing to draw" % run_dir)
        return made
    maps = run.maps() if (run.snap is not None or run.adir) else {}
    for f in (lambda: fig_top_view(run, out), lambda: fig_topography(run, maps, out),
              lambda: fig_profiles(run, maps, out), lambda: fig_projectile(run, out)):
        p = f()
        if p:
            made.append(p)
    return made


# ---------------------------------------------------------------------------------------------
# A campaign


def campaign_rows(run_dirs):
    rows = []
    for d in run_dirs:
        summary, crater = crater_section(d)
        if not summary and crater is None:
            note("skipping %s: no summary.json" % d)
            continue
        impact = summary.get("impact")
        if crater is None:
            note("skipping %s: summary.json has no 'crater' section" % d)
            continue
        if not isinstance(impact, dict) or "drop_height" not in impact:
            note("skipping %s: summary.json has no 'impact' section with drop_height" % d)
            continue
        broken = num(crater.get("broken_bond_percent"))
        if math.isnan(broken):
            broken = num(summary.get("broken_bonds_percent"))
        rows.append({
            "run": os.path.basename(os.path.normpath(d)),
            "h": num(impact.get("drop_height")),
            "spin": num(impact.get("spin_energy_ratio", 0.0)),
            "strength": num(impact.get("tensile_strength")),
            "D_c": num(crater.get("diameter")),
            "delta": num(crater.get("penetration_depth")),
            "broken": broken,
        })
    return rows


def strength_label(s):
    if math.isnan(s):
        return "sigma_p unknown"
    e = int(math.floor(math.log10(s))) if s > 0 else 0
    m = s / 10 ** e if s > 0 else 0
    return "sigma_p = %ge%d N/m^2" % (round(m, 2), e) if abs(m - 1) > 1e-9 else "sigma_p = 1e%d N/m^2" % e


def campaign_plot(rows, xkey, xlabel, xscale, path, title, guide=None):
    fig, axes = plt.subplots(1, 3, figsize=(14, 4), constrained_layout=True)
    strengths = sorted({r["strength"] for r in rows}, key=lambda s: (math.isnan(s), s))
    for k, s in enumerate(strengths):
        sel = sorted([r for r in rows if (r["strength"] == s) or (math.isnan(s) and math.isnan(r["strength"]))],
                     key=lambda r: r[xkey])
        x = np.array([xscale * r[xkey] for r in sel])
        for ax, key in zip(axes, ("D_c", "delta", "broken")):
            ax.plot(x, [r[key] for r in sel], "o-", color="C%d" % k, label=strength_label(s))
    for ax, lab in zip(axes, ("D_c (m)", "penetration depth delta (m)", "broken bonds (%)")):
        ax.set_xlabel(xlabel)
        ax.set_ylabel(lab)
    if guide == "h^1/4":
        xs = np.array(sorted({r[xkey] for r in rows if r[xkey] > 0}))
        ds = [r["D_c"] for r in rows if r[xkey] == xs[0] and not math.isnan(r["D_c"])] if len(xs) else []
        if len(xs) > 1 and ds:
            axes[0].plot(xs, np.mean(ds) * (xs / xs[0]) ** 0.25, "k:", lw=0.8, label="~ h^1/4")
            axes[0].set_xscale("log")
            axes[0].set_yscale("log")
    axes[0].legend(fontsize=8)
    fig.suptitle(title)
    save_figure(fig, path, 130)
    return path


def campaign_spreading(run_dirs, rows, path, h):
    """Where the projectile's grains end, per bond strength (rows) and K_w/K_v (curves): the
    frequency of their radius r from the crater axis and of their depth (the paper's figure of
    the r and depth distributions; crater/projectile_hist_r.csv and _depth.csv of each run)."""
    by_name = {os.path.basename(os.path.normpath(d)): d for d in run_dirs}
    strengths = sorted({r["strength"] for r in rows})
    fig, axes = plt.subplots(len(strengths), 2, figsize=(11, 3.2 * len(strengths)), squeeze=False,
                             constrained_layout=True)
    for k, s in enumerate(strengths):
        sel = sorted([r for r in rows if r["strength"] == s], key=lambda r: r["spin"])
        for r in sel:
            d = analysis_dir(by_name[r["run"]])
            label = "K_w/K_v = %g %%" % (100.0 * r["spin"])
            for ax, name, lo, hi in ((axes[k][0], "projectile_hist_r.csv", "r_lo", "r_hi"),
                                     (axes[k][1], "projectile_hist_depth.csv", "depth_lo", "depth_hi")):
                t = read_csv(os.path.join(d, name)) if d else None
                if not t or t["count"].sum() == 0:
                    continue
                mid = 0.5 * (t[lo] + t[hi])
                ax.plot(mid, t["count"] / t["count"].sum(), "o-", ms=3, label=label)
        axes[k][0].set_xlabel("radius r of the projectile's grains from the crater axis (m)")
        axes[k][1].set_xlabel("depth of the projectile's grains (m, > 0 below the surface)")
        for ax in axes[k]:
            ax.set_ylabel("frequency")
            ax.set_title(strength_label(s), fontsize=9)
        axes[k][0].legend(fontsize=7)
    fig.suptitle("Final positions of the projectile's grains, h = %g m" % h)
    save_figure(fig, path, 110)
    return path


def campaign_figures(run_dirs, out):
    os.makedirs(out, exist_ok=True)
    rows = campaign_rows(run_dirs)
    made = []
    if not rows:
        note("no run has both 'crater' and 'impact' sections in summary.json; no campaign figures")
        return made
    with open(os.path.join(out, "campaign.csv"), "w") as f:
        f.write("run,drop_height,spin_energy_ratio,tensile_strength,D_c,delta,broken_bond_percent\n")
        for r in sorted(rows, key=lambda r: (r["strength"], r["spin"], r["h"])):
            f.write("%s,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n" % (r["run"], r["h"], r["spin"], r["strength"],
                                                            r["D_c"], r["delta"], r["broken"]))
    made.append(os.path.join(out, "campaign.csv"))
    still = [r for r in rows if not r["spin"] > 0]
    if len(still) >= 1:
        made.append(campaign_plot(still, "h", "drop height h (m)", 1.0, os.path.join(out, "campaign_vs_h.png"),
                                  "Non-spinning projectiles", guide="h^1/4"))
    spinning = [r for r in rows if r["spin"] > 0]
    if spinning:
        hs = [r["h"] for r in spinning]
        h = max(set(hs), key=hs.count)
        sel = [r for r in rows if abs(r["h"] - h) <= 1e-9 * max(1.0, abs(h))]
        made.append(campaign_plot(sel, "spin", "K_w/K_v (%)", 100.0, os.path.join(out, "campaign_vs_spin.png"),
                                  "Spinning projectiles, h = %g m" % h))
        made.append(campaign_spreading(run_dirs, sel, os.path.join(out, "campaign_spreading.png"), h))
    else:
        note("no spinning runs (impact.spin_energy_ratio > 0); no figure vs K_w/K_v")
    return made


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="+", help="run directories")
    ap.add_argument("--out", required=True, help="folder for the PNG files")
    ap.add_argument("--per-run", action="store_true", help="with several runs, also each run's figures")
    a = ap.parse_args(argv)
    made = []
    for d in a.runs:
        if not os.path.isdir(d):
            note("skipping %s: not a directory" % d)
    runs = [d for d in a.runs if os.path.isdir(d)]
    if len(runs) == 1:
        made += run_figures(runs[0], a.out)
    elif len(runs) > 1:
        made += campaign_figures(runs, a.out)
        if a.per_run:
            for d in runs:
                made += run_figures(d, os.path.join(a.out, os.path.basename(os.path.normpath(d))))
    for p in made:
        print(p)
    return 0 if runs else 2


if __name__ == "__main__":
    sys.exit(main())
