"""The demo and bench scripts' one way to run Capsule and read its results.

    sys.path.insert(0, <repo>/demos); import capsule_runs as cr
    s = cr.run_scene(cr.SHEAR_SCENE, "out/x", {"flow.Ca_s": 0.3, "capsule.law": "skalak"})
    h = cr.read_history("out/x")          # list of dicts of floats

A run whose summary.json already says status "ok" is not run again (reuse=True), so a
study interrupted half-way resumes where it stopped. Every failure raises RunFailed with
the command, the exit code and the end of stderr. capsule_logged, for a run whose output
goes to a log file (or the terminal) as it runs, returns the exit code instead.
"""
import csv
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CAPSULE = os.environ.get("CAPSULE", os.path.join(ROOT, "build", "capsule"))
SHEAR_SCENE = os.path.join(ROOT, "demos", "shear_membrane", "scene.toml")


class RunFailed(RuntimeError):
    """A capsule command exited with a code the caller did not accept.

    cmd, code, stderr and stdout (the command's standard output, "" where it was not
    captured) are kept for a caller that reports them its own way.
    """

    def __init__(self, cmd, code, stderr, stdout=""):
        self.cmd, self.code, self.stderr, self.stdout = cmd, code, stderr, stdout
        super().__init__(f"{' '.join(cmd)}: exit {code}\n{stderr[-800:]}")


def toml_value(v):
    """A Python value as the TOML text of a --set (strings quoted, booleans lower case)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return json.dumps(v)  # a TOML basic string
    if isinstance(v, float):
        return repr(v)  # shortest round-trip form
    return str(v)


def set_args(settings):
    """["--set", "key=value", ...] for a dict (or a list of (key, value) pairs)."""
    items = settings.items() if isinstance(settings, dict) else settings or []
    out = []
    for k, v in items:
        out += ["--set", f"{k}={toml_value(v)}"]
    return out


def capsule(args, capsule_binary=None, ok_codes=(0,), env=None, threads=None, log=False):
    """Run `capsule ARGS`; returns the CompletedProcess (text output captured)."""
    cmd = [capsule_binary or CAPSULE] + [str(a) for a in args]
    e = dict(os.environ, **(env or {}))
    if threads is not None:
        e["OMP_NUM_THREADS"] = str(threads)
    if log:
        print("$", " ".join(cmd), flush=True)
    r = subprocess.run(cmd, capture_output=True, text=True, env=e)
    if r.returncode not in ok_codes:
        raise RunFailed(cmd, r.returncode, r.stderr, r.stdout)
    return r


def capsule_logged(args, log_path=None, capsule_binary=None, mode="a", env=None,
                   threads=None, cwd=None):
    """Run `capsule ARGS` with its output not captured; returns the exit code (any code).

    log_path: stdout and stderr both go to this file (opened with @p mode: "a" appends,
    "w" replaces), as the run goes; None: to this script's own stdout and stderr. For
    long runs whose output is a log to keep rather than a text to read; the caller
    judges the exit code (and reads the summary with read_summary or finished).
    """
    cmd = [capsule_binary or CAPSULE] + [str(a) for a in args]
    e = dict(os.environ, **(env or {}))
    if threads is not None:
        e["OMP_NUM_THREADS"] = str(threads)
    if log_path is None:
        return subprocess.call(cmd, env=e, cwd=cwd)
    with open(log_path, mode) as log:
        return subprocess.call(cmd, stdout=log, stderr=subprocess.STDOUT, env=e, cwd=cwd)


def read_summary(out):
    """OUT/summary.json as a dict, or None if there is none (or it is not whole)."""
    p = os.path.join(out, "summary.json")
    try:
        with open(p) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def finished(out, statuses=("ok",)):
    """The summary of a run in OUT that ended with one of @p statuses, else None."""
    s = read_summary(out)
    return s if s is not None and s.get("status") in statuses else None


def read_history(out):
    """OUT/history.csv as a list of rows (dicts of floats; non-numbers kept as text)."""
    rows = []
    with open(os.path.join(out, "history.csv")) as f:
        for r in csv.DictReader(f):
            row = {}
            for k, v in r.items():
                try:
                    row[k] = float(v)
                except (TypeError, ValueError):
                    row[k] = v
            rows.append(row)
    return rows


def run_scene(scene, out, settings=None, capsule_binary=None, extra=(), ok_codes=(0,),
              reuse=True, threads=None, env=None, log=False, command="run"):
    """`capsule run SCENE --out OUT --no-progress --set ...`, the summary as a dict.

    reuse: a run whose summary says "ok" is read, not run again. ok_codes: the exit
    codes accepted (3 = stopped as unstable, still a result for stability studies).
    """
    if reuse:
        s = finished(out)
        if s is not None:
            return s
    args = [command, scene, "--out", out, "--no-progress"] + set_args(settings) + list(extra)
    capsule(args, capsule_binary, ok_codes, env, threads, log)
    s = read_summary(out)
    if s is None:
        raise RunFailed([capsule_binary or CAPSULE] + args, 0, f"no summary.json in {out}")
    return s


def write_csv(path, rows):
    """Write a list of dicts as CSV (the keys of the first row as the header)."""
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()) if rows else ["empty"])
        w.writeheader()
        w.writerows(rows)


def die(msg):
    """Exit the script with a message on stderr (exit 1)."""
    print(msg, file=sys.stderr)
    sys.exit(1)
