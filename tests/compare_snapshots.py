"""Compares the final snapshots of two run directories; exits 1 unless they agree to round-off.

Positions are compared relative to the grain radius, velocities relative to the largest speed,
angular velocities relative to the largest spin. Tolerance: 1e-9 (the builds differ only in
compiler and execution path; a missing host<->device copy or a race shows up as O(1) errors).
"""
import glob
import sys

import h5py
import numpy as np

TOLERANCE = 1e-9


def final_state(run_dir):
    path = sorted(glob.glob(f"{run_dir}/snapshot_*.h5"))[-1]
    with h5py.File(path, "r") as f:
        p = f["particles"]
        state = {k: p[k][()] for k in ("id", "position", "velocity", "angular_velocity", "radius")}
        state["broken_step"] = f["bonds/broken_step"][()] if "bonds" in f else np.zeros(0)
        return state


def main(a_dir, b_dir):
    a, b = final_state(a_dir), final_state(b_dir)
    if not np.array_equal(a["id"], b["id"]):
        print("compare: particle ids differ")
        return 1
    if not np.array_equal(a["broken_step"], b["broken_step"]):
        print("compare: the bonds broke at different steps")
        return 1
    print(f"compare: bonds: {np.count_nonzero(a['broken_step'] >= 0)} of {len(a['broken_step'])} "
          "broke, at the same steps in both")
    scale_x = a["radius"][:, None]
    scale_v = max(np.abs(a["velocity"]).max(), 1e-300)
    scale_w = max(np.abs(a["angular_velocity"]).max(), 1e-300)
    errors = {
        "position": np.abs(a["position"] - b["position"]) / scale_x,
        "velocity": np.abs(a["velocity"] - b["velocity"]) / scale_v,
        "angular_velocity": np.abs(a["angular_velocity"] - b["angular_velocity"]) / scale_w,
    }
    worst = 0.0
    for name, e in errors.items():
        print(f"compare: {name}: max relative difference {e.max():.3e} over {len(a['id'])} particles")
        worst = max(worst, e.max())
    if not np.isfinite(worst) or worst > TOLERANCE:
        print(f"compare: FAILED (tolerance {TOLERANCE})")
        return 1
    print("compare: the two builds agree")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2]))
