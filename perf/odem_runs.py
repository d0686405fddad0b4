"""Running odem from the perf/ scripts (dt_sweep.py, stress.py): one run with its outputs, and
the time-step limit odem predicts for a case."""
import csv
import json
import math
import os
import re
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def default_odem():
    return str(ROOT / "build" / "none" / "odem")


def set_args(sets):
    """{key: TOML value text} -> ['--set', 'key=value', ...]."""
    return [a for k, v in sets.items() for a in ("--set", f"{k}={v}")]


def toml_vector(v):
    return "[" + ", ".join(repr(float(x)) for x in v) + "]"


@dataclass
class Run:
    exit_code: int
    stderr: str
    elapsed: float                     # seconds, the whole process
    out: Path
    summary: dict = field(default_factory=dict)  # summary.json, empty when the run stopped

    def guard_message(self):
        """The message of a run guard (exit 3) or of an error, else ''."""
        for line in self.stderr.splitlines():
            for tag in ("odem: run stopped: ", "odem: error: ", "odem: internal error: "):
                if line.startswith(tag):
                    return line[len(tag):]
        return ""

    def warned_dt(self):
        return "warning: simulation.dt" in self.stderr


def run(odem, case, out, sets, strict=False, threads=None, reuse=False):
    """odem run CASE --out OUT [--strict] --set ... (OMP_NUM_THREADS=threads when given); never
    raises on a failing run, and exits when odem cannot be started. A finished run records its
    command in OUT/command.json; with `reuse`, a finished run of the same command in OUT is
    returned instead of running again. OUT is resolved first: a run reached through a linked
    folder is the same run (its command the same), not one to run again over it."""
    command = [odem, "run", str(case), "--out", str(Path(out).resolve())] + set_args(sets)
    if strict:
        command.append("--strict")
    env = dict(os.environ, **({"OMP_NUM_THREADS": str(threads)} if threads else {}))
    record = {"command": command, "threads": threads}
    summary_file, record_file = Path(out) / "summary.json", Path(out) / "command.json"
    if reuse and summary_file.exists() and record_file.exists() and \
            json.loads(record_file.read_text()) == record:
        summary = json.loads(summary_file.read_text())
        return Run(0, "", summary["wall_seconds"], Path(out), summary)
    start = time.monotonic()
    try:
        p = subprocess.run(command, capture_output=True, text=True, env=env)
    except (FileNotFoundError, PermissionError) as e:
        raise SystemExit(f"{odem}: cannot run it ({e.strerror}); build odem or give its path") from None
    elapsed = time.monotonic() - start
    summary = json.loads(summary_file.read_text()) if p.returncode == 0 and summary_file.exists() else {}
    if summary:
        record_file.write_text(json.dumps(record))
    return Run(p.returncode, p.stderr, elapsed, Path(out), summary)


def dt_limit(odem, case, sets, scratch):
    """odem's recommended largest dt for the case (host/engine/timestep_check.h) and what sets it: the
    --strict refusal of dt = 1 s prints it to 3 digits, then bisection between refused and
    accepted one-step --strict runs pins it to 1e-6. Exits with odem's message when odem
    refuses the case for another reason (a bad --set key, say)."""
    def accepted(dt):
        probe = run(odem, case, scratch, {**sets, "simulation.dt": repr(dt),
                                          "simulation.steps": "1"}, strict=True, threads=1)
        if probe.exit_code not in (0, 2):
            raise SystemExit(f"{case}: the one-step probe failed (exit {probe.exit_code}):\n"
                               + probe.stderr.strip())
        return probe.exit_code == 0, probe.stderr

    ok, stderr = accepted(1.0)
    m = re.search(r"recommended maximum (\S+) s \((.*)\) \(strict mode\)", stderr)
    if ok or not m:
        raise SystemExit(f"{case}: no time-step limit from odem:\n" + stderr.strip())
    lo, hi = float(m.group(1)) * (1 - 1e-2), float(m.group(1)) * (1 + 1e-2)
    while hi - lo > 1e-6 * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if accepted(mid)[0] else (lo, mid)
    return lo, m.group(2)


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def finite_csv(path):
    """True when every number of the CSV file is finite (a missing file counts as finite)."""
    if not Path(path).exists():
        return True
    with open(path) as f:
        next(f, None)
        return all(math.isfinite(float(x)) for line in f for x in line.strip().split(",") if x)
