"""The campaign file of host/python/crater_campaign.py (cases/README.md, "Crater campaigns"):
its keys and their checks, the runs of its [[matrix]] tables (every combination of bond
strength, drop height and spin, V_p = sqrt(2 g h)), the names of the run folders, the odem
command of each run and whether it is done, to resume or to start."""
import difflib
import json
import math
import os
import tomllib
from decimal import Decimal

TOP_KEYS = ("case", "out", "checkpoint_every", "figures", "gravity", "matrix")
MATRIX_KEYS = ("tensile_strength", "drop_height", "spin_energy_ratio")


class CampaignError(Exception):
    """A problem with the campaign file or the command line: exit status 2."""


def say(msg):
    print("crater_campaign: " + msg, flush=True)


# ---------------------------------------------------------------------------------------------
# The campaign file


def number_text(x):
    """Shortest text of x that reads back as x, compact and filesystem-safe: 1e7, 5e7, 1e32, 0.1,
    2, 0.3, 2.5e-5 (fixed notation for 1e-3 <= |x| < 1e4, else mantissa e exponent)."""
    if x == 0:
        return "0"
    d = Decimal(repr(float(x))).normalize()
    sign, digits, _ = d.as_tuple()
    adjusted = d.adjusted()
    if -3 <= adjusted < 4:
        text = format(d, "f")
    else:
        mantissa = str(digits[0]) + ("." + "".join(map(str, digits[1:])) if len(digits) > 1 else "")
        text = "%se%d" % (mantissa, adjusted)
    return ("-" if sign else "") + text


def toml_number(x):
    """x as a TOML float (repr round-trips: 10000000.0, 1e+32, -1.4007141035914503)."""
    return repr(float(x))


def unknown_key_message(where, key, allowed):
    close = difflib.get_close_matches(key, allowed, n=1)
    hint = "; did you mean '%s'?" % close[0] if close else ""
    return "%s%s: unknown key%s (allowed: %s)" % (where, key, hint, ", ".join(allowed))


def shown(v):
    """A value as the campaign file writes it."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(shown(x) for x in v) + "]"
    return repr(v)


def is_number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)


class Run:
    def __init__(self, campaign, tensile_strength, drop_height, spin_energy_ratio):
        self.tensile_strength = float(tensile_strength)
        self.drop_height = float(drop_height)
        self.spin_energy_ratio = float(spin_energy_ratio)
        self.speed = math.sqrt(2.0 * campaign.gravity * self.drop_height)
        self.name = "s%s_h%s_k%s" % (number_text(self.tensile_strength), number_text(self.drop_height),
                                     number_text(self.spin_energy_ratio))
        self.dir = os.path.join(campaign.out, self.name)
        self.campaign = campaign
        self.result = None  # "skipped", "done", "failed", "interrupted"
        self.returncode = None

    def state(self):
        """'skip' (done: summary.json with a crater section), 'resume' (checkpoint.h5), 'start'."""
        if summary_with_crater(self.dir) is not None:
            return "skip"
        if os.path.isfile(os.path.join(self.dir, "checkpoint.h5")):
            return "resume"
        return "start"

    def overrides(self):
        c = self.campaign
        s = [
            "bond.tensile_strength=" + toml_number(self.tensile_strength),
            "bond.shear_strength=" + toml_number(self.tensile_strength),
            "agglomerate.0.velocity=[0.0, 0.0, %s]" % toml_number(-self.speed),
            "agglomerate.0.spin_energy_ratio=" + toml_number(self.spin_energy_ratio),
            "analysis.figures=" + ("true" if c.figures else "false"),
        ]
        if c.checkpoint_every > 0:
            if c.case_has_output:
                s.append("output.checkpoint_every=" + toml_number(c.checkpoint_every))
            else:  # --set may add a key to an existing table only: add the table
                s.append("output={checkpoint_every = %s}" % toml_number(c.checkpoint_every))
        return s

    def command(self, odem):
        cmd = [odem, "run", self.campaign.case, "--out", self.dir, "--quiet", "--resume"]
        for o in self.overrides():
            cmd += ["--set", o]
        return cmd


def read_toml(path, label):
    """The campaign file's table (CampaignError naming `label` when it cannot be read)."""
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except FileNotFoundError:
        raise CampaignError("%s: no such campaign file" % label)
    except OSError as e:
        raise CampaignError("%s: cannot read: %s" % (label, e.strerror))
    except tomllib.TOMLDecodeError as e:
        raise CampaignError("%s: TOML syntax error: %s" % (label, e))


def top_level_value(data, pre, key, kind, default, check=None, must=""):
    """data[key] checked to be of `kind` ("number", str or bool) and to pass `check`; `default`
    when absent (None: the key is required)."""
    if key not in data:
        if default is None:
            raise CampaignError("%s%s: missing (required)" % (pre, key))
        return default
    v = data[key]
    ok = is_number(v) if kind == "number" else isinstance(v, kind)
    if not ok:
        what = {"number": "a number", str: "a string", bool: "true or false"}[kind]
        raise CampaignError("%s%s = %s: must be %s" % (pre, key, shown(v), what))
    if check and not check(v):
        raise CampaignError("%s%s = %s: must be %s" % (pre, key, shown(v), must))
    return v


MATRIX_CHECKS = {
    "tensile_strength": (lambda v: v > 0, "> 0 (1e32 = never breaks)"),
    "drop_height": (lambda v: v > 0, "> 0"),
    "spin_energy_ratio": (lambda v: v >= 0, ">= 0"),
}


def matrix_lists(m, where):
    """The three lists of one [[matrix]] table (a bare number is a list of one), checked."""
    for key in m:
        if key not in MATRIX_KEYS:
            raise CampaignError(unknown_key_message(where, key, MATRIX_KEYS))
    lists = {}
    for key in MATRIX_KEYS:
        if key not in m:
            raise CampaignError("%s%s: missing (a list of numbers)" % (where, key))
        v = m[key]
        if is_number(v):
            v = [v]
        if not isinstance(v, list):
            raise CampaignError("%s%s = %s: must be a list of numbers" % (where, key, shown(v)))
        if not v:
            raise CampaignError("%s%s = []: must not be empty" % (where, key))
        check, must = MATRIX_CHECKS[key]
        for j, x in enumerate(v):
            if not is_number(x) or not math.isfinite(x) or not check(x):
                raise CampaignError("%s%s[%d] = %s: must be a finite number %s" % (where, key, j, shown(x), must))
        lists[key] = v
    return lists


class Campaign:
    def __init__(self, path):
        self.path = os.path.abspath(path)
        base = os.path.dirname(self.path)
        label = path
        data = read_toml(self.path, label)
        pre = label + ": "

        for key in data:
            if key not in TOP_KEYS:
                raise CampaignError(unknown_key_message(pre, key, TOP_KEYS))

        def get(key, kind, default, check=None, must=""):
            return top_level_value(data, pre, key, kind, default, check, must)

        case = get("case", str, None, lambda v: v != "", "a file name")
        self.case = os.path.normpath(os.path.join(base, case))
        out = get("out", str, "runs", lambda v: v != "", "a folder name")
        self.out = os.path.normpath(os.path.join(base, out))
        self.checkpoint_every = float(get("checkpoint_every", "number", 0.0,
                                          lambda v: math.isfinite(v) and v >= 0, ">= 0 (0 = none)"))
        self.figures = get("figures", bool, False)
        self.gravity = float(get("gravity", "number", 9.81, lambda v: math.isfinite(v) and v > 0, "> 0"))

        matrices = data.get("matrix")
        if matrices is None:
            raise CampaignError("%smatrix: missing (at least one [[matrix]] table)" % pre)
        if not isinstance(matrices, list) or not matrices or not all(isinstance(m, dict) for m in matrices):
            raise CampaignError("%smatrix: must be one or more [[matrix]] tables" % pre)

        self.runs = []
        seen = {}
        for i, m in enumerate(matrices):
            lists = matrix_lists(m, "%smatrix[%d]." % (pre, i))
            for s in lists["tensile_strength"]:
                for h in lists["drop_height"]:
                    for k in lists["spin_energy_ratio"]:
                        run = Run(self, s, h, k)
                        if run.name in seen:  # the same run in another matrix: run once
                            continue
                        seen[run.name] = run
                        self.runs.append(run)

        self.check_case(label)

    def check_case(self, label):
        """The case must exist and be an impact case with crater analysis."""
        shown = os.path.relpath(self.case)
        if not os.path.isfile(self.case):
            raise CampaignError("%s: case = %s: no such file" % (label, shown))
        try:
            with open(self.case, "rb") as f:
                case = tomllib.load(f)
        except (OSError, tomllib.TOMLDecodeError) as e:
            raise CampaignError("%s: case = %s: cannot read it: %s" % (label, shown, e))
        aggl = case.get("agglomerate")
        if not isinstance(aggl, list) or not aggl:
            raise CampaignError("%s: case = %s: has no [[agglomerate]] (the projectile)" % (label, shown))
        if not isinstance(case.get("bond"), dict):
            raise CampaignError("%s: case = %s: has no [bond] table" % (label, shown))
        analysis = case.get("analysis")
        if not isinstance(analysis, dict) or analysis.get("crater") is not True:
            raise CampaignError("%s: case = %s: needs [analysis] crater = true" % (label, shown))
        self.case_has_output = isinstance(case.get("output"), dict)
        g = case.get("simulation", {}).get("gravity", [0.0, 0.0, -9.81])
        try:
            g_case = math.sqrt(sum(float(c) ** 2 for c in g))
        except (TypeError, ValueError):
            g_case = self.gravity
        if abs(g_case - self.gravity) > 1e-9 * self.gravity:
            say("warning: the case's |gravity| is %g m/s^2, the campaign's gravity %g: V_p = sqrt(2 g h) "
                "uses %g, summary.json's drop_height the case's" % (g_case, self.gravity, self.gravity))
        # [prepare] caches a bed the runs share: several jobs must not prepare it at once.
        prepare = case.get("prepare")
        self.bed_file = None
        if isinstance(prepare, dict) and isinstance(prepare.get("bed_file"), str):
            self.bed_file = os.path.join(os.path.dirname(self.case), prepare["bed_file"])


def summary_with_crater(run_dir):
    try:
        with open(os.path.join(run_dir, "summary.json")) as f:
            summary = json.load(f)
    except (OSError, ValueError):
        return None
    if isinstance(summary, dict) and isinstance(summary.get("crater"), dict):
        return summary
    return None
