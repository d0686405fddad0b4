"""Running odem and LIGGGHTS for perf/liggghts/compare.py (one thread or rank per process, one
process after the other) and reading their outputs into Series: per output step the kinetic
energies and the tracked particles' x, v, w."""
import json
import math
import os
import shutil
import subprocess
import time
from dataclasses import dataclass

import numpy as np

def run_logged(command, cwd, env, log_name):
    t0 = time.monotonic()
    with open(cwd / f"{log_name}.stdout", "w") as out, open(cwd / f"{log_name}.stderr", "w") as err:
        rc = subprocess.call(command, cwd=cwd, env=env, stdout=out, stderr=err)
    return rc, time.monotonic() - t0


def one_thread_env():
    return dict(os.environ, OMP_NUM_THREADS="1", OMP_PROC_BIND="false")


def run_odem(odem, scene_dir, sets):
    folder = scene_dir / "odem"
    command = [str(odem), "run", "case.toml", "--out", "out", "--quiet"]
    for s in sets:
        command += ["--set", s]
    (folder / "command.txt").write_text(" ".join(command) + "\n")
    rc, wall = run_logged(command, folder, one_thread_env(), "odem")
    if rc != 0:
        err = (folder / "odem.stderr").read_text().strip()
        raise RuntimeError(f"odem exited with {rc} in {folder}:\n{err}")
    return folder / "out", wall


def run_liggghts(liggghts, mpirun, scene_dir, ranks, inputs="liggghts", name=None):
    """LIGGGHTS on `ranks` ranks with the inputs of scene_dir/inputs, in scene_dir/name (default
    liggghts_npRANKS); returns (folder, wall seconds)."""
    folder = scene_dir / (name or f"liggghts_np{ranks}")
    folder.mkdir(exist_ok=True)
    for file in ("in.liggghts", "data.liggghts"):
        shutil.copyfile(scene_dir / inputs / file, folder / file)
    command = [mpirun]
    if os.geteuid() == 0:
        command.append("--allow-run-as-root")
    command += ["--oversubscribe", "--bind-to", "none", "-np", str(ranks), str(liggghts),
                "-in", "in.liggghts", "-log", "log.liggghts", "-echo", "none"]
    (folder / "command.txt").write_text(" ".join(command) + "\n")
    rc, wall = run_logged(command, folder, one_thread_env(), "liggghts")
    if rc != 0:
        tail = "\n".join(((folder / "liggghts.stdout").read_text().splitlines() +
                          (folder / "liggghts.stderr").read_text().splitlines())[-15:])
        raise RuntimeError(f"LIGGGHTS ({ranks} ranks) exited with {rc} in {folder}:\n{tail}")
    return folder, wall


# ----------------------------------------------------------------------------------------------
# Reading the outputs: per code, {step: values}

@dataclass
class Series:
    steps: np.ndarray        # output steps
    ke_t: np.ndarray
    ke_r: np.ndarray
    bed_t: np.ndarray = None   # bed-only energies (scenes with a projectile)
    bed_r: np.ndarray = None
    x: dict = None           # odem id -> (n_steps, 3)
    v: dict = None
    w: dict = None
    bed_error: float = 0.0   # odem: absolute round-off of the bed-only KE by subtraction (J)
    wall_seconds: float = 0.0
    loop_seconds: float = float("nan")   # the stepping alone (odem summary / LIGGGHTS Loop time)


def read_odem(out, scene):
    series = np.genfromtxt(out / "series.csv", delimiter=",", names=True)
    steps = series["step"].astype(np.int64)
    ts = np.genfromtxt(out / "timeseries.csv", delimiter=",", names=True)
    x, v, w = {}, {}, {}
    for gid in scene.tracked_ids():
        rows = ts[ts["id"] == gid]
        if not np.array_equal(rows["step"].astype(np.int64), steps):
            raise RuntimeError(f"odem timeseries.csv: id {gid} not at every series step")
        x[gid] = np.column_stack([rows["x"], rows["y"], rows["z"]])
        v[gid] = np.column_stack([rows["vx"], rows["vy"], rows["vz"]])
        w[gid] = np.column_stack([rows["wx"], rows["wy"], rows["wz"]])
    s = Series(steps, series["kinetic_translational"], series["kinetic_rotational"], x=x, v=v, w=w)
    if scene.projectile >= 0:
        p = scene.projectile
        _, _, r, _, _ = scene.particle(p)
        rho = scene.material(scene.particle(p)[0]).density
        m = rho * 4.0 / 3.0 * math.pi * r ** 3
        s.bed_t = s.ke_t - 0.5 * m * np.sum(v[p] ** 2, axis=1)
        s.bed_r = s.ke_r - 0.5 * (0.4 * m * r * r) * np.sum(w[p] ** 2, axis=1)
        # the subtraction loses ~2 ulp of the total: an absolute error of about this (J)
        s.bed_error = 4.4e-16 * float(np.max(np.abs(s.ke_t)))
    summary = json.loads((out / "summary.json").read_text())
    s.loop_seconds = float(summary.get("wall_seconds", float("nan")))
    return s


def read_liggghts(folder, scene):
    """Thermo rows of log.liggghts (all-numeric lines with the expected field count between the
    header and 'Loop time') and the blocks of dump.track."""
    nfields = 4 + (2 if scene.projectile >= 0 else 0)
    rows, loop, in_run = {}, float("nan"), False
    for line in (folder / "log.liggghts").read_text().splitlines():
        words = line.split()
        if words[:2] == ["Step", "Atoms"]:
            in_run = True
            continue
        if line.startswith("Loop time"):
            in_run = False
            loop = float(words[3])
            continue
        if in_run and len(words) == nfields:
            try:
                vals = [float(t) for t in words]
            except ValueError:
                continue
            rows[int(vals[0])] = vals
    if not rows:
        raise RuntimeError(f"no thermo rows in {folder / 'log.liggghts'}")
    steps = np.array(sorted(rows), dtype=np.int64)
    table = np.array([rows[s] for s in steps])
    lost = scene.count() - int(table[:, 1].min())
    if lost:
        print(f"   WARNING: LIGGGHTS in {folder.name} lost {lost} atoms (outside the box)")
    s = Series(steps, table[:, 2], table[:, 3])
    if scene.projectile >= 0:
        s.bed_t, s.bed_r = table[:, 4], table[:, 5]
    # dump.track: ITEM: TIMESTEP / n / ITEM: NUMBER OF ATOMS / n / ITEM: BOX BOUNDS (3 lines) /
    # ITEM: ATOMS id x y z vx vy vz omegax omegay omegaz / n rows (any order)
    lines = (folder / "dump.track").read_text().splitlines()
    dump, i = {}, 0
    while i < len(lines):
        if lines[i].startswith("ITEM: TIMESTEP"):
            step = int(lines[i + 1])
            n = int(lines[i + 3])
            block = {}
            for row in lines[i + 9:i + 9 + n]:
                vals = row.split()
                block[int(vals[0]) - 1] = np.array([float(t) for t in vals[1:]])
            dump[step] = block
            i += 9 + n
        else:
            i += 1
    x, v, w = {}, {}, {}
    for gid in scene.tracked_ids():
        data = np.array([dump[st][gid] for st in steps])
        x[gid], v[gid], w[gid] = data[:, 0:3], data[:, 3:6], data[:, 6:9]
    s.x, s.v, s.w = x, v, w
    s.loop_seconds = loop
    return s


