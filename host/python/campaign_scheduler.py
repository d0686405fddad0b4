"""Running the odem processes of a crater campaign (host/python/crater_campaign.py): finding
the odem binary, starting each run in its own process group with its log, at most `jobs` at a
time (one while a [prepare] bed is being made), passing SIGINT / SIGTERM on once to each child
(odem checkpoints and exits with 130), and the result of each run."""
import os
import shlex
import shutil
import signal
import subprocess
import time

from campaign_file import CampaignError, is_number, say, summary_with_crater

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))  # host/python/ -> the repository


def find_odem(given):
    if given:
        path = given if os.sep in given else (shutil.which(given) or given)
        if not (os.path.isfile(path) and os.access(path, os.X_OK)):
            raise CampaignError("--odem %s: not an executable file" % given)
        return os.path.abspath(path)
    beside = (os.path.join(HERE, "..", "..", "..", "bin", "odem"),  # installed: <prefix>/share/odem/python
              os.path.join(HERE, "..", "..", "..", "odem"),         # the build folder's copy
              os.path.join(REPO, "build", "none", "odem"))          # the source tree
    for built in beside:
        if os.path.isfile(built) and os.access(built, os.X_OK):
            return os.path.abspath(built)
    found = shutil.which("odem")
    if found:
        return found
    raise CampaignError("odem not found: build it (cmake --build build/none) or give --odem PATH")


def log_tail(path, lines=15):
    try:
        with open(path, errors="replace") as f:
            text = f.read().splitlines()
    except OSError:
        return "    (no log)"
    return "\n".join("    " + line for line in text[-lines:])


def checkpoint_step(run_dir):
    """The step of run_dir/checkpoint.h5, when h5py can tell (for the messages only)."""
    try:
        import h5py
        with h5py.File(os.path.join(run_dir, "checkpoint.h5"), "r") as f:
            return int(f.attrs["step"])
    except Exception:  # no h5py, or another layout: the message goes without the step
        return None


class Scheduler:
    def __init__(self, campaign, odem, jobs, env):
        self.campaign = campaign
        self.odem = odem
        self.jobs = jobs
        self.env = env
        self.running = []  # (run, Popen, log file)
        self.interrupted = 0

    def on_signal(self, signum, frame):
        if not self.interrupted:
            say("%s: stopping; the running odem processes write their checkpoints"
                % signal.Signals(signum).name)
        self.interrupted = signum
        self.forward()

    def forward(self):
        """One SIGINT to each running odem not yet sent one: it checkpoints and exits with 130."""
        for run, proc, _ in self.running:
            if proc.poll() is None and not getattr(proc, "signalled", False):
                proc.signalled = True
                try:
                    proc.send_signal(signal.SIGINT)
                except ProcessLookupError:
                    pass

    def start(self, run, action):
        os.makedirs(run.dir, exist_ok=True)
        cmd = run.command(self.odem)
        log_path = os.path.join(run.dir, "odem.log")
        log = open(log_path, "a")
        if action == "resume":
            step = checkpoint_step(run.dir)
            what = "resume from checkpoint.h5" + (" at step %d" % step if step is not None else "")
        else:
            what = "start from the beginning"
        log.write("# crater_campaign %s: %s\n# %s\n" % (time.strftime("%Y-%m-%d %H:%M:%S"), what,
                                                       shlex.join(cmd)))
        log.flush()
        say("%s %s: %s" % (action, run.name, what))
        # Own process group: a terminal's Ctrl-C reaches the campaign only, which passes one
        # SIGINT on to each child (odem checkpoints on the first).
        proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                env=self.env, process_group=0)
        self.running.append((run, proc, log))

    def finish(self, run, proc, log):
        log.close()
        rc = proc.returncode
        run.returncode = rc
        log_path = os.path.join(run.dir, "odem.log")
        if rc == 0 and summary_with_crater(run.dir) is not None:
            run.result = "done"
            s = summary_with_crater(run.dir)
            c = s["crater"]
            say("done %s: D_c = %s m, penetration %s m, broken bonds %s %%, %s steps"
                % (run.name, fmt(c.get("diameter")), fmt(c.get("penetration_depth")),
                   fmt(c.get("broken_bond_percent")), s.get("steps")))
        elif rc == 130 or (self.interrupted and rc in (-signal.SIGINT, -signal.SIGTERM)):
            run.result = "interrupted"
            if rc == 130:
                say("interrupted %s: checkpoint written; run the campaign again to resume it" % run.name)
            else:
                say("interrupted %s before its step loop (killed by signal %d); it starts again next time"
                    % (run.name, -rc))
        else:
            run.result = "failed"
            why = ("exit code %d" % rc) if rc >= 0 else ("killed by signal %d" % -rc)
            if rc == 0:
                why = "exit code 0 but no summary.json with a crater section"
            say("FAILED %s: %s; the end of %s:\n%s" % (run.name, why, log_path, log_tail(log_path)))

    def gated(self):
        """While a [prepare] bed is being made by a running job, start no other."""
        bed = self.campaign.bed_file
        return bed is not None and self.running and not os.path.exists(bed)

    def run_all(self, todo):
        pending = list(todo)
        while pending or self.running:
            while (pending and not self.interrupted and len(self.running) < self.jobs
                   and not self.gated()):
                run, action = pending.pop(0)
                self.start(run, action)
            if self.interrupted:  # also a run started while the signal came
                self.forward()
            time.sleep(0.05)
            still = []
            for item in self.running:
                if item[1].poll() is None:
                    still.append(item)
                else:
                    self.finish(*item)
            self.running = still
            if self.interrupted and pending:
                for run, _ in pending:
                    run.result = "not started"
                pending = []


def fmt(v):
    return "%.4g" % v if is_number(v) else "n/a"


def find_odem_quiet():
    try:
        return find_odem(None)
    except CampaignError:
        return "odem"
