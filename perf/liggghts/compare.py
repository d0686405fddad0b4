#!/usr/bin/python3
"""odem against LIGGGHTS 3.8 on the same scene, next to LIGGGHTS' own 1-rank-vs-2-rank spread.

Every scene is defined once, in Python (`Scene`, scenes.py), and that one definition writes both
inputs (inputs.py): an odem case (case.toml, plus a particle file for a bed) and a LIGGGHTS input
script with its read_data file; outputs.py runs both codes and reads what they wrote. Both codes
write, every --every steps, the total translational and rotational kinetic energy and the
position, velocity and angular velocity of the tracked particles; this script compares them step
by step:

  odem vs L1   odem against LIGGGHTS on 1 MPI rank
  floor        LIGGGHTS on 2 ranks against LIGGGHTS on 1 rank (--floor, the default): how far
               LIGGGHTS differs from itself through summation order and ghost atoms alone
  ratio        (odem vs L1) / floor, where the floor is nonzero

Relative differences (a = odem or L2, b = L1):
  KE_t, KE_r          |a - b| / max(|b|, floor_b)   total translational / rotational KE
  bed KE_t, bed KE_r  the same for the bed alone (scenes with a projectile; odem: total minus
                      the projectile's 1/2 m v^2 and 1/2 (0.4 m r^2) w^2 from its tracked row;
                      LIGGGHTS: `compute ke` / `erotate/sphere` on the group of bed grains)
  v, w                |v_a - v_b| / max(|v_b|, floor_b) per tracked particle, the largest over a
                      group of tracked particles (per-particle values in the JSON)
  x                   |x_a - x_b| / max(|x_b - x_b(0)|, floor_b): position error against the
                      distance LIGGGHTS' particle has moved since step 0
floor_b = 1e-12 x the largest |b| of that quantity over the run (where b is zero throughout, as
the rotational energy of a head-on collision: 1e-12 x the largest |a|, so a nonzero a shows as
1e12, and a zero one as 0).

perf/liggghts/README.md: the LIGGGHTS build, the scenes, the columns, examples.
"""
import argparse
import json
import math
import os
import shutil
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from inputs import write_liggghts_data, write_liggghts_inputs, write_odem_case  # noqa: E402
from outputs import read_liggghts, read_odem, run_liggghts, run_odem  # noqa: E402
from scenes import DEFAULT_BED, NEEDS_BED, ROOT, SCENE_SUMMARY, SCENES, load_bed  # noqa: E402

DEFAULT_ODEM = ROOT / "build" / "none" / "odem"
ROLLING_MODELS = ("none", "cdt", "epsd2", "epsd3")
FLOOR_FRACTION = 1e-12   # denominator floor, as a fraction of the largest |reference value|
TINY = 1e-300


# ----------------------------------------------------------------------------------------------
# Comparing

def common_steps(a, b):
    steps = np.intersect1d(a.steps, b.steps)
    ia = np.searchsorted(a.steps, steps)
    ib = np.searchsorted(b.steps, steps)
    return steps, ia, ib


def floored(denominator, other):
    """The denominator, at least FLOOR_FRACTION x the largest value it (or, where it is zero
    throughout, the compared quantity) takes over the run."""
    scale = float(np.max(denominator)) or float(np.max(other))
    return np.maximum(denominator, max(FLOOR_FRACTION * scale, TINY))


def rel_scalar(a, b):
    return np.abs(a - b) / floored(np.abs(b), np.abs(a))


def rel_vector(a, b):
    return np.linalg.norm(a - b, axis=1) / floored(np.linalg.norm(b, axis=1),
                                                    np.linalg.norm(a, axis=1))


def rel_displacement(a, b):
    return np.linalg.norm(a - b, axis=1) / floored(np.linalg.norm(b - b[0], axis=1),
                                                    np.linalg.norm(a - a[0], axis=1))


def compare(a, b, scene):
    """Relative differences of a against the reference b: {quantity: array over steps},
    per-particle and per-group (max over the group) for v, w, x."""
    steps, ia, ib = common_steps(a, b)
    out = {"KE_t": rel_scalar(a.ke_t[ia], b.ke_t[ib]), "KE_r": rel_scalar(a.ke_r[ia], b.ke_r[ib])}
    if scene.projectile >= 0:
        out["bed KE_t"] = rel_scalar(a.bed_t[ia], b.bed_t[ib])
        out["bed KE_r"] = rel_scalar(a.bed_r[ia], b.bed_r[ib])
    per_particle = {}
    for gid in scene.tracked_ids():
        per_particle[gid] = {
            "v": rel_vector(a.v[gid][ia], b.v[gid][ib]),
            "w": rel_vector(a.w[gid][ia], b.w[gid][ib]),
            "x": rel_displacement(a.x[gid][ia], b.x[gid][ib])}
    for label, ids in scene.track.items():
        for q in ("v", "w", "x"):
            out[f"{q} {label}"] = np.max([per_particle[i][q] for i in ids], axis=0)
    return steps, out, per_particle


def print_table(title, steps, values, rows, columns, markdown, fmt):
    """rows: list of (label, index into steps or None for the max); values: {column: array}."""
    head = ["step"] + columns
    body = []
    for label, k in rows:
        cells = [label]
        for c in columns:
            arr = values.get(c)
            if arr is None:
                cells.append("-")
                continue
            val = float(np.nanmax(arr)) if k is None else float(arr[k])
            cells.append(fmt(val))
        body.append(cells)
    print(f"\n{title}")
    if markdown:
        print("| " + " | ".join(head) + " |")
        print("|" + "|".join("---" for _ in head) + "|")
        for cells in body:
            print("| " + " | ".join(cells) + " |")
    else:
        widths = [max(len(r[i]) for r in [head] + body) for i in range(len(head))]
        print("  ".join(h.rjust(wd) for h, wd in zip(head, widths)))
        for cells in body:
            print("  ".join(c.rjust(wd) for c, wd in zip(cells, widths)))


def sci(v):
    if not math.isfinite(v):
        return "nan" if math.isnan(v) else "inf"
    return "0" if v == 0 else f"{v:.2e}"


def ratio_text(v):
    if math.isnan(v):
        return "-"
    if math.isinf(v):
        return "inf"
    return f"{v:.3g}"


def report(scene, steps, diff, floors, markdown, print_steps):
    """The odem table, then for each (label, floor) of floors its table and the ratios."""
    columns = list(diff)
    last = int(steps[-1])
    wanted = sorted({s for s in print_steps if s <= last} | {last})
    index = {int(s): k for k, s in enumerate(steps)}
    rows = [(str(s), index[s]) for s in wanted if s in index] + [("max", None)]
    print_table(f"{scene.name}: odem vs LIGGGHTS 1 rank (relative difference)", steps, diff, rows,
                columns, markdown, sci)
    for label, floor in floors:
        report_floor(scene, label, steps, diff, floor, rows, markdown)


def report_floor(scene, label, steps, diff, floor, rows, markdown):
    columns = list(diff)
    if all(not np.any(v) for v in floor.values()):
        print(f"\n{scene.name}: floor: {label} equals LIGGGHTS 1 rank bitwise at every output "
              "step (every column 0; no ratio)")
        return
    print_table(f"{scene.name}: floor, {label} vs LIGGGHTS 1 rank", steps, floor, rows, columns,
                markdown, sci)
    ratio = {}
    for c in columns:
        a, f = diff[c], floor[c]
        with np.errstate(divide="ignore", invalid="ignore"):
            r = np.where(f > 0, a / np.where(f > 0, f, 1.0), np.nan)
        ratio[c] = r
    # the max row of the ratio table: (max odem diff) / (max floor), not the max of the ratios
    ratio_max = {c: (float(np.max(diff[c]) / np.max(floor[c])) if np.max(floor[c]) > 0
                     else float("nan")) for c in columns}
    body_rows = rows[:-1]
    print_table(f"{scene.name}: ratio (odem vs L1) / floor of {label} ('-': floor 0)", steps,
                ratio, body_rows, columns, markdown, ratio_text)
    cells = " | ".join(ratio_text(ratio_max[c]) for c in columns)
    if markdown:
        print(f"| max/max | {cells} |")
    else:
        print("max/max: " + "  ".join(f"{c}={ratio_text(ratio_max[c])}" for c in columns))


def running_max(arr):
    return np.maximum.accumulate(arr).tolist()


def jsonable(d):
    return {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in d.items()}


# ----------------------------------------------------------------------------------------------
# The command line

def parse_args():
    ap = argparse.ArgumentParser(
        description="Run the same scene in odem and LIGGGHTS 3.8 and report their relative "
                    "differences next to LIGGGHTS' 1-rank-vs-2-rank floor "
                    "(perf/liggghts/README.md).")
    ap.add_argument("--list", action="store_true", help="list the scenes and exit")
    ap.add_argument("--scene", action="append", default=[],
                    help="scene name (repeatable) or 'all'")
    ap.add_argument("--steps", type=int, help="steps (default: the scene's)")
    ap.add_argument("--every", type=int, help="output interval in steps (default: the scene's, "
                    "10 for the small ones and bed_slice, 100 for bed_50k)")
    ap.add_argument("--rolling", choices=ROLLING_MODELS, default="epsd2")
    ap.add_argument("--normal", choices=("hertz", "hooke"), default="hertz",
                    help="normal model (hooke: characteristic velocity --hooke-velocity)")
    ap.add_argument("--hooke-velocity", type=float, default=1.0,
                    help="hooke's characteristic velocity V, m/s (default 1)")
    ap.add_argument("--odem", default=str(DEFAULT_ODEM),
                    help="odem executable (default build/none/odem of this tree)")
    ap.add_argument("--liggghts", default=os.environ.get("LIGGGHTS_BIN"),
                    help="LIGGGHTS executable (default: $LIGGGHTS_BIN)")
    ap.add_argument("--mpirun", default=shutil.which("mpirun") or "/usr/bin/mpirun")
    ap.add_argument("--odem-set", action="append", default=[], metavar="KEY=VALUE",
                    help="passed to odem as --set KEY=VALUE (repeatable; the value is TOML)")
    ap.add_argument("--floor", action=argparse.BooleanOptionalAction, default=True,
                    help="also run LIGGGHTS on 2 MPI ranks (default on)")
    ap.add_argument("--perturb", type=float, default=0.0, metavar="EPS",
                    help="also run LIGGGHTS on 1 rank with the projectile's (else particle "
                         "0's) velocity times 1 + EPS: a second floor (default 0: off)")
    ap.add_argument("--bed", default=str(DEFAULT_BED),
                    help="the settled 50k bed for bed_slice / bed_50k (default "
                         "../shared/beds/bed_50000.txt from the repository root)")
    ap.add_argument("--work", help="folder for inputs and outputs (default: a new one under "
                    "/tmp, kept)")
    ap.add_argument("--print-steps", help="comma-separated steps to print (default: the "
                    "scene's and the last)")
    ap.add_argument("--markdown", action="store_true", help="print the tables as Markdown")
    ap.add_argument("--inputs-only", action="store_true",
                    help="write the inputs and stop (no run)")
    args = ap.parse_args()
    args.names = []
    for s in args.scene:
        args.names += list(SCENES) if s == "all" else [s]
    if not args.list and not args.names:
        ap.error("give --scene NAME (or --list)")
    for s in args.names:
        if s not in SCENES:
            ap.error(f"unknown scene '{s}'; --list shows them")
    return args


def check_executables(args):
    """Stops with a message when LIGGGHTS, odem or mpirun is missing; returns the resolved
    (odem, liggghts) paths."""
    if args.inputs_only:
        return str(Path(args.odem).resolve()), args.liggghts
    if not args.liggghts:
        sys.exit("compare.py: no LIGGGHTS executable: pass --liggghts PATH or set LIGGGHTS_BIN "
                 "(perf/liggghts/README.md says how to build lmp_mpinovtk)")
    for what, path in (("LIGGGHTS", args.liggghts), ("odem", args.odem)):
        if not (os.path.isfile(path) and os.access(path, os.X_OK)):
            sys.exit(f"compare.py: the {what} executable {path} does not exist or cannot run")
    if not os.access(args.mpirun, os.X_OK):
        sys.exit(f"compare.py: no mpirun at {args.mpirun} (--mpirun PATH)")
    return str(Path(args.odem).resolve()), str(Path(args.liggghts).resolve())


def prepare_scene(name, args, work):
    """The scene with the command line's settings, its inputs written; (scene, folder, tag)."""
    scene = SCENES[name](args)
    scene.rolling = args.rolling
    scene.normal = args.normal
    scene.characteristic_velocity = args.hooke_velocity
    scene.steps = args.steps or scene.steps
    scene.every = args.every or scene.every
    if scene.steps % scene.every:
        sys.exit(f"compare.py: --steps {scene.steps} is not a multiple of --every {scene.every}")
    if args.print_steps:
        scene.print_steps = tuple(int(s) for s in args.print_steps.split(","))
    tag = f"{name}_{scene.rolling}" + ("" if scene.normal == "hertz" else f"_{scene.normal}")
    scene_dir = work / tag
    for sub in ("odem", "liggghts"):
        (scene_dir / sub).mkdir(parents=True, exist_ok=True)
    write_odem_case(scene, scene_dir / "odem")
    write_liggghts_inputs(scene, scene_dir / "liggghts")
    print(f"\n== {tag}: {scene.description}\n   {scene.count()} particles, {scene.steps} steps "
          f"of {scene.dt:g} s, output every {scene.every}, skin {scene.skin:g} m, normal "
          f"{scene.normal}, rolling {scene.rolling}; odem --set {args.odem_set or 'none'}")
    for note in scene.notes:
        print(f"   {note}")
    return scene, scene_dir, tag


def run_all(scene, scene_dir, args, odem, liggghts):
    """odem, LIGGGHTS on 1 rank and (--floor) on 2 ranks, one after the other; their Series
    (l2 None without --floor). Raises RuntimeError when one of them fails."""
    odem_out, odem_wall = run_odem(odem, scene_dir, args.odem_set)
    l1_dir, l1_wall = run_liggghts(liggghts, args.mpirun, scene_dir, 1)
    o, l1 = read_odem(odem_out, scene), read_liggghts(l1_dir, scene)
    o.wall_seconds, l1.wall_seconds = odem_wall, l1_wall
    l2 = lp = None
    if args.floor:
        l2_dir, l2_wall = run_liggghts(liggghts, args.mpirun, scene_dir, 2)
        l2 = read_liggghts(l2_dir, scene)
        l2.wall_seconds = l2_wall
    if args.perturb:
        (scene_dir / "liggghts_perturbed_in").mkdir(exist_ok=True)
        shutil.copyfile(scene_dir / "liggghts" / "in.liggghts",
                        scene_dir / "liggghts_perturbed_in" / "in.liggghts")
        write_liggghts_data(scene, scene_dir / "liggghts_perturbed_in", args.perturb)
        lp_dir, _ = run_liggghts(liggghts, args.mpirun, scene_dir, 1, "liggghts_perturbed_in",
                                 "liggghts_perturbed")
        lp = read_liggghts(lp_dir, scene)
    return o, l1, l2, lp


def differences(scene, o, l1, l2):
    """(steps, odem vs L1, floor or None, per-particle odem vs L1, per-particle floor or None)
    on the output steps all runs have."""
    steps, diff, per_o = compare(o, l1, scene)
    if l2 is None:
        return steps, diff, None, per_o, None
    fsteps, floor, per_f = compare(l2, l1, scene)
    both = np.intersect1d(steps, fsteps)
    keep, keep_f = np.isin(steps, both), np.isin(fsteps, both)
    diff = {k: v[keep] for k, v in diff.items()}
    floor = {k: v[keep_f] for k, v in floor.items()}
    per_o = {g: {q: a[keep] for q, a in d.items()} for g, d in per_o.items()}
    per_f = {g: {q: a[keep_f] for q, a in d.items()} for g, d in per_f.items()}
    return both, diff, floor, per_o, per_f


def perturbed_floor(scene, steps, l1, lp):
    """LIGGGHTS perturbed against L1 on `steps` (None without --perturb)."""
    if lp is None:
        return None
    psteps, floor, _ = compare(lp, l1, scene)
    keep = np.isin(psteps, steps)
    if not np.array_equal(psteps[keep], steps):
        raise RuntimeError("the perturbed LIGGGHTS run lacks output steps")
    return {k: v[keep] for k, v in floor.items()}


def print_timing(scene, o, l1, l2):
    text = (f"   time, whole run (stepping alone): odem {o.wall_seconds:.1f} s "
            f"({o.loop_seconds:.2f} s), LIGGGHTS 1 rank {l1.wall_seconds:.1f} s "
            f"({l1.loop_seconds:.2f} s)")
    if l2 is not None:
        text += f", 2 ranks {l2.wall_seconds:.1f} s ({l2.loop_seconds:.2f} s)"
    print(text)
    if scene.projectile >= 0:
        print(f"   odem's bed KE is total minus projectile: round-off ~{o.bed_error:.1e} J "
              "absolute (a relative 'bed KE_t' difference below that over the bed KE is noise)")


def energies(s, scene):
    out = {"steps": s.steps.tolist(), "KE_t": s.ke_t.tolist(), "KE_r": s.ke_r.tolist()}
    if scene.projectile >= 0:
        out.update(bed_KE_t=s.bed_t.tolist(), bed_KE_r=s.bed_r.tolist())
    return out


def scene_record(name, scene, scene_dir, args, paths, runs, diffs):
    """The JSON record of one scene's comparison."""
    (o, l1, l2), (steps, diff, floor, per_o, per_f) = runs, diffs
    per_particle = (lambda per: {str(g): jsonable(d) for g, d in per.items()} if per else None)
    return {
        "scene": name, "description": scene.description, "rolling": scene.rolling, "normal": scene.normal,
        "steps": scene.steps, "every": scene.every, "dt": scene.dt, "skin": scene.skin,
        "particles": scene.count(), "track": scene.track, "odem_set": args.odem_set,
        "odem": paths[0], "liggghts": paths[1], "folder": str(scene_dir.resolve()),
        "wall_seconds": {"odem": o.wall_seconds, "liggghts_np1": l1.wall_seconds,
                         "liggghts_np2": l2.wall_seconds if l2 else None},
        "loop_seconds": {"odem": o.loop_seconds, "liggghts_np1": l1.loop_seconds,
                         "liggghts_np2": l2.loop_seconds if l2 else None},
        "output_steps": steps.tolist(),
        "odem_bed_ke_roundoff_J": o.bed_error if scene.projectile >= 0 else None,
        "odem_vs_l1": jsonable(diff),
        "odem_vs_l1_running_max": {k: running_max(v) for k, v in diff.items()},
        "floor_l2_vs_l1": jsonable(floor) if floor else None,
        "floor_running_max": {k: running_max(v) for k, v in floor.items()} if floor else None,
        "per_particle_odem_vs_l1": per_particle(per_o),
        "per_particle_floor": per_particle(per_f),
        "values": {"odem": energies(o, scene), "liggghts_np1": energies(l1, scene)},
    }


def main():
    args = parse_args()
    if args.list:
        for name in SCENES:
            print(f"{name:18s} {SCENE_SUMMARY[name]}")
        return 0
    paths = check_executables(args)
    if NEEDS_BED & set(args.names) and not Path(args.bed).is_file():
        load_bed(args.bed)   # stops with its message before anything is written
    work = Path(args.work) if args.work else Path(tempfile.mkdtemp(prefix="odem_liggghts_"))
    work.mkdir(parents=True, exist_ok=True)
    print(f"work folder: {work.resolve()}")
    results, status = {}, 0
    for name in args.names:
        scene, scene_dir, tag = prepare_scene(name, args, work)
        if args.inputs_only:
            print(f"   inputs: {scene_dir}")
            continue
        try:
            runs = run_all(scene, scene_dir, args, *paths)
        except RuntimeError as e:
            print(f"   FAILED: {e}")
            status = 1
            continue
        o, l1, l2, lp = runs
        diffs = differences(scene, o, l1, l2)
        perturbed = perturbed_floor(scene, diffs[0], l1, lp)
        print_timing(scene, o, l1, l2)
        floors = [(label, f) for label, f in
                  (("LIGGGHTS 2 ranks", diffs[2]),
                   (f"LIGGGHTS 1 rank, v x (1 + {args.perturb:g})", perturbed)) if f is not None]
        report(scene, diffs[0], diffs[1], floors, args.markdown, scene.print_steps)
        results[tag] = scene_record(name, scene, scene_dir, args, paths, (o, l1, l2), diffs)
        if perturbed is not None:
            results[tag]["floor_perturbed_vs_l1"] = jsonable(perturbed)
            results[tag]["perturb"] = args.perturb
    if results:
        out = work / "compare.json"
        existing = json.loads(out.read_text()) if out.exists() else {}
        existing.update(results)
        out.write_text(json.dumps(existing, indent=1))
        print(f"\nJSON: {out.resolve()}")
    return status


if __name__ == "__main__":
    sys.exit(main())
