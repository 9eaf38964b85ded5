#!/usr/bin/python3
"""End-to-end checks of `capsule run`, one per ctest entry.

usage: cli_checks.py CAPSULE_BINARY CHECK_NAME
Each check runs the binary on a scene and compares with an independent reference
(cited in the check) or checks the behaviour a user relies on (errors, exit codes).
"""
import csv
import json
import math
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENE = os.path.join(ROOT, "demos", "shear_membrane", "scene.toml")
CAPSULE = None


def run(*args, scene=SCENE):
    cmd = [CAPSULE, "run", scene, "--no-progress", *args]
    r = subprocess.run(cmd, capture_output=True, text=True)
    print("$", " ".join(cmd), "->", r.returncode)
    print(r.stdout, r.stderr, sep="")
    return r


def sets(**kw):
    out = []
    for k, v in kw.items():
        out += ["--set", f"{k.replace('__', '.')}={v}"]
    return out


def history(d):
    with open(os.path.join(d, "history.csv")) as f:
        return list(csv.DictReader(f))


def summary(d):
    return json.load(open(os.path.join(d, "summary.json")))


def expect(cond, msg):
    if not cond:
        sys.exit("FAILED: " + msg)
    print("ok:", msg)


def check_small_deformation():
    """Hooke membrane, Ca_s = 0.01: steady D12 = (25/12) Ca_s (Eq. 29; Barthes-Biesel &
    Rallison 1981, J. Fluid Mech. 113, small-deformation theory, nu_s = 1/2) within 3 %,
    and the inclination theta -> pi/4."""
    with tempfile.TemporaryDirectory() as d:
        r = run("--out", d, *sets(flow__Ca_s=0.01, time__t_end=0.4, output__fields="false"))
        expect(r.returncode == 0, "run succeeds")
        s = summary(d)
        ref = 25 / 12 * 0.01
        err = abs(s["D12"] - ref) / ref
        expect(err < 0.03, f"D12 = {s['D12']:.5f} vs (25/12) Ca_s = {ref:.5f}: error {100*err:.2f} % < 3 %")
        expect(abs(s["theta_over_pi"] - 0.25) < 0.01,
               f"theta/pi = {s['theta_over_pi']:.4f} within 0.01 of 1/4")
        h = history(d)
        d_half = [float(x["D12"]) for x in h if abs(float(x["t"]) - 0.3) < 2e-4]
        expect(d_half and abs(d_half[0] - s["D12"]) < 1e-3 * ref,
               "steady: D12(0.3) and D12(0.4) agree to 0.1 %")


def check_volume_conservation():
    """Ca_s = 0.6, Hooke, icosphere:1280, default dt, to gamma_dot t = 4: the Stokeslet
    velocity is divergence free, so the enclosed volume may only drift by discretization
    error; measured 0.9 % at dt = 0.018 (first order in dt, see docs/membrane.md)."""
    with tempfile.TemporaryDirectory() as d:
        r = run("--out", d, *sets(output__fields="false"))
        expect(r.returncode == 0, "run succeeds")
        s = summary(d)
        expect(abs(s["volume_rel_change"]) < 0.015,
               f"volume change {100*s['volume_rel_change']:.3f} % < 1.5 %")
        vols = [float(x["volume"]) for x in history(d)]
        expect(all(math.isfinite(v) for v in vols), "history volumes finite")


def check_unstable_run():
    """dt far beyond Eq. 19: the run stops with exit code 3, says it went unstable,
    suggests a dt, and writes no NaN into history.csv or summary.json."""
    with tempfile.TemporaryDirectory() as d:
        r = run("--out", d, *sets(time__dt=0.2, time__t_end=4))
        expect(r.returncode == 3, "exit code 3")
        expect("unstable" in r.stdout and "Try time.dt" in r.stdout, "message says unstable and suggests dt")
        text = open(os.path.join(d, "history.csv")).read().lower()
        expect("nan" not in text and "inf" not in text, "no NaN/inf in history.csv")
        s = summary(d)
        expect(s["status"] == "unstable" and all(
            not isinstance(v, float) or math.isfinite(v) for v in s.values()),
            "summary.json: status unstable, finite values")
        expect(os.path.exists(os.path.join(d, "fields.xdmf")), "last good fields kept")


def check_bad_input():
    """Bad input fails with exit 1, names the key/file, and writes nothing."""
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "never")
        for args, needle in [(sets(flow__Ca=0.6), "flow.Ca"),
                             (sets(flow__Ca_s=-1), "flow.Ca_s"),
                             (sets(capsule__law="mooney"), "hooke"),
                             (sets(capsule__mesh="meshes/missing.msh"), "missing.msh"),
                             (sets(capsule__mesh="icosphere:1000"), "1280"),
                             (sets(capsule__law_parameters__D=1), "D")]:
            r = run("--out", out, *args)
            expect(r.returncode == 1, f"{args}: exit code 1")
            expect(needle in r.stderr, f"{args}: message names '{needle}'")
            expect(not os.path.exists(out), f"{args}: no output written")
        r = run(scene=os.path.join(d, "nope.toml"))
        expect(r.returncode == 1 and "nope.toml" in r.stderr, "missing scene named")


def check_laws_listed():
    """`capsule laws` lists the three laws of forms/laws/."""
    r = subprocess.run([CAPSULE, "laws"], capture_output=True, text=True)
    print(r.stdout)
    for law in ("hooke", "neo_hookean", "skalak"):
        expect(law in r.stdout, f"{law} listed")


def check_gmsh_scene():
    """A scene that names a .geo mesh runs (prolate spheroid, short run)."""
    with tempfile.TemporaryDirectory() as d:
        r = run("--out", d, *sets(capsule__mesh=os.path.join(ROOT, "meshes", "prolate.geo"),
                                  time__t_end=0.2, output__fields="false"))
        expect(r.returncode == 0, "run succeeds")
        s = summary(d)
        expect(abs(s["L1"] - 1.5) < 0.1, f"initial prolate shape: L1 = {s['L1']:.3f} ~ 1.5")


def check_small_deformation_fine():
    """As small_deformation on icosphere:5120 (validation): within 1.5 % of (25/12) Ca_s."""
    with tempfile.TemporaryDirectory() as d:
        r = run("--out", d, *sets(capsule__mesh="icosphere:5120", flow__Ca_s=0.01,
                                  time__t_end=0.3, output__fields="false"))
        expect(r.returncode == 0, "run succeeds")
        s = summary(d)
        ref = 25 / 12 * 0.01
        err = abs(s["D12"] - ref) / ref
        expect(err < 0.015, f"D12 = {s['D12']:.5f} vs {ref:.5f}: error {100*err:.2f} % < 1.5 %")
        expect(abs(s["theta_over_pi"] - 0.25) < 0.01, f"theta/pi = {s['theta_over_pi']:.4f}")


def check_mesh_convergence():
    """Ca_s = 0.6, Hooke, gamma_dot t = 4, dt = 0.003 on icosphere 320/1280/5120: the
    observed spatial order p = log2((D_320 - D_1280)/(D_1280 - D_5120)) is about 2, as
    the paper reports (Fig. 3a)."""
    D = []
    for mesh in ("icosphere:320", "icosphere:1280", "icosphere:5120"):
        with tempfile.TemporaryDirectory() as d:
            r = run("--out", d, *sets(capsule__mesh=mesh, time__dt=0.003,
                                      output__fields="false"))
            expect(r.returncode == 0, f"{mesh} run succeeds")
            D.append(summary(d)["D12"])
    p = math.log2(abs(D[0] - D[1]) / abs(D[1] - D[2]))
    print(f"D12 = {D}, observed order {p:.2f}")
    expect(1.5 < p < 2.7, f"observed spatial order {p:.2f} in (1.5, 2.7)")


if __name__ == "__main__":
    CAPSULE = os.path.abspath(sys.argv[1])
    globals()["check_" + sys.argv[2]]()
