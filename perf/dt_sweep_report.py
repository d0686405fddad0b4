"""The outputs of perf/dt_sweep.py: dt_sweep.csv (every row), dt_sweep.md (a table per scene,
the Pareto front of wall time against error, the chaotic spread, the fitted trends, the cheapest
setting within the tolerance) and dt_sweep.png."""
import csv
import math

from dt_sweep_metrics import CRATER_METRICS, trend_bound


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
