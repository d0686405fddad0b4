"""A run folder as host/python/crater_figures.py reads it: the last (and first) snapshot_*.h5
(host/io/snapshot.h layout), summary.json's "crater" section, and the crater analysis outputs in
RUN_DIR/crater/ or RUN_DIR/ (host/analysis/crater_analysis.h); without them the topography maps
and the projectile grains' positions are computed here from the snapshot with the same
definitions (cases/README.md, "Crater analysis") about the nominal centre."""
import glob
import json
import math
import os
import sys

import numpy as np

PROJECTILE_FLAG = 1


def note(msg):
    print("crater_figures: " + msg, file=sys.stderr)


# ---------------------------------------------------------------------------------------------
# Reading a run


def last_snapshot(run_dir):
    files = sorted(glob.glob(os.path.join(run_dir, "snapshot_*.h5")))
    return files[-1] if files else None


def first_snapshot(run_dir):
    files = sorted(glob.glob(os.path.join(run_dir, "snapshot_*.h5")))
    return files[0] if len(files) > 1 else None


def read_snapshot(path):
    import h5py

    with h5py.File(path, "r") as f:
        p = f["particles"]
        pos = np.asarray(p["position"][...], dtype=float).reshape(-1, 3)
        rad = np.asarray(p["radius"][...], dtype=float)
        flags = np.asarray(p["flags"][...], dtype=np.int64) if "flags" in p else np.zeros(len(rad), np.int64)
        ids = np.asarray(p["id"][...], dtype=np.int64) if "id" in p else np.arange(len(rad))
        vel = (np.asarray(p["velocity"][...], dtype=float).reshape(-1, 3) if "velocity" in p
               else np.zeros_like(pos))
    return {"position": pos, "radius": rad, "flags": flags, "id": ids, "velocity": vel}


def read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def analysis_dir(run_dir):
    for d in (os.path.join(run_dir, "crater"), run_dir):
        if os.path.exists(os.path.join(d, "topography_with_projectile.csv")) or os.path.exists(
            os.path.join(d, "crater.json")
        ):
            return d
    return None


def read_csv(path):
    """A CSV with a header line as a dict of float columns (None if missing or empty)."""
    if not os.path.exists(path):
        return None
    with open(path) as f:
        header = f.readline().strip().split(",")
        if not f.read().strip():  # a header alone: no rows (e.g. no rim points)
            return {h: np.zeros(0) for h in header}
    try:
        data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    except ValueError:
        return None
    if data.size == 0:
        return {h: np.zeros(0) for h in header}
    return {h: data[:, k] for k, h in enumerate(header)}


def crater_section(run_dir):
    summary = read_json(os.path.join(run_dir, "summary.json")) or {}
    crater = summary.get("crater")
    if crater is None:
        d = analysis_dir(run_dir)
        if d:
            crater = read_json(os.path.join(d, "crater.json"))
    return summary, crater


def num(v):
    try:
        v = float(v)
    except (TypeError, ValueError):
        return math.nan
    return v


# ---------------------------------------------------------------------------------------------
# Maps computed here (the definitions of host/analysis/crater_analysis.h)


def grid_for(center, radius, cell):
    n = max(1, int(math.ceil(2 * radius / cell - 1e-9)))
    return center[0] - radius, center[1] - radius, n


RESTING_SPEED = 0.05  # m/s, as CraterAnalysisSpec::resting_speed


def topography(snap, center, radius, cell, surface_z, include_projectile):
    x0, y0, n = grid_for(center, radius, cell)
    pos, rad, flags = snap["position"], snap["radius"], snap["flags"]
    keep = np.ones(len(rad), bool) if include_projectile else (flags & PROJECTILE_FLAG) == 0
    flying = (np.linalg.norm(snap["velocity"], axis=1) > RESTING_SPEED) & ((flags & PROJECTILE_FLAG) == 0)
    keep &= ~flying  # bed grains still in flight (ejecta) are not the surface
    i = np.floor((pos[keep, 0] - x0) / cell).astype(np.int64)
    j = np.floor((pos[keep, 1] - y0) / cell).astype(np.int64)
    top = pos[keep, 2] + rad[keep]
    ok = (i >= 0) & (j >= 0) & (i < n) & (j < n)
    elev = np.full(n * n, -np.inf)
    np.maximum.at(elev, j[ok] * n + i[ok], top[ok])
    elev = elev.reshape(n, n)
    xc = x0 + (np.arange(n) + 0.5) * cell
    yc = y0 + (np.arange(n) + 0.5) * cell
    X, Y = np.meshgrid(xc, yc)
    inside = np.hypot(X - center[0], Y - center[1]) <= radius
    elev = np.where(inside & np.isfinite(elev), elev - surface_z, np.nan)
    return {"x": xc, "y": yc, "elevation": elev, "cell": cell}


def map_from_csv(table, cell):
    """A topography CSV (cell centres) back onto a grid."""
    if table is None or len(table["x"]) == 0:
        return None
    x0, y0 = float(table["x"].min()), float(table["y"].min())
    i = np.round((table["x"] - x0) / cell).astype(int)
    j = np.round((table["y"] - y0) / cell).astype(int)
    nx, ny = int(i.max()) + 1, int(j.max()) + 1
    elev = np.full((ny, nx), np.nan)
    elev[j, i] = table["elevation"]
    return {"x": x0 + np.arange(nx) * cell, "y": y0 + np.arange(ny) * cell, "elevation": elev, "cell": cell}


def sample(m, x, y):
    """Bilinear interpolation between cell centres, ignoring NaN corners."""
    cell = m["cell"]
    fx = (np.asarray(x) - m["x"][0]) / cell
    fy = (np.asarray(y) - m["y"][0]) / cell
    i0, j0 = np.floor(fx).astype(int), np.floor(fy).astype(int)
    wx, wy = fx - i0, fy - j0
    e = m["elevation"]
    ny, nx = e.shape
    s = np.zeros(np.shape(fx))
    w = np.zeros(np.shape(fx))
    for di in (0, 1):
        for dj in (0, 1):
            i, j = i0 + di, j0 + dj
            ok = (i >= 0) & (j >= 0) & (i < nx) & (j < ny)
            v = np.full(np.shape(fx), np.nan)
            v[ok] = e[j[ok], i[ok]]
            wk = (wx if di else 1 - wx) * (wy if dj else 1 - wy)
            good = ~np.isnan(v)
            s[good] += wk[good] * v[good]
            w[good] += wk[good]
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(w > 0, s / w, np.nan)


def surface_estimate(snap, center, radius, cell):
    m = topography(snap, center, radius, cell, 0.0, False)
    X, Y = np.meshgrid(m["x"], m["y"])
    sel = (np.hypot(X - center[0], Y - center[1]) <= 0.8 * radius) & ~np.isnan(m["elevation"])
    return float(np.median(m["elevation"][sel])) if sel.any() else None


# ---------------------------------------------------------------------------------------------
# One run


class Run:
    def __init__(self, run_dir):
        self.dir = run_dir
        self.name = os.path.basename(os.path.normpath(run_dir))
        self.summary, self.crater = crater_section(run_dir)
        self.crater = self.crater or {}
        self.adir = analysis_dir(run_dir)
        path = last_snapshot(run_dir)
        self.snap = read_snapshot(path) if path else None
        self.snapshot_file = path
        c = self.crater
        nominal = c.get("nominal_center") or [0.0, 0.0]
        self.nominal = (num(nominal[0]) if nominal[0] is not None else 0.0,
                        num(nominal[1]) if nominal[1] is not None else 0.0)
        center = c.get("center") or [None, None]
        self.center = (num(center[0]), num(center[1])) if center[0] is not None else self.nominal
        snap = self.snap
        if snap is not None and len(snap["radius"]):
            bed = (snap["flags"] & PROJECTILE_FLAG) == 0
            rad = snap["radius"][bed] if bed.any() else snap["radius"]
            pos = snap["position"]
            self.radius = num(c.get("container_radius"))
            if not self.radius > 0:
                self.radius = float(np.max(np.hypot(pos[:, 0] - self.nominal[0], pos[:, 1] - self.nominal[1])
                                           + snap["radius"]))
            self.cell = num(c.get("cell"))
            if not self.cell > 0:
                self.cell = 4.0 * float(np.mean(rad))
            self.surface_z = num(c.get("surface_z"))
            if math.isnan(self.surface_z):
                first = first_snapshot(run_dir)
                ref = read_snapshot(first) if first else snap
                est = surface_estimate(ref, self.nominal, self.radius, self.cell)
                if est is None:
                    self.surface_z = 0.0
                    note("%s: no crater analysis and no bed grains; elevations measured from z = 0" % self.name)
                else:
                    self.surface_z = est
                    note("%s: no crater analysis; undisturbed surface taken as z = %.6g m (median top of "
                         "the bed grains in the %s snapshot)" % (self.name, est, "first" if first else "last"))
        else:
            self.radius = num(c.get("container_radius"))
            self.cell = num(c.get("cell"))
            self.surface_z = num(c.get("surface_z"))

    def maps(self):
        cell = self.cell
        out = {}
        if self.adir:
            out["with"] = map_from_csv(read_csv(os.path.join(self.adir, "topography_with_projectile.csv")), cell)
            out["bed"] = map_from_csv(read_csv(os.path.join(self.adir, "topography_bed_only.csv")), cell)
        if self.snap is not None:
            if out.get("with") is None:
                out["with"] = topography(self.snap, self.nominal, self.radius, cell, self.surface_z, True)
            if out.get("bed") is None:
                out["bed"] = topography(self.snap, self.nominal, self.radius, cell, self.surface_z, False)
        return out

    def projectile_grains(self):
        if self.adir:
            t = read_csv(os.path.join(self.adir, "projectile_grains.csv"))
            if t is not None:
                return t
        if self.snap is None:
            return None
        s = self.snap
        p = (s["flags"] & PROJECTILE_FLAG) != 0
        pos = s["position"][p]
        dx, dy = pos[:, 0] - self.center[0], pos[:, 1] - self.center[1]
        return {"id": s["id"][p], "x": pos[:, 0], "y": pos[:, 1], "z": pos[:, 2], "radius": s["radius"][p],
                "r": np.hypot(dx, dy), "theta_deg": np.mod(np.degrees(np.arctan2(dy, dx)), 360.0),
                "depth": self.surface_z - pos[:, 2]}
