#!/usr/bin/python3
"""Measure the time-step stability limit dt_c (Eq. 19) by bisection.

For each (mesh, Ca_s) runs `build/capsule run` from rest to t_end = max(1.5, 100 dt) and
bisects the time step between a stable and an unstable run (the driver stops an
unstable run with exit code 3). Prints dt_c and C = dt_c ell / (dx Ca_s) per case, and
writes a CSV; --map also appends every probe run (dt, dx, Ca_s, stable or not) to a
CSV, the stability map that demos/stability/plot_maps.py draws.

usage: demos/stability/eq19_limit.py [--law hooke] [--wall membrane|shell]
         [--thickness 0.01] [--scheme euler|heun|rkc] [--stages S]
         [--viscosity-ratio 1] [--out docs/eq19_limit.csv] [--map docs/stability_map.csv]
With --scheme rkc the stage count is fixed (time.stages = S) and the step bisected, so
that the limit can be compared with the RKC real stability interval 0.65 S^2.
"""
import argparse
import csv
import os
import shutil
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "demos"))
import capsule_runs as cr  # noqa: E402

CAPSULE = os.environ.get("CAPSULE_BIN", cr.CAPSULE)
SCENE = os.path.join(ROOT, "demos", "shear_membrane", "scene.toml")


OPTS = None  # parsed arguments
PROBES = []  # every run: the stability map


def run(mesh, ca, dt, law, t_end):
    # At least 100 steps, so that a growing mode has time to show.
    t_end = max(t_end, 100 * dt)
    with tempfile.TemporaryDirectory() as out:
        sets = {"capsule.mesh": mesh, "flow.Ca_s": ca, "time.dt": dt, "time.t_end": t_end,
                "output.fields": False, "time.scheme": OPTS.scheme, "capsule.wall": OPTS.wall}
        if OPTS.scheme == "rkc":
            sets["time.stages"] = OPTS.stages
        if OPTS.viscosity_ratio != 1:
            sets["flow.viscosity_ratio"] = OPTS.viscosity_ratio
        if OPTS.wall == "shell":
            sets["capsule.thickness"] = OPTS.thickness
        else:
            sets["capsule.law"] = law
        try:
            # exit 3 (stopped as unstable) is the answer "unstable" here
            s = cr.run_scene(SCENE, out, sets, CAPSULE, ok_codes=(0, 3), reuse=False)
        except cr.RunFailed as e:
            sys.exit(f"capsule failed: {e.stderr}")
        # exit 0 <-> status "ok", exit 3 <-> "unstable" or "volume_drift"
        stable = s["status"] == "ok"
        dx = s["dx_over_ell"]
        PROBES.append(dict(wall=OPTS.wall, thickness=OPTS.thickness if OPTS.wall == "shell"
                           else "", scheme=OPTS.scheme,
                           stages=OPTS.stages if OPTS.scheme == "rkc" else "", mesh=mesh, dx_over_ell=dx, Ca_s=ca,
                           viscosity_ratio=OPTS.viscosity_ratio,
                           dt=dt, stable=int(stable), t_reached=s["t"],
                           t_end=t_end))
        return stable, dx


def limit(mesh, ca, law, t_end, rel=0.05):
    lo, hi = None, None
    dt = 0.4 * 0.15 * ca
    if OPTS.scheme == "rkc":  # stability interval 0.65 s^2 against 2
        dt *= 0.65 * OPTS.stages ** 2 / 2
    while lo is None or hi is None:
        ok, dx = run(mesh, ca, dt, law, t_end)
        if ok:
            lo = dt
            dt *= 2
        else:
            hi = dt
            dt /= 2
        if lo is not None and hi is not None:
            break
    while hi / lo > 1 + rel:
        mid = (lo * hi) ** 0.5
        ok, dx = run(mesh, ca, mid, law, t_end)
        lo, hi = (mid, hi) if ok else (lo, mid)
    return lo, hi, dx


def main():
    global CAPSULE, OPTS
    # Work on a private copy of the binary so that a rebuild cannot disturb the runs.
    tmp = tempfile.mkdtemp(prefix="eq19_")
    shutil.copy2(CAPSULE, os.path.join(tmp, "capsule"))
    CAPSULE = os.path.join(tmp, "capsule")
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--law", default="hooke")
    ap.add_argument("--meshes", default="icosphere:320,icosphere:1280,icosphere:5120")
    ap.add_argument("--ca", default="0.05,0.2,0.6")
    ap.add_argument("--t-end", type=float, default=1.5)
    ap.add_argument("--wall", default="membrane", choices=["membrane", "shell"])
    ap.add_argument("--thickness", type=float, default=0.01, help="shell alpha = h/ell")
    ap.add_argument("--scheme", default="euler", choices=["euler", "heun", "rkc"])
    ap.add_argument("--stages", type=int, default=2, help="rkc: fixed stage count")
    ap.add_argument("--viscosity-ratio", type=float, default=1.0,
                    help="flow.viscosity_ratio lambda (inner / outer viscosity)")
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "eq19_limit.csv"))
    ap.add_argument("--map", default=None, help="append every probe run to this CSV")
    a = ap.parse_args()
    OPTS = a
    rows = []
    print(f"{'mesh':>16} {'Ca_s':>6} {'dx/ell':>7} {'dt stable':>10} {'dt unstable':>11} {'C':>6}")
    for mesh in a.meshes.split(","):
        for ca in map(float, a.ca.split(",")):
            lo, hi, dx = limit(mesh, ca, a.law, a.t_end)
            c = lo / (dx * ca)
            rows.append(dict(mesh=mesh, wall=a.wall, viscosity_ratio=a.viscosity_ratio,
                             law=a.law if a.wall == "membrane" else f"shell alpha={a.thickness}",
                             scheme=a.scheme, stages=a.stages if a.scheme == "rkc" else "",
                             Ca_s=ca, dx_over_ell=dx, dt_stable=lo,
                             dt_unstable=hi, C=c))
            print(f"{mesh:>16} {ca:6.3f} {dx:7.4f} {lo:10.4g} {hi:11.4g} {c:6.3f}", flush=True)
    with open(a.out, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    if a.map:
        new = not os.path.exists(a.map)
        with open(a.map, "a", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(PROBES[0]))
            if new:
                w.writeheader()
            w.writerows(PROBES)
    print(f"wrote {a.out}; C ranges {min(r['C'] for r in rows):.3f} .. "
          f"{max(r['C'] for r in rows):.3f}")


if __name__ == "__main__":
    main()
