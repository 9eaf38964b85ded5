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
        expect("unstable" in r.stderr and "Try time.dt" in r.stderr, "message (on stderr) says unstable and suggests dt")
        text = open(os.path.join(d, "history.csv")).read().lower()
        expect("nan" not in text and "inf" not in text, "no NaN/inf in history.csv")
        s = summary(d)
        expect(s["status"] == "unstable" and all(
            not isinstance(v, float) or math.isfinite(v) for v in s.values()),
            "summary.json: status unstable, finite values")
        expect(os.path.exists(os.path.join(d, "fields.xdmf")), "last good fields kept")
    # The same for the second integrator and for the shell wall.
    for extra, what in ((sets(time__scheme="heun"), "heun"),
                        (sets(capsule__wall="shell", capsule__thickness=0.01), "shell")):
        with tempfile.TemporaryDirectory() as d:
            r = run("--out", d, *sets(time__dt=0.2, time__t_end=4, output__fields="false"),
                    *extra)
            expect(r.returncode == 3 and "unstable" in r.stderr, f"{what}: exit code 3, unstable")
            text = open(os.path.join(d, "history.csv")).read().lower()
            expect("nan" not in text and "inf" not in text, f"{what}: no NaN/inf in history.csv")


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


def static(case, n, tying, *extra):
    with tempfile.TemporaryDirectory() as d:
        cmd = [CAPSULE, "static", os.path.join(ROOT, "demos", "shell_benchmarks", case, "scene.toml"),
               "--out", d, "--set", f"mesh.parameters.N={n}", "--set", f"shell.tying={tying}", *extra]
        r = subprocess.run(cmd, capture_output=True, text=True)
        print("$", " ".join(cmd), "->", r.returncode)
        print(r.stdout, r.stderr, sep="")
        expect(r.returncode == 0, f"{case} N={n} {tying} runs")
        (name, p), = summary(d)["probes"].items()
        return p["ratio"]


def check_shell_benchmarks():
    """Classical linear shell benchmarks (references in each scene.toml: MacNeal & Harder
    1985, Belytschko et al. 1985, Timoshenko): MITC3 within 5 % on the finest mesh
    (32 x 32; pressurized sphere N = 16), the Duran-Liberman variant as well."""
    for case, n in (("scordelis_lo", 32), ("pinched_cylinder", 32),
                    ("pinched_hemisphere", 32), ("pressurized_sphere", 16)):
        for tying in ("mitc3", "duran_liberman"):
            ratio = static(case, n, tying)
            expect(abs(ratio - 1) < 0.05, f"{case} {tying} N={n}: ratio {ratio:.4f} within 5 %")


def check_shell_locking():
    """Clamped plate, q = t^3, Kirchhoff reference (Timoshenko & Woinowsky-Krieger):
    at t/a = 1e-4 on 16 x 16 the untied form locks (< 1 % of the reference), the
    Duran-Liberman element does not (within 5 %); MITC3 at t/a = 1e-2 on 32 x 32 is
    within 1 % (it locks at 1e-4 on coarse meshes: docs/shell.md)."""
    t = 1e-4
    load = ["--set", f"shell.thickness={t}", "--set", f"loads.area_force=[0, 0, {-t**3!r}]"]
    r_untied = static("clamped_plate", 16, "untied", *load)
    r_dl = static("clamped_plate", 16, "duran_liberman", *load)
    expect(r_untied < 0.01, f"untied locks: ratio {r_untied:.2e} < 0.01")
    expect(abs(r_dl - 1) < 0.05, f"Duran-Liberman does not lock: ratio {r_dl:.4f}")
    t = 1e-2
    r_mitc = static("clamped_plate", 32, "mitc3", "--set", f"shell.thickness={t}",
                    "--set", f"loads.area_force=[0, 0, {-t**3!r}]")
    expect(abs(r_mitc - 1) < 0.01, f"MITC3 t/a = 1e-2, 32 x 32: ratio {r_mitc:.4f}")


def check_shell_capsule_short():
    """Shell wall, alpha = 0.01, Ca_s = 0.6, icosphere:1280 to gamma_dot t = 0.5: D12 within
    1 % of the Hooke membrane at the same Ca_s (the alpha -> 0 limit, Fig. 6b), and the
    Ca_v route gives the same run (Ca_s = Ca_v / alpha, Eq. 17)."""
    with tempfile.TemporaryDirectory() as d1, tempfile.TemporaryDirectory() as d2:
        r = run("--out", d1, *sets(capsule__wall="shell", capsule__thickness=0.01,
                                   time__t_end=0.5, time__dt=0.01, output__fields="false"))
        expect(r.returncode == 0, "shell run succeeds")
        r = run("--out", d2, *sets(time__t_end=0.5, time__dt=0.01, output__fields="false"))
        expect(r.returncode == 0, "membrane run succeeds")
        s, m = summary(d1), summary(d2)
        rel = abs(s["D12"] - m["D12"]) / m["D12"]
        expect(rel < 0.01, f"shell D12 {s['D12']:.5f} vs membrane {m['D12']:.5f}: {100*rel:.3f} %")
        # Modified Newton: the factorization is reused (the tangent frames move with the
        # directors), so a few more iterations, far fewer factorizations than steps.
        expect(s["newton_iterations_max"] <= 8, f"Newton iterations max {s['newton_iterations_max']}")
        expect(s["shell_factorizations"] < s["steps"] / 4,
               f"{s['shell_factorizations']:.0f} factorizations in {s['steps']} steps")
    with tempfile.TemporaryDirectory() as d:
        scene = os.path.join(d, "s.toml")
        with open(scene, "w") as f:
            f.write('[capsule]\nwall = "shell"\nthickness = 0.01\n[flow]\nCa_s = 0.6\nCa_v = 0.006\n')
        r = run(scene=scene)
        expect(r.returncode == 1 and "flow.Ca_v" in r.stderr, "Ca_s and Ca_v together are an error")


def check_time_convergence():
    """Temporal order of D12 at gamma_dot t = 1 (icosphere:320, Ca_s = 0.6): explicit
    Euler is first order (the paper's Fig. 3b), Heun second order; observed orders
    p = log2(|D(dt) - D(dt/2)| / |D(dt/2) - D(dt/4)|) for dt = 0.04, 0.02, 0.01."""
    for scheme, lo, hi in (("euler", 0.8, 1.3), ("heun", 1.7, 2.4)):
        D = []
        for dt in (0.04, 0.02, 0.01):
            with tempfile.TemporaryDirectory() as d:
                r = run("--out", d, *sets(capsule__mesh="icosphere:320", time__t_end=1,
                                          time__dt=dt, time__scheme=scheme,
                                          output__fields="false"))
                expect(r.returncode == 0, f"{scheme} dt={dt} runs")
                D.append(summary(d)["D12"])
        p = math.log2(abs(D[0] - D[1]) / abs(D[1] - D[2]))
        expect(lo < p < hi, f"{scheme}: D12 = {D}, observed order {p:.2f} in ({lo}, {hi})")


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


def check_shell_membrane_limit():
    """alpha = 0.01, Ca_s = 0.6, icosphere:1280, gamma_dot t = 4 (Fig. 6b, Sec. IV.B): the
    shell and the Hooke membrane D12 agree within 1 %."""
    with tempfile.TemporaryDirectory() as d1, tempfile.TemporaryDirectory() as d2:
        r = run("--out", d1, *sets(capsule__wall="shell", capsule__thickness=0.01,
                                   output__fields="false"))
        expect(r.returncode == 0, "shell run succeeds")
        r = run("--out", d2, *sets(time__dt=summary(d1)["dt"], output__fields="false"))
        expect(r.returncode == 0, "membrane run succeeds")
        s, m = summary(d1), summary(d2)
        rel = abs(s["D12"] - m["D12"]) / m["D12"]
        expect(rel < 0.01, f"shell D12 {s['D12']:.5f} vs membrane {m['D12']:.5f}: {100*rel:.3f} %")


def check_dl_saddle_warning():
    """The Duran-Liberman wall at alpha = 0.005, Ca_s = 0.1 on octasphere:8192 (the
    wrinkle study's mesh, docs/wrinkles.md): as the wrinkles form (gamma_dot t ~ 1.66) its
    director equilibrium at fixed mid-surface becomes a saddle (negative pivots of the
    condensed director Hessian, whose count is checked against dense eigenvalues in
    TyingCondensation.NegativePivots*), and the run says so with the time; the MITC3 wall
    on the same run stays a minimum throughout. ~7 min on one thread."""
    scene = os.path.join(ROOT, "demos", "wrinkles", "scene.toml")
    base = dict(capsule__thickness=0.005, time__scheme='"rkc"', time__tolerance=1e-3,
                time__t_end=1.75, output__fields="false")
    with tempfile.TemporaryDirectory() as d1, tempfile.TemporaryDirectory() as d2:
        r = run("--out", d1, *sets(capsule__shell_tying='"duran_liberman"', **base), scene=scene)
        expect(r.returncode == 0, "Duran-Liberman run to t = 1.75 succeeds")
        s = summary(d1)
        expect(s.get("shell_negative_pivots_max", 0) >= 1,
               f"its director Hessian became indefinite ({s.get('shell_negative_pivots_max')} negative pivots)")
        expect(1.0 < s.get("first_saddle_t", -1) < 1.75,
               f"from t = {s.get('first_saddle_t')} (as the wrinkles form)")
        expect(any("saddle" in w for w in s["warnings"]) and "saddle" in r.stdout + r.stderr,
               "the summary and the output warn of the saddle")
        r = run("--out", d2, *sets(capsule__shell_tying='"mitc3"', **base), scene=scene)
        expect(r.returncode == 0, "MITC3 run succeeds")
        m = summary(d2)
        expect(m["shell_negative_pivots_max"] == 0 and "first_saddle_t" not in m
               and not any("saddle" in w for w in m["warnings"]),
               "MITC3: a minimum at every factorization, no warning")


def check_mpi_two_ranks():
    """`mpirun -n 2 capsule run` gives the serial history (membrane wall on the
    distributed DOLFINx mesh, Stokeslet targets split over the ranks) to 1e-10 relative
    in every column and row, and reports the speed-up of 2 ranks over 1 (measured here,
    side by side, each with the machine's 2 cores: 1 rank x 2 threads vs 2 x 1)."""
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    args = sets(capsule__mesh="icosphere:1280", flow__Ca_s=0.6, time__t_end=0.5,
                output__fields="true", output__fields_interval=0.25)
    with tempfile.TemporaryDirectory() as d1, tempfile.TemporaryDirectory() as d2:
        r1 = run("--out", d1, *args)
        expect(r1.returncode == 0, "serial run succeeds")
        cmd = ["mpirun", "-n", "2", "--oversubscribe", CAPSULE, "run", SCENE,
               "--no-progress", "--out", d2, *args]
        r2 = subprocess.run(cmd, capture_output=True, text=True, env=env)
        print("$", " ".join(cmd), "->", r2.returncode)
        print(r2.stdout, r2.stderr, sep="")
        expect(r2.returncode == 0, "2-rank run succeeds")
        h1, h2 = history(d1), history(d2)
        expect(len(h1) == len(h2), f"same number of rows ({len(h1)})")
        worst = 0.0
        for a, b in zip(h1, h2):
            for k in a:
                x, y = float(a[k]), float(b[k])
                scale = max(abs(x), 1e-3) if k != "t" else 1.0
                worst = max(worst, abs(x - y) / scale)
        expect(worst < 1e-10, f"histories agree: max relative difference {worst:.2e}")
        s1, s2 = summary(d1), summary(d2)
        for k in ("D12", "theta_over_pi", "L1", "L2", "L3", "volume_rel_change"):
            rel = abs(s1[k] - s2[k]) / max(abs(s1[k]), 1e-12)
            expect(rel < 1e-10, f"summary {k}: {s1[k]!r} vs {s2[k]!r} ({rel:.1e} relative, "
                                "full precision)")
        expect(s2["mpi_ranks"] == 2 and s2["omp_threads"] == 1, "2 ranks x 1 thread")
        lo, hi = s2["wall_cells_per_rank_min"], s2["wall_cells_per_rank_max"]
        expect(lo > 0.3 * 1280 and hi < 0.7 * 1280,
               f"the wall mesh is distributed: {lo:.0f} and {hi:.0f} cells per rank")
        print(f"speed-up of 2 ranks over 1 rank (time loop): "
              f"{s1['loop_seconds'] / s2['loop_seconds']:.2f} "
              f"(1 rank: {s1['loop_seconds']:.2f} s with {s1['omp_threads']} threads, "
              f"2 ranks: {s2['loop_seconds']:.2f} s)")
        expect(os.path.exists(os.path.join(d2, "fields.h5")), "rank 0 wrote the fields")
    # RKC under MPI: every rank takes the same adaptive decisions (same steps).
    args = sets(time__scheme="rkc", time__tolerance=1e-3, time__t_end=1, output__fields="false")
    with tempfile.TemporaryDirectory() as d1, tempfile.TemporaryDirectory() as d2:
        r1 = run("--out", d1, *args)
        r2 = subprocess.run(["mpirun", "-n", "2", "--oversubscribe", CAPSULE, "run", SCENE,
                             "--no-progress", "--out", d2, *args], capture_output=True,
                            text=True, env=env)
        expect(r1.returncode == 0 and r2.returncode == 0, "rkc serial and 2-rank runs succeed")
        h1, h2 = history(d1), history(d2)
        worst = max(abs(float(a[k]) - float(b[k])) for a, b in zip(h1, h2) for k in a)
        expect(len(h1) == len(h2) and worst < 1e-8,
               f"rkc: same {len(h1)} steps, histories within {worst:.1e}")


def check_rkc_order():
    """RKC (Sommeijer, Shampine & Verwer 1998) is second order on the capsule: D12 at
    gamma_dot t = 1 (icosphere:320, Ca_s = 0.6) with fixed dt = 0.04, 0.02, 0.01, observed
    order p = log2(|D(dt) - D(dt/2)| / |D(dt/2) - D(dt/4)|) in (1.7, 2.4)."""
    D = []
    for dt in (0.04, 0.02, 0.01):
        with tempfile.TemporaryDirectory() as d:
            r = run("--out", d, *sets(capsule__mesh="icosphere:320", time__t_end=1,
                                      time__dt=dt, time__scheme="rkc", output__fields="false"))
            expect(r.returncode == 0, f"rkc dt={dt} runs")
            D.append(summary(d)["D12"])
    p = math.log2(abs(D[0] - D[1]) / abs(D[1] - D[2]))
    expect(1.7 < p < 2.4, f"rkc: D12 = {D}, observed order {p:.2f} in (1.7, 2.4)")


def check_rkc_beyond_eq19():
    """dt = 0.2, 20x the Eq. 19 default on icosphere:1280 at Ca_s = 0.6 (10x the measured
    Euler limit): explicit Euler goes unstable (exit 3), RKC with the stages chosen from
    the spectral radius runs to gamma_dot t = 4 and conserves the volume (< 1 %), and its
    D12 agrees with the converged value (RKC at time.tolerance = 1e-4) within 1 %."""
    with tempfile.TemporaryDirectory() as d:
        r = run("--out", d, *sets(time__dt=0.2, output__fields="false"))
        expect(r.returncode == 3, "euler at dt = 0.2: exit 3 (unstable)")
    with tempfile.TemporaryDirectory() as d, tempfile.TemporaryDirectory() as d2:
        r = run("--out", d, *sets(time__dt=0.2, time__scheme="rkc", output__fields="false"))
        expect(r.returncode == 0, "rkc at dt = 0.2 runs")
        s = summary(d)
        expect(abs(s["volume_rel_change"]) < 0.01, f"volume change {s['volume_rel_change']:.2e}")
        expect(s["rkc_stages_max"] >= 5, f"stages up to {s['rkc_stages_max']:.0f} (>= 5)")
        r = run("--out", d2, *sets(time__scheme="rkc", time__tolerance=1e-4, output__fields="false"))
        expect(r.returncode == 0, "rkc adaptive runs")
        ref = summary(d2)["D12"]
        rel = abs(s["D12"] - ref) / ref
        expect(rel < 0.01, f"D12 at dt = 0.2: {s['D12']:.5f} vs {ref:.5f}: {100*rel:.2f} %")


def check_rkc_stages_grow():
    """The spectral radius of the velocity Jacobian scales as rho ~ 1/(dx Ca_s) (the
    stiffness G_s/dx over the viscosity): measured at rest on icosphere 320/1280/5120
    (dx halves each time) and at Ca_s = 0.3 and 0.6, the ratios are 2 within 25 %, and
    at a fixed dt the stage count grows with the mesh."""
    rho, stages = {}, {}
    for mesh, ca in (("icosphere:320", 0.6), ("icosphere:1280", 0.6),
                     ("icosphere:5120", 0.6), ("icosphere:1280", 0.3)):
        with tempfile.TemporaryDirectory() as d:
            r = run("--out", d, *sets(capsule__mesh=mesh, flow__Ca_s=ca, time__dt=0.05,
                                      time__t_end=0.1, time__scheme="rkc",
                                      output__fields="false"))
            expect(r.returncode == 0, f"{mesh} Ca_s {ca} runs")
            s = summary(d)
            rho[(mesh, ca)] = s["rkc_spectral_radius_min"]
            stages[(mesh, ca)] = s["rkc_stages_max"]
    print("spectral radius:", rho, "stages:", stages)
    for a, b in ((("icosphere:1280", 0.6), ("icosphere:320", 0.6)),
                 (("icosphere:5120", 0.6), ("icosphere:1280", 0.6)),
                 (("icosphere:1280", 0.3), ("icosphere:1280", 0.6))):
        ratio = rho[a] / rho[b]
        expect(1.5 < ratio < 2.5, f"rho {a} / rho {b} = {ratio:.2f} (2 within 25 %)")
    s = [stages[(m, 0.6)] for m in ("icosphere:320", "icosphere:1280", "icosphere:5120")]
    expect(s[0] <= s[1] <= s[2] and s[0] < s[2], f"stages grow with the mesh: {s}")


def check_rkc_absurd_tolerance():
    """An absurd time.tolerance neither crashes nor writes NaN: 1e6 runs (the steps are
    capped at 0.25/rate, the stages follow the spectral radius) and ends with exit 0 or
    3; a tolerance below 1e-8 is refused as bad input."""
    with tempfile.TemporaryDirectory() as d:
        r = run("--out", d, *sets(time__scheme="rkc", time__tolerance=1e6, output__fields="false"))
        expect(r.returncode in (0, 3), f"exit code {r.returncode} in (0, 3)")
        text = open(os.path.join(d, "history.csv")).read().lower()
        expect("nan" not in text and "inf" not in text, "no NaN/inf in history.csv")
        s = summary(d)
        expect(all(not isinstance(v, float) or math.isfinite(v) for v in s.values()),
               "summary.json values finite")
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "never")
        r = run("--out", out, *sets(time__scheme="rkc", time__tolerance=1e-300))
        expect(r.returncode == 1 and "time.tolerance" in r.stderr and not os.path.exists(out),
               "tolerance 1e-300 refused, naming the key, nothing written")


def check_default_dt_stiff_walls():
    """The default dt of Euler and Heun is safe for stiff walls: Skalak C = 10 (area
    modulus 21 G_s) at Ca_s = 0.3 on icosphere:1280 went unstable at step 11 with the
    plain Eq. 19 default; with the default scaled by the spectral radii (rho_Hooke /
    rho_wall) it runs; so do Skalak C = 100 (icosphere:320), the shell at alpha = 0.15 and
    the Hooke membrane with Helfrich bending (E_b = 0.05, icosphere:1280, Ca_s = 0.6).
    Each is stable to a time well past the old failure (at least 200 steps)."""
    cases = [("skalak C=10 euler", sets(capsule__law="skalak", capsule__law_parameters__C=10,
                                        flow__Ca_s=0.3, time__t_end=0.5)),
             ("skalak C=10 heun", sets(capsule__law="skalak", capsule__law_parameters__C=10,
                                       flow__Ca_s=0.3, time__t_end=0.5, time__scheme="heun")),
             ("skalak C=100 euler", sets(capsule__mesh="icosphere:320", capsule__law="skalak",
                                         capsule__law_parameters__C=100, flow__Ca_s=0.3,
                                         time__t_end=0.2)),
             ("shell alpha=0.15", sets(capsule__wall="shell", capsule__thickness=0.15,
                                       flow__Ca_s=0.3, time__t_end=0.5)),
             # Helfrich bending on the Hooke membrane (stiffness ~ kappa/dx^3): the plain
             # Eq. 19 step 0.0101 went unstable before t = 1 with E_b = 0.05.
             ("hooke + bending E_b=0.05", sets(capsule__bending_modulus=0.05, time__t_end=1.0))]
    for what, args in cases:
        with tempfile.TemporaryDirectory() as d:
            r = run("--out", d, *args, *sets(output__fields="false"))
            expect(r.returncode == 0, f"{what}: default dt stable (exit 0)")
            s = summary(d)
            expect(s["steps"] >= 200 or s["dt_source"] == "Eq. 19 default",
                   f"{what}: dt = {s['dt']:.3g} ({s['dt_source']}), {s['steps']} steps")
            expect(abs(s["volume_rel_change"]) < 0.01, f"{what}: volume change {s['volume_rel_change']:.1e}")


def check_flows():
    """Linear small-deformation theory (Barthes-Biesel & Rallison 1981): the deformation
    responds to the strain-rate tensor, so a capsule in planar extension u = eps_dot (x,
    -y, 0) at Ca_s deforms as in simple shear at 2 Ca_s: D12 within 3 %, with the long
    axis on x (theta = 0). flow.type = "linear" with the shear gradient reproduces the
    shear run; the default dt and run-away detection work for the extension."""
    with tempfile.TemporaryDirectory() as d1, tempfile.TemporaryDirectory() as d2:
        r = run("--out", d1, *sets(flow__Ca_s=0.01, time__t_end=0.4, output__fields="false"))
        expect(r.returncode == 0, "shear Ca_s 0.01 runs")
        r = run("--out", d2, *sets(flow__type="planar_extension", flow__Ca_s=0.005,
                                   time__t_end=0.4, output__fields="false"))
        expect(r.returncode == 0, "planar extension Ca_s 0.005 runs")
        sh, ex = summary(d1), summary(d2)
        rel = abs(ex["D12"] - sh["D12"]) / sh["D12"]
        expect(rel < 0.03, f"extension D12 {ex['D12']:.5f} vs shear at 2 Ca_s {sh['D12']:.5f}: "
                           f"{100*rel:.2f} %")
        ref = 25 / 12 * 2 * 0.005
        expect(abs(ex["D12"] - ref) / ref < 0.03,
               f"extension D12 {ex['D12']:.5f} vs (25/12)(2 Ca_s) = {ref:.5f} within 3 %")
        expect(abs(ex["theta_over_pi"]) < 0.005, f"extension theta/pi = {ex['theta_over_pi']:.2e}")
        expect(ex["flow"] == "planar_extension", "summary names the flow")
    with tempfile.TemporaryDirectory() as d1, tempfile.TemporaryDirectory() as d2:
        r = run("--out", d1, *sets(time__t_end=0.5, output__fields="false"))
        r2 = run("--out", d2, "--set", "flow.type=linear", "--set",
                 "flow.gradient=[[0, 1, 0], [0, 0, 0], [0, 0, 0]]",
                 *sets(time__t_end=0.5, output__fields="false"))
        expect(r.returncode == 0 and r2.returncode == 0, "shear and linear-shear run")
        a, b = history(d1), history(d2)
        worst = max(abs(float(x[k]) - float(y[k])) for x, y in zip(a, b) for k in x)
        expect(len(a) == len(b) and worst < 1e-12, f"linear = shear history (max diff {worst:.1e})")
    with tempfile.TemporaryDirectory() as d:
        r = run("--out", d, *sets(flow__type="planar_extension", flow__Ca_s=0.2,
                                  time__t_end=1, output__fields="false"))
        expect(r.returncode == 0, "planar extension Ca_s 0.2 at the default dt runs")
    with tempfile.TemporaryDirectory() as d:
        r = run("--out", d, *sets(flow__type="planar_extension", time__dt=0.2,
                                  output__fields="false"))
        expect(r.returncode == 3 and "unstable" in r.stderr, "extension at dt = 0.2: exit 3")
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "never")
        for args, needle in ((["--set", "flow.type=linear"], "flow.gradient"),
                             (["--set", "flow.type=linear", "--set",
                               "flow.gradient=[[1, 0, 0], [0, 0, 0], [0, 0, 0]]"], "trace"),
                             (["--set", "flow.gradient=[[0, 1, 0], [0, 0, 0], [0, 0, 0]]"],
                              "flow.gradient"),
                             (["--set", "flow.type=vortex"], "flow.type")):
            r = run("--out", out, *args)
            expect(r.returncode == 1 and needle in r.stderr and not os.path.exists(out),
                   f"{args}: exit 1 naming '{needle}'")


def check_bad_input_edges():
    """Input that used to be accepted (issue 9): each exits 1 with a message naming the
    key, file or value, and writes nothing. Overflowing step counts, absurd capillary
    numbers, times and radii, a scene that is a directory, /dev/null or empty, a 50 000
    part dotted key (stack overflow in toml++ before), --set with a line break, and
    command-line errors (CLI11's own exit codes 105-114 before)."""
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "never")
        empty = os.path.join(d, "empty.toml")
        open(empty, "w").close()
        deep = os.path.join(d, "deep.toml")
        with open(deep, "w") as f:
            f.write("[flow]\n" + ".".join(["a"] * 50000) + " = 1\n")
        flat = os.path.join(d, "flat.msh")
        cases = [(sets(time__dt=1e-20), "time.max_steps"), (sets(time__dt=1e-300), "time.dt"),
                 (sets(flow__Ca_s=1e-300), "flow.Ca_s"), (sets(time__t_end=1e-300), "time.t_end"),
                 (sets(time__t_end=1e12), "time.t_end"), (sets(capsule__radius=1e-100), "capsule.radius"),
                 (["--set", "time.t_end=1\nflow.Ca_s=0.2"], "line break"),
                 (["--set", "capsule.law=" + "x" * 100000], "characters long")]
        for args, needle in cases:
            r = run("--out", out, *args)
            expect(r.returncode == 1 and needle in r.stderr and not os.path.exists(out),
                   f"{[a[:40] for a in args]}: exit 1, names '{needle}', nothing written")
            expect(len(r.stderr) < 2000, "the message does not echo a long value in full")
        for scene, needle in ((d, "is a directory"), ("/dev/null", "not a regular file"),
                              (empty, "is empty"), (deep, "nested deeper")):
            r = run("--out", out, scene=scene)
            expect(r.returncode == 1 and needle in r.stderr and not os.path.exists(out),
                   f"scene {scene}: exit 1, '{needle}'")
        for cmd, what in (([CAPSULE, "run"], "missing scene"),
                          ([CAPSULE, "run", SCENE, "--bogus"], "unknown option"),
                          ([CAPSULE, "run", SCENE, "--out"], "--out without value"),
                          ([CAPSULE, "mesh", "icosphere:320", "--radius", "-1"], "negative radius"),
                          ([CAPSULE], "no subcommand")):
            r = subprocess.run(cmd, capture_output=True, text=True)
            expect(r.returncode == 1, f"{what}: exit 1 (got {r.returncode})")
        r = subprocess.run([CAPSULE, "run", "--help"], capture_output=True, text=True)
        expect(r.returncode == 0 and "flow.type" in r.stdout, "--help exits 0 and lists the keys")
        for c in ("nan", "inf", "1e300", "-1"):
            r = run("--out", out, *sets(capsule__law="skalak"), "--set", f"capsule.law_parameters.C={c}")
            expect(r.returncode == 1 and "capsule.law_parameters.C" in r.stderr
                   and not os.path.exists(out), f"Skalak C = {c}: exit 1, names the parameter and its range")
        os.mkdir(os.path.join(d, "x.msh"))
        r = subprocess.run([CAPSULE, "mesh", os.path.join(d, "x.msh")], capture_output=True, text=True)
        expect(r.returncode == 1 and "not a regular file" in r.stderr, "a directory named x.msh")
        with open(os.path.join(d, "bad.msh"), "w") as f:
            f.write("garbage\n")
        r = subprocess.run([CAPSULE, "mesh", os.path.join(d, "bad.msh")], capture_output=True, text=True)
        expect(r.returncode == 1 and "gmsh says" in r.stderr, "gmsh's own message is passed on")
        # Mesh coordinates far from the unit size, and a flattened sphere.
        for scale, needle in ((1e200, "outside [1e-6, 1e6]"), (1e-160, "outside [1e-6, 1e6]"),
                              ("flat", "flat or collapsed")):
            write_sphere_msh(flat, scale)
            r = run("--out", out, *sets(capsule__mesh=flat))
            expect(r.returncode == 1 and needle in r.stderr and not os.path.exists(out),
                   f"mesh scaled by {scale}: exit 1, '{needle}'")
        # Issue 20: --out "" fell back to output.dir without a word.
        for sub in ("run", "plan"):
            r = subprocess.run([CAPSULE, sub, SCENE, "--out", ""], capture_output=True, text=True, cwd=d)
            expect(r.returncode == 1 and "--out" in r.stderr and not os.path.exists(os.path.join(d, "out")),
                   f"capsule {sub} --out '': refused, nothing written")


def check_volume_drift():
    """A coarse mesh run long (icosphere:320, Ca_s = 0.6, to gamma_dot t = 40) drifts in
    volume by the discretization error until stop.max_volume_change; that is not an
    instability: the stop says so (status volume_drift) and suggests a finer mesh, not
    a smaller dt (which cannot help). A real blow-up (dt = 0.2) is still 'unstable'."""
    with tempfile.TemporaryDirectory() as d:
        r = run("--out", d, *sets(capsule__mesh="icosphere:320", time__t_end=40,
                                  output__fields="false"))
        expect(r.returncode == 3 and "not an instability" in r.stderr and "Try time.dt" not in r.stderr,
               "drift: exit 3, said to be drift, no dt advice")
        expect(summary(d)["status"] == "volume_drift", "summary status volume_drift")
    with tempfile.TemporaryDirectory() as d:
        r = run("--out", d, *sets(time__dt=0.2, output__fields="false"))
        expect(r.returncode == 3 and summary(d)["status"] == "unstable", "dt = 0.2: unstable")


def check_static_bad_input():
    """`capsule static` input that was silently dropped or gave NaN/1e11 answers with
    exit 0 (issue 9): a fix given as a string, a non-string symmetry, no constraints, a
    constraint set that leaves a rigid motion free (singular stiffness: the solution is
    refused, nothing written), non-finite loads, a zero probe direction, a mesh
    parameter the .geo does not define. Each exits 1 naming the key."""
    import re
    import shutil
    src = os.path.join(ROOT, "demos", "shell_benchmarks", "scordelis_lo")
    base = open(os.path.join(src, "scene.toml")).read()
    a, b = base.index("[[constraint]]"), base.index("[[probe]]")
    variants = [
        (base.replace('fix = ["uy", "uz"]', 'fix = "uy"'), "constraint[2].fix"),
        (base.replace('symmetry = "y"', "symmetry = 1"), "constraint[1].symmetry"),
        (base[:a] + base[b:], "'constraint' none given"),
        (re.sub(r'\[\[constraint\]\]\ngroup = "sym_x"\nsymmetry = "x"\n', "", base), "unbounded"),
        (base.replace("area_force = [0, 0, -90]", "area_force = [0, 0, nan]"), "loads.area_force"),
        (base.replace("direction = [0, 0, -1]", "direction = [0, 0, 0]"), "probe[0].direction"),
        (base.replace("parameters = { N = 8 }", "parameters = { N = 8, M = 3 }"), "mesh.parameters.M"),
        # Issue 20, item 15: N = 0 said "a closed surface needs at least 4" of an open roof.
        (base.replace("parameters = { N = 8 }", "parameters = { N = 0 }"), "mesh.parameters { N = 0 }"),
    ]
    with tempfile.TemporaryDirectory() as d:
        shutil.copy(os.path.join(src, "roof.geo"), d)
        out = os.path.join(d, "never")
        for i, (text, needle) in enumerate(variants):
            assert text != base, needle
            scene = os.path.join(d, f"s{i}.toml")
            open(scene, "w").write(text)
            r = subprocess.run([CAPSULE, "static", scene, "--out", out], capture_output=True, text=True)
            print(r.stderr)
            expect(r.returncode == 1 and needle in r.stderr and not os.path.exists(out)
                   and "closed surface" not in r.stderr,
                   f"static: exit 1 naming '{needle}', nothing written")


def check_signals():
    """SIGTERM and SIGINT stop a run after the current step (issue 9): exit 143 / 130,
    summary.json with status "interrupted" and the time reached, a history of complete
    rows up to that step, the final profiles and field frame; under mpirun -n 2 every
    rank stops at the same step and rank 0 writes the summary (mpirun's own exit status
    is then 1)."""
    import signal
    import time
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    args = sets(capsule__mesh="icosphere:320", time__t_end=40)
    for sig, code in ((signal.SIGTERM, 143), (signal.SIGINT, 130)):
        with tempfile.TemporaryDirectory() as d:
            hold = Hold(after_step=20)  # the signal lands after step 20, on any machine
            p = subprocess.Popen([CAPSULE, "run", SCENE, "--no-progress", "--out", d, *args],
                                 stdout=subprocess.PIPE, text=True, env=hold.env())
            hold.wait(p)
            p.send_signal(sig)
            out, _ = p.communicate(timeout=60)
            print(out)
            expect(p.returncode == code, f"{sig.name}: exit {p.returncode} (expected {code})")
            s = summary(d)
            expect(s["status"] == "interrupted" and s["signal"] == sig.name and 0 < s["t"] < 40,
                   f"{sig.name}: summary interrupted at t = {s['t']:.3f}")
            rows = open(os.path.join(d, "history.csv")).read().splitlines()
            expect(all(len(r.split(",")) == 8 for r in rows) and len(rows) == 22 and
                   abs(float(rows[-1].split(",")[0]) - s["t"]) < 1e-9,
                   f"{sig.name}: {len(rows) - 1} complete history rows (t = 0 and steps 1-20), "
                   "the last at t reached")
            expect(os.path.exists(os.path.join(d, "profile_yz.csv")), f"{sig.name}: final profiles")
    with tempfile.TemporaryDirectory() as d:
        hold = Hold(after_step=20)
        p = subprocess.Popen(["mpirun", "-n", "2", "--oversubscribe", CAPSULE, "run", SCENE,
                              "--no-progress", "--out", d, *args], stdout=subprocess.PIPE,
                             text=True, env=hold.env(env))
        hold.wait(p)
        p.send_signal(signal.SIGTERM)  # mpirun forwards it to the ranks
        try:
            out, _ = p.communicate(timeout=60)
        except subprocess.TimeoutExpired:
            p.kill()
            expect(False, "mpirun -n 2 stops after SIGTERM")
        s = summary(d)
        expect(s["status"] == "interrupted" and s["mpi_ranks"] == 2 and len(history(d)) == 21,
               f"mpirun -n 2: interrupted at t = {s['t']:.3f} (step {len(history(d)) - 1}), summary by rank 0")


def check_full_disk():
    """A full disk (a 300 KiB tmpfs; issue 9: summary.json, fields and profiles were left
    at 0 bytes, then a segfault in MPI_Finalize; with fields off exit 0 and history.csv cut
    mid-row): the run stops with exit 4 and a message naming the file, history.csv ends
    with a complete row, fields.xdmf is valid XML listing only complete frames, no file is
    left empty; under mpirun -n 2 both ranks stop. Needs root to mount the tmpfs: where
    mount is not permitted the check reports itself skipped (ctest: exit 77)."""
    import xml.etree.ElementTree as ET
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    with tempfile.TemporaryDirectory() as mnt:
        m = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=300k", "tmpfs", mnt],
                           capture_output=True, text=True)
        if m.returncode != 0:
            print("SKIPPED: cannot mount a tmpfs here:", m.stderr)
            sys.exit(77)
        try:
            out = os.path.join(mnt, "r1")
            r = run("--out", out, *sets(time__t_end=2))
            expect(r.returncode == 4 and "fields.h5" in r.stderr, "fields fill the disk: exit 4, names fields.h5 (on stderr)")
            import re
            m = re.search(r"(\d+) bytes free, (\d+) needed", r.stderr)
            expect(m is None or int(m.group(1)) < int(m.group(2)),
                   f"the space message compares like with like (issue 20, item 13): {m.group(0) if m else 'no space check hit'}")
            s = summary(out)
            expect(s["status"] == "output_error", "summary.json says output_error")
            rows = open(os.path.join(out, "history.csv")).read()
            expect(rows.endswith("\n") and all(len(l.split(",")) == 8 for l in rows.splitlines()),
                   "history.csv: complete rows only")
            frames = ET.parse(os.path.join(out, "fields.xdmf")).getroot().findall(".//Time")
            expect(len(frames) >= 1, f"fields.xdmf is valid and lists {len(frames)} complete frames")
            empty = [f for f in os.listdir(out) if os.path.isfile(os.path.join(out, f))
                     and os.path.getsize(os.path.join(out, f)) == 0]
            expect(not empty, f"no empty files ({empty})")
            subprocess.run(["rm", "-rf", out])
            with open(os.path.join(mnt, "filler"), "wb") as f:
                f.write(b"\0" * 280000)
            out = os.path.join(mnt, "r2")
            r = run("--out", out, *sets(time__t_end=4, output__fields="false"))
            expect(r.returncode == 4 and "history.csv" in r.stderr, "history fills the disk: exit 4")
            rows = open(os.path.join(out, "history.csv")).read()
            expect(rows.endswith("\n") and all(len(l.split(",")) == 8 for l in rows.splitlines()),
                   f"history.csv ends with a complete row ({len(rows.splitlines())} rows)")
            p = os.path.join(out, "summary.json")
            expect(not os.path.exists(p) or os.path.getsize(p) > 0, "summary.json absent or whole, never empty")
            subprocess.run(["rm", "-rf", out, os.path.join(mnt, "filler")])
            # Issue 20, item 14: a disk full before the run starts gave exit 1 and a 0-byte
            # history.csv.
            os.makedirs(os.path.join(mnt, "r4"))
            fill_disk(mnt)
            out = os.path.join(mnt, "r4")
            r = run("--out", out, *sets(time__t_end=1, output__fields="false"))
            left = {f: os.path.getsize(os.path.join(out, f)) for f in os.listdir(out)}
            expect(r.returncode == 4 and "output error" in r.stderr and not any(v == 0 for v in left.values())
                   and "history.csv" not in left,
                   f"a disk full at the start: exit {r.returncode}, no empty or headless file left ({left})")
            subprocess.run(["rm", "-rf", out, os.path.join(mnt, "filler")])
            try:
                r = subprocess.run(["mpirun", "-n", "2", "--oversubscribe", CAPSULE, "run", SCENE,
                                    "--no-progress", "--out", os.path.join(mnt, "r3"),
                                    *sets(time__t_end=2)], capture_output=True, text=True,
                                   env=env, timeout=120)
                expect(r.returncode != 0 and "output error" in r.stderr,
                       f"mpirun -n 2 on a full disk: both ranks stop (exit {r.returncode})")
            except subprocess.TimeoutExpired:
                expect(False, "mpirun -n 2 on a full disk hangs")
        finally:
            subprocess.run(["umount", mnt])


RESUME_CASES = [
    # (name, mesh, settings): each run is a few seconds, long enough to be killed mid-run.
    ("euler/membrane", "icosphere:1280", dict(time__scheme="euler")),
    ("heun/membrane", "icosphere:1280", dict(time__scheme="heun")),
    ("rkc/membrane", "icosphere:1280", dict(time__scheme="rkc", time__tolerance=1e-5)),
    ("euler/shell", "icosphere:320", dict(capsule__wall="shell", capsule__thickness=0.02,
                                          time__scheme="euler")),
    ("heun/shell", "icosphere:320", dict(capsule__wall="shell", capsule__thickness=0.02,
                                         time__scheme="heun")),
    ("rkc/shell", "icosphere:320", dict(capsule__wall="shell", capsule__thickness=0.02,
                                        time__scheme="rkc", time__tolerance=1e-5)),
    ("ros2/membrane", "icosphere:320", dict(time__scheme="ros2", time__tolerance=1e-5)),
    ("ros2/shell", "icosphere:320", dict(capsule__wall="shell", capsule__thickness=0.02,
                                         time__scheme="ros2", time__tolerance=1e-5)),
]
# summary.json keys that are not results: timings and the checkpoint bookkeeping.
NOT_RESULTS = ("seconds", "checkpoints_written", "resumed_from_step", "omp_threads", "memory")


def same_h5(a, b, what):
    """Every dataset of a/fields.h5 and b/fields.h5 equal bit for bit (issue 20: an RKC
    resume wrote zero tensions into fields.h5 while history, xdmf and profiles agreed)."""
    import h5py
    import numpy as np

    def datasets(path):
        out = {}
        with h5py.File(path, "r") as f:
            f.visititems(lambda n, o: out.__setitem__(n, np.array(o)) if isinstance(o, h5py.Dataset) else None)
        return out
    da, db = datasets(os.path.join(a, "fields.h5")), datasets(os.path.join(b, "fields.h5"))
    diff = [k for k in sorted(set(da) | set(db)) if k not in da or k not in db
            or da[k].shape != db[k].shape or da[k].tobytes() != db[k].tobytes()]
    expect(not diff, f"{what}: the {len(da)} datasets of fields.h5 identical bit for bit"
           + (f"; differ: {diff[:6]}" if diff else ""))
    t = [k for k in da if k.endswith("tension1_over_Gs")]
    expect(t and all(np.abs(da[k]).max() > 1e-3 for k in t if not k.startswith("frame0/")),
           f"{what}: every frame after t = 0 has non-zero tensions ({len(t)} frames)")


def same_outputs(a, b, what):
    """Every file of the two output directories: the same set of files, each byte for
    byte (history.csv, fields.xdmf, profiles), fields.h5 dataset by dataset (its bytes
    differ: a resume unlinks the frames after the checkpoint), summary.json equal in every
    value but timings."""
    def files(d):
        out = set()
        for root, _, names in os.walk(d):
            for n in names:
                out.add(os.path.relpath(os.path.join(root, n), d))
        return out
    fa, fb = files(a), files(b)
    expect(fa == fb, f"{what}: the same {len(fa)} files" + ("" if fa == fb else f"; only in one: {sorted(fa ^ fb)}"))
    for f in sorted(fa - {"summary.json", "fields.h5"}):
        expect(open(os.path.join(a, f), "rb").read() == open(os.path.join(b, f), "rb").read(),
               f"{what}: {f} identical byte for byte")
    pa, pb = sorted(os.listdir(os.path.join(a, "profiles"))), sorted(os.listdir(os.path.join(b, "profiles")))
    expect(pa == pb and all(open(os.path.join(a, "profiles", f), "rb").read()
                            == open(os.path.join(b, "profiles", f), "rb").read() for f in pa),
           f"{what}: the {len(pa)} frame profiles identical")
    same_h5(a, b, what)
    sa, sb = summary(a), summary(b)
    diff = [k for k in set(sa) | set(sb) if not any(n in k for n in NOT_RESULTS)
            and sa.get(k) != sb.get(k)]
    expect(not diff, f"{what}: summary.json equal in every result ({len(sa)} keys)"
           + (f"; differ: {[(k, sa.get(k), sb.get(k)) for k in diff]}" if diff else ""))


class Hold:
    """A run that waits at a known point (the fault hooks, src/io/fault_hooks.h and
    src/driver/time_loop.cpp), so that a test's signal or second run lands there on any
    machine, fast or loaded (issue 36: a signal sent at a history row raced the run, which
    could end first). after_step=N: the run waits after step N until a stop signal (or
    release()); slow_step=N: step N + 1 waits (a first signal does not end it);
    lock_delay=S: the run waits S seconds between opening DIR/.lock and locking it (or
    until release()). wait(p) returns once the run (process @p p) is waiting, and fails
    the check if @p p ended first; only the run writing into @p out_dir holds, if given."""

    def __init__(self, after_step=None, slow_step=None, lock_delay=None, out_dir=None):
        import atexit
        import shutil
        self._dir = tempfile.mkdtemp(prefix="capsule_hold_")
        atexit.register(shutil.rmtree, self._dir, True)
        self.marker = os.path.join(self._dir, "waiting")
        self.release_file = os.path.join(self._dir, "release")
        self.vars = dict(CAPSULE_FAULT_MARKER=self.marker, CAPSULE_FAULT_RELEASE_FILE=self.release_file)
        for key, value in (("CAPSULE_FAULT_HOLD_AFTER_STEP", after_step),
                           ("CAPSULE_FAULT_SLOW_STEP", slow_step),
                           ("CAPSULE_FAULT_LOCK_DELAY_SECONDS", lock_delay),
                           ("CAPSULE_FAULT_HOLD_DIR", out_dir)):
            if value is not None:
                self.vars[key] = str(value)

    def env(self, base=None):
        """The environment of the held run: @p base (default os.environ) with the hooks."""
        return dict(base if base is not None else os.environ, **self.vars)

    def wait(self, p, what="the run"):
        """Until the run is waiting (its marker exists); False, with a failed check, if
        @p p ended first."""
        import time
        while not os.path.exists(self.marker):
            if p.poll() is not None:
                expect(False, f"{what} ended (exit {p.returncode}) before its hold")
                return False
            time.sleep(0.005)
        return True

    def release(self):
        """Ends the hold (the run goes on)."""
        open(self.release_file, "w").close()


def check_resume():
    """Checkpoint and resume (issue 9): for Euler, Heun and RKC on the membrane and the
    shell wall, a run killed by SIGKILL at a random step (checkpoints every 0.1 of flow
    time, frames every 0.05, so the kill lands between checkpoints with frames written
    after the last one) and resumed with --resume gives history.csv, fields.xdmf and the
    profiles identical byte for byte, and summary.json equal in every result, to the run
    that was never stopped (and that wrote no checkpoints). Then: SIGTERM writes a
    checkpoint and `capsule resume DIR` completes the run identically; a checkpoint of
    another scene is refused naming the key; a corrupt one is refused; --resume without a
    checkpoint exits 1."""
    import random
    import signal
    import time
    seed = int(os.environ.get("CAPSULE_RESUME_SEED", random.randrange(1 << 30)))
    rng = random.Random(seed)
    print(f"random kill steps with seed {seed} (CAPSULE_RESUME_SEED to repeat)")
    base = dict(time__t_end=1.0, output__fields_interval=0.05)
    for name, mesh, extra in RESUME_CASES:
        args = sets(capsule__mesh=mesh, **base, **extra)
        with tempfile.TemporaryDirectory() as td:
            ref, cut = os.path.join(td, "ref"), os.path.join(td, "cut")
            r = run("--out", ref, *args)
            expect(r.returncode == 0, f"{name}: reference run")
            times = [float(h["t"]) for h in history(ref)]
            rows = [i for i, t in enumerate(times) if 0.15 <= t <= 0.85]
            k = rng.choice(rows)
            ck = sets(output__checkpoint_interval=0.1)
            hold = Hold(after_step=k)  # killed between steps k and k + 1
            p = subprocess.Popen([CAPSULE, "run", SCENE, "--no-progress", "--out", cut,
                                  *args, *ck], stdout=subprocess.DEVNULL, env=hold.env())
            hist = os.path.join(cut, "history.csv")
            hold.wait(p, name)
            p.send_signal(signal.SIGKILL)
            p.wait()
            n_cut = len(open(hist).readlines()) - 1
            expect(p.returncode == -signal.SIGKILL and not os.path.exists(os.path.join(cut, "summary.json")),
                   f"{name}: killed by SIGKILL at history row {n_cut} of {len(times)} (t = {times[min(n_cut, len(times) - 1)]:.3f})")
            r = run("--out", cut, *args, *ck, "--resume")
            expect(r.returncode == 0 and "resumed from the checkpoint" in r.stdout,
                   f"{name}: resumed ({r.stdout.split('resumed from the checkpoint at ')[-1].split(' in ')[0]})")
            same_outputs(cut, ref, name)
            expect(not os.path.exists(os.path.join(cut, "checkpoint")),
                   f"{name}: the completed run removed its checkpoint")
    # SIGTERM: checkpoint on the signal, then `capsule resume DIR`.
    args = sets(capsule__mesh="icosphere:1280", **base, time__scheme="rkc", time__tolerance=1e-5)
    with tempfile.TemporaryDirectory() as td:
        ref, cut = os.path.join(td, "ref"), os.path.join(td, "cut")
        expect(run("--out", ref, *args).returncode == 0, "SIGTERM case: reference run")
        hold = Hold(after_step=20)
        p = subprocess.Popen([CAPSULE, "run", SCENE, "--no-progress", "--out", cut, *args],
                             stdout=subprocess.PIPE, text=True, env=hold.env())
        hold.wait(p)
        p.send_signal(signal.SIGTERM)
        out, _ = p.communicate()
        expect(p.returncode == 143 and "capsule resume" in out and
               os.path.exists(os.path.join(cut, "checkpoint", "latest")),
               "SIGTERM: exit 143, a checkpoint, and the message says how to resume")
        r = subprocess.run([CAPSULE, "resume", cut, "--no-progress"], capture_output=True, text=True)
        print(r.stdout, r.stderr)
        expect(r.returncode == 0, "capsule resume DIR completes the run")
        same_outputs(cut, ref, "SIGTERM + capsule resume")
        # Refusals: another scene, a corrupt checkpoint, no checkpoint.
        cut = os.path.join(td, "cut2")
        hold = Hold(after_step=20)
        p = subprocess.Popen([CAPSULE, "run", SCENE, "--no-progress", "--out", cut, *args],
                             stdout=subprocess.DEVNULL, env=hold.env())
        hold.wait(p)
        p.send_signal(signal.SIGTERM)
        p.wait()
        hist_before = open(os.path.join(cut, "history.csv"), "rb").read()
        r = run("--out", cut, *args, *sets(flow__Ca_s=0.5), "--resume")
        expect(r.returncode == 1 and "flow.Ca_s: checkpoint 0.6, this scene 0.5" in r.stderr,
               "a checkpoint of another Ca_s is refused, naming flow.Ca_s and both values")
        expect(open(os.path.join(cut, "history.csv"), "rb").read() == hist_before,
               "the refused resume left the output untouched")
        cdir = os.path.join(cut, "checkpoint")
        binf = [f for f in os.listdir(cdir) if f.endswith(".bin")][0]
        data = open(os.path.join(cdir, binf), "rb").read()
        open(os.path.join(cdir, binf), "wb").write(data[:-100] + bytes(100))
        r = run("--out", cut, *args, "--resume")
        expect(r.returncode == 1 and "corrupt" in r.stderr, "a corrupt checkpoint is refused")
        r = run("--out", os.path.join(td, "empty"), *args, "--resume")
        expect(r.returncode == 1 and "no checkpoint" in r.stderr,
               "--resume without a checkpoint exits 1")
    # Under mpirun -n 2 (membrane; the wall partition is deterministic): SIGTERM, then
    # `mpirun -n 2 capsule resume`; a serial resume of it is refused.
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    mpi = ["mpirun", "-n", "2", "--oversubscribe"]
    args = sets(capsule__mesh="icosphere:1280", time__t_end=2.0, time__scheme="heun",
                output__fields_interval=0.05)
    with tempfile.TemporaryDirectory() as td:
        ref, cut = os.path.join(td, "ref"), os.path.join(td, "cut")
        r = subprocess.run([*mpi, CAPSULE, "run", SCENE, "--no-progress", "--out", ref, *args],
                           capture_output=True, text=True, env=env)
        expect(r.returncode == 0, "mpirun -n 2: reference run")
        hold = Hold(after_step=40)
        p = subprocess.Popen([*mpi, CAPSULE, "run", SCENE, "--no-progress", "--out", cut, *args],
                             stdout=subprocess.DEVNULL, env=hold.env(env))
        hold.wait(p)
        p.send_signal(signal.SIGTERM)
        p.wait()
        ck = os.listdir(os.path.join(cut, "checkpoint"))
        expect(sorted(f for f in ck if f.endswith(".bin"))[-1].endswith("rank1.bin"),
               f"mpirun -n 2: SIGTERM wrote one checkpoint part per rank ({sorted(ck)})")
        r = run("--out", cut, *args, "--resume")
        expect(r.returncode == 1 and "2 MPI rank" in r.stderr,
               "a 2-rank checkpoint resumed on 1 rank is refused, saying so")
        r = subprocess.run([*mpi, CAPSULE, "resume", cut, "--no-progress"], capture_output=True,
                           text=True, env=env)
        print(r.stdout, r.stderr)
        expect(r.returncode == 0, "mpirun -n 2 capsule resume completes the run")
        same_outputs(cut, ref, "mpirun -n 2 SIGTERM + resume")


def check_characterize():
    """`capsule characterize` (Sec. V) on the paper's Koleva & Rehage capsule (ell = 163
    um, G_s = 0.219 N/m, folds of 10.4-12.9 um) with Eq. 28: the thickness h = alpha ell
    with alpha = (lambda_e / (2.5 ell))^2 and M_b = E h^3 / (12 (1 - nu^2)), E = 2 G (1 +
    nu), G = G_s / h (Eq. 13), computed here independently, and the paper's published
    h = 107-163 nm (its M_b "0.8-1.9e-3 N.m" is 0.82-1.95e-15 N m: a units slip of 1e-12
    in the paper). D12 input: Ca_s by the shipped curve, G_s = mu gamma_dot ell / Ca_s;
    ranges propagate; bad inputs exit 1 naming the input."""
    cmd = [CAPSULE, "characterize", "--radius", "163e-6", "--Gs", "0.219",
           "--wavelength", "10.4e-6:12.9e-6", "--wavelength-law", "eq28", "--json"]
    r = subprocess.run(cmd, capture_output=True, text=True)
    print(r.stdout, r.stderr)
    expect(r.returncode == 0, "Koleva & Rehage example runs")
    j = json.loads(r.stdout)
    ell, Gs, nu = 163e-6, 0.219, 0.5
    for lam, key in ((10.4e-6, "lo"), (12.9e-6, "hi")):
        a = (lam / (2.5 * ell)) ** 2
        h = a * ell
        E = 2 * (Gs / h) * (1 + nu)
        Mb = E * h ** 3 / (12 * (1 - nu ** 2))
        ekey = "hi" if key == "lo" else "lo"  # E = 3 G_s / h falls as h grows
        expect(abs(j["alpha"][key] / a - 1) < 1e-9 and abs(j["thickness"][key] / h - 1) < 1e-9
               and abs(j["E"][ekey] / E - 1) < 1e-9 and
               abs(j["bending_modulus"][key] / Mb - 1) < 1e-9,
               f"lambda_e = {lam * 1e6} um: alpha = {a:.4g}, h = {h * 1e9:.1f} nm, M_b = {Mb:.3g} N m (Eqs. 28, 13)")
    expect(abs(j["thickness"]["lo"] * 1e9 - 107) < 1.5 and abs(j["thickness"]["hi"] * 1e9 - 163) < 1.5,
           f"h = {j['thickness']['lo'] * 1e9:.1f}-{j['thickness']['hi'] * 1e9:.1f} nm vs the paper's 107-163 nm")
    expect("Ca_s" not in j and j["G_s"]["value"] == 0.219, "G_s given: no Ca_s invented")
    # D12 in the small-deformation range: Ca_s from the curve agrees with Eq. 29 to a few %.
    r = subprocess.run([CAPSULE, "characterize", "--radius", "1e-4", "--viscosity", "1",
                        "--shear-rate", "10", "--D12", "0.05:0.06", "--json"], capture_output=True, text=True)
    print(r.stdout, r.stderr)
    expect(r.returncode == 0, "D12 input runs")
    j = json.loads(r.stdout)
    ca = j["Ca_s"]
    expect(ca["lo"] < ca["value"] < ca["hi"] and abs(ca["value"] / (12 / 25 * 0.055) - 1) < 0.15,
           f"Ca_s = {ca['value']:.4g} ({ca['lo']:.4g}-{ca['hi']:.4g}) vs Eq. 29 {12 / 25 * 0.055:.4g}")
    expect(abs(j["G_s"]["value"] - 1 * 10 * 1e-4 / ca["value"]) / j["G_s"]["value"] < 1e-12
           and j["G_s"]["lo"] < j["G_s"]["hi"], "G_s = mu gamma_dot ell / Ca_s with its range")
    bad = [(["--radius", "-1", "--Gs", "0.2"], "--radius"),
           (["--radius", "1e-4", "--viscosity", "1", "--shear-rate", "1", "--axes", "1,2"], "L1"),
           (["--radius", "1e-4", "--viscosity", "1", "--shear-rate", "1", "--D12", "0.95"], "beyond"),
           (["--radius", "1e-4", "--D12", "0.1"], "--viscosity"),
           (["--radius", "1e-4", "--Gs", "0.2", "--wavelength", "abc"], "--wavelength"),
           (["--radius", "1e-4", "--Gs", "0.2", "--wavelength", "2e-5", "--poisson", "0.7",
             "--wavelength-law", "eq28"], "Poisson"),
           # Issue 20, items 8-9: no finite answer, a wall thicker than the capsule, the
           # midpoint of a range named as if given.
           (["--radius", "1e-4", "--viscosity", "1", "--shear-rate", "1", "--axes", "1,1"], "undeformed"),
           (["--radius", "1e300", "--viscosity", "1e300", "--shear-rate", "1e300", "--D12", "0.2"], "no finite answer"),
           (["--radius", "1e-4", "--viscosity", "1", "--shear-rate", "10", "--D12", "0.2",
             "--wavelength", "1"], "thicker than the capsule"),
           (["--radius", "1e-4", "--Gs", "0.2", "--wavelength", "8e-5", "--wavelength-law", "eq28"],
            "do not wrinkle"),
           (["--radius", "1e-4", "--viscosity", "1", "--shear-rate", "10", "--D12", "0.39:0.45"],
            "upper end D12 = 0.45")]
    for args, word in bad:
        r = subprocess.run([CAPSULE, "characterize", *args], capture_output=True, text=True)
        expect(r.returncode == 1 and word in r.stderr and "0.42" not in r.stderr,
               f"{' '.join(args)}: exit 1 naming {word!r}")


def check_wrinkle_study_jobs():
    """The wrinkle study's job lists (issue 10): `demos/wrinkles/study jobs` writes one
    independent, resumable command per run; GNU parallel runs them (2 at once); `study
    list` then reports them done, a second pass skips them (writes no file), the
    Slurm array script is valid bash with one task per run, and `capsule wrinkles`
    analyses a finished run."""
    import shutil
    import time
    study = os.path.join(ROOT, "demos", "wrinkles", "study")
    if not shutil.which("parallel"):
        expect(False, "GNU parallel is installed (scripts/install-deps.sh)")
    with tempfile.TemporaryDirectory() as td:
        env = dict(os.environ, CAPSULE_BIN=os.path.abspath(CAPSULE), OMP_NUM_THREADS="1")
        r = subprocess.run(["/usr/bin/python3", study, "jobs", "--list", "tiny", "--root", td],
                           capture_output=True, text=True, env=env)
        print(r.stdout, r.stderr)
        jobs = open(os.path.join(td, "jobs.txt")).read().splitlines()
        expect(r.returncode == 0 and len(jobs) == 2, f"{len(jobs)} job lines")
        t0 = time.time()
        r = subprocess.run(["parallel", "-j", "2"], input="\n".join(jobs) + "\n",
                           capture_output=True, text=True, env=env)
        print(r.stdout, r.stderr)
        expect(r.returncode == 0, f"GNU parallel ran both jobs ({time.time() - t0:.1f} s)")
        r = subprocess.run(["/usr/bin/python3", study, "list", "--list", "tiny", "--root", td],
                           capture_output=True, text=True, env=env)
        print(r.stdout)
        expect(r.stdout.count(" done ") == 2, "study list: both runs done")
        # A second pass skips them: every file of the runs untouched (no clock: a loaded
        # machine is slow, not wrong).
        def files():
            return {os.path.join(root, n): (os.stat(os.path.join(root, n)).st_mtime_ns,
                                            open(os.path.join(root, n), "rb").read())
                    for root, _, names in os.walk(td) for n in names}
        before = files()
        t0 = time.time()
        r = subprocess.run(["parallel", "-j", "2"], input="\n".join(jobs) + "\n",
                           capture_output=True, text=True, env=env)
        expect(r.returncode == 0 and files() == before,
               f"a second pass skips them: no file written ({time.time() - t0:.1f} s)")
        r = subprocess.run(["bash", "-n", os.path.join(td, "jobs.slurm")], capture_output=True, text=True)
        slurm = open(os.path.join(td, "jobs.slurm")).read()
        expect(r.returncode == 0 and "#SBATCH --array=1-2" in slurm, "jobs.slurm: bash syntax ok, --array=1-2")
        run_dir = [os.path.join(td, d) for d in os.listdir(td) if os.path.isdir(os.path.join(td, d))][0]
        r = subprocess.run([CAPSULE, "wrinkles", run_dir, "--times", "0.1,0.2,0.3"], capture_output=True, text=True)
        print(r.stdout, r.stderr)
        expect(r.returncode == 0 and os.path.exists(os.path.join(run_dir, "wrinkles.json")),
               "capsule wrinkles analyses a finished run")
        r = subprocess.run([CAPSULE, "wrinkles", run_dir, "--times", "7"], capture_output=True, text=True)
        expect(r.returncode == 1 and "no field frame at t = 7" in r.stderr, "a missing instant is named")


def check_steady_and_warnings():
    """Issue 11, first part: stop.steady_tolerance stops a run once D12 and Theta have
    settled (neo-Hookean, Ca_s = 0.6, icosphere:1280, which overshoots and settles late),
    at a D12 within 1 % of the same run continued to t = 16; a run that is not steady at
    t_end says so; a Hooke membrane at Ca_s = 0.01 (compressive tensions, it buckles:
    Lac et al. 2004) warns and advises the shell; a thin shell on a coarse mesh warns
    that its wrinkles are not resolved; a Hooke membrane at Ca_s = 0.01 on icosphere:1280
    warns of mesh-scale buckling by t = 4; a volume drift above 1 % warns; the default demo
    gets none of the model warnings. Warnings are printed and in summary.json."""
    base = sets(capsule__mesh="icosphere:320", time__scheme="rkc", time__tolerance=1e-3,
                output__fields="false")
    with tempfile.TemporaryDirectory() as d:
        fine = sets(capsule__mesh="icosphere:1280")
        r = run("--out", d, *base, *fine, *sets(capsule__law="neo_hookean", time__t_end=30,
                                                 stop__steady_tolerance=1e-3))
        s = summary(d)
        expect(r.returncode == 0 and "steady" in s.get("stopped", "") and s["t"] < 30,
               f"neo-Hookean Ca_s = 0.6 stopped steady at t = {s['t']:.2f}, D12 = {s['D12']:.5f}")
        d12_steady = s["D12"]
        r = run("--out", d, *base, *fine, *sets(capsule__law="neo_hookean", time__t_end=16))
        s = summary(d)
        expect(abs(d12_steady / s["D12"] - 1) < 0.01,
               f"within 1 % of D12 = {s['D12']:.5f} at t = 16 ({100 * (d12_steady / s['D12'] - 1):+.2f} %)")
        r = run("--out", d, *base, *sets(capsule__law="neo_hookean", time__t_end=4))
        s = summary(d)
        expect(any("not steady" in w for w in s["warnings"]) and "not steady" in r.stdout,
               f"t_end = 4 (overshoot): warns 'not steady' (D12 change {s['D12_change_last_unit_time']:+.2g})")
        r = run("--out", d, *base, *sets(flow__Ca_s=0.01, time__t_end=2))
        s = summary(d)
        expect(any("compressive tensions" in w and "shell" in w for w in s["warnings"])
               and s["compressed_area_fraction"] > 0.1 and s["min_tension_over_Gs"] < 0,
               f"Hooke membrane Ca_s = 0.01: compressive tensions on {100 * s['compressed_area_fraction']:.0f} % "
               f"(min {s['min_tension_over_Gs']:.3g} G_s), advice: the shell")
        # Mesh-scale buckling (issue text: the Hooke membrane at Ca_s = 0.01 on
        # icosphere:1280 buckles from gamma_dot t ~ 1.1, D12 +11 % by t = 4).
        r = run("--out", d, *base, *fine, *sets(flow__Ca_s=0.01, time__t_end=4))
        s = summary(d)
        expect(any("mesh-scale buckling" in w for w in s["warnings"])
               and s["mesh_roughness"] > 4 * s["mesh_roughness_t0"],
               f"Hooke membrane Ca_s = 0.01 (icosphere:1280) to t = 4: mesh-scale buckling "
               f"warned (roughness {s['mesh_roughness']:.3g}, {s['mesh_roughness'] / s['mesh_roughness_t0']:.1f}x)")
        r = run("--out", d, *base, *fine, *sets(flow__Ca_s=0.6, time__t_end=4))
        s = summary(d)
        expect(not any("compressive" in w or "buckling" in w for w in s["warnings"]),
               f"Hooke membrane Ca_s = 0.6 (icosphere:1280): no compression or buckling warning "
               f"(fraction {s['compressed_area_fraction']:.3f}, roughness "
               f"{s['mesh_roughness'] / s['mesh_roughness_t0']:.2f}x)")
        r = run("--out", d, *base, *sets(flow__Ca_s=0.1, capsule__wall="shell", capsule__thickness=0.01,
                                          time__t_end=2))
        s = summary(d)
        expect(any("not resolved" in w for w in s["warnings"]),
               "shell alpha = 0.01 on icosphere:320: wrinkles not resolved by the mesh")
        # Volume drift above 1 %: explicit Euler on icosphere:320 to t = 12 (measured -1.5 %).
        r = run("--out", d, *sets(capsule__mesh="icosphere:320", time__t_end=12,
                                  output__fields="false"))
        s = summary(d)
        expect(any("volume changed" in w for w in s["warnings"]) and s["volume_rel_change"] < -0.01,
               f"volume drift {100 * s['volume_rel_change']:+.2f} % warned")
        # The default demo: only the 'not steady' warning (D12 -0.37 % over the last unit).
        r = run("--out", d, *sets(output__fields="false"))
        s = summary(d)
        expect(r.returncode == 0 and all("not steady" in w for w in s["warnings"]),
               f"default demo: no model warning ({s['warnings']})")


def check_p2_membrane():
    """capsule.element = "p2" end to end (curved six-node triangles, P2 load, P2 Stokeslet):
    the Hooke capsule at Ca_s = 0.6 on P2 icosphere:320 (RKC, tolerance 1e-2) to
    gamma_dot t = 4 against D12* = 0.409537, the Richardson extrapolation of the P1
    icosphere 1280/5120/20480 runs (docs/speed_accuracy_orders.csv, an independent
    computation on flat triangles); ParaView output as Triangle_6; the same history on
    two MPI ranks; P2 with the shell or the vertex far rule refused."""
    ref = None
    with open(os.path.join(ROOT, "docs", "speed_accuracy_orders.csv")) as f:
        for row in csv.DictReader(f):
            if row["wall"] == "membrane" and row["extrapolated"]:
                ref = float(row["extrapolated"])
    expect(ref is not None and abs(ref - 0.4095) < 1e-3, f"P1 reference D12* = {ref}")
    with tempfile.TemporaryDirectory() as d:
        r = run("--out", d, *sets(capsule__element='"p2"', capsule__mesh='"icosphere:320"',
                                  time__scheme='"rkc"', time__tolerance=1e-2,
                                  output__fields_interval=1))
        expect(r.returncode == 0, "P2 run succeeds")
        s = summary(d)
        err = abs(s["D12"] / ref - 1)
        # Measured: 0.065 % (P1 needs icosphere:5120 for 0.1 %).
        expect(s["element"] == "p2" and err < 1.5e-3,
               f"P2 icosphere:320: D12 = {s['D12']:.5f}, {100 * err:.3f} % from D12* < 0.15 %")
        xdmf = open(os.path.join(d, "fields.xdmf")).read()
        expect('TopologyType="Triangle_6"' in xdmf and f'{s["n_elements"]} 6"' in xdmf,
               "fields.xdmf: Triangle_6 topology")
        expect(s["n_nodes"] == 642, "642 nodes (162 vertices + 480 mid-edge)")
        # An independent XDMF reader (meshio, the VTK node order of triangle6) sees the
        # curved cells with their mid-edge nodes at the midpoints of their edges.
        import meshio
        import numpy as np
        with meshio.xdmf.TimeSeriesReader(os.path.join(d, "fields.xdmf")) as rd:
            pts, cells = rd.read_points_cells()
            t_last, pdata, cdata = rd.read_data(rd.num_steps - 1)
        tri6 = [c.data for c in cells if c.type == "triangle6"]
        expect(len(tri6) == 1 and tri6[0].shape == (320, 6), "meshio reads 320 triangle6 cells")
        c6 = tri6[0]
        worst = 0.0
        for a, b, mid in ((0, 1, 3), (1, 2, 4), (2, 0, 5)):
            e = np.linalg.norm(pts[c6[:, a]] - pts[c6[:, b]], axis=1)
            off = np.linalg.norm(pts[c6[:, mid]] - 0.5 * (pts[c6[:, a]] + pts[c6[:, b]]), axis=1)
            worst = max(worst, float(np.max(off / e)))
        expect(worst < 0.1, f"mid-edge nodes within {worst:.3f} edge lengths of their edge midpoints")
        expect(abs(t_last - 4) < 1e-9 and pdata["displacement"].shape == (642, 3)
               and cdata["tension1_over_Gs"][0].shape[0] == 320, "last frame's fields")
    with tempfile.TemporaryDirectory() as d:
        # Small deformation: D12 -> (25/12) Ca_s (Eq. 29; Barthes-Biesel & Rallison 1981).
        r = run("--out", d, *sets(capsule__element='"p2"', capsule__mesh='"icosphere:320"',
                                  flow__Ca_s=0.01, time__t_end=0.4, time__scheme='"rkc"',
                                  time__tolerance=1e-4, output__fields="false"))
        s = summary(d)
        ref = 25 / 12 * 0.01
        expect(r.returncode == 0 and abs(s["D12"] / ref - 1) < 0.01,
               f"P2 icosphere:320, Ca_s = 0.01: D12 = {s['D12']:.6f}, "
               f"{100 * (s['D12'] / ref - 1):+.2f} % from (25/12) Ca_s (within 1 %)")
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               OMP_NUM_THREADS="1")
    short = sets(capsule__element='"p2"', capsule__mesh='"icosphere:320"', time__scheme='"heun"',
                 time__t_end=0.3, output__fields="false")
    with tempfile.TemporaryDirectory() as d1, tempfile.TemporaryDirectory() as d2:
        r1 = run("--out", d1, *short)
        cmd = ["mpirun", "-n", "2", "--oversubscribe", CAPSULE, "run", SCENE, "--no-progress",
               "--out", d2, *short]
        r2 = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=300)
        print(r2.stdout, r2.stderr)
        h1, h2 = history(d1), history(d2)
        same = r1.returncode == 0 and r2.returncode == 0 and len(h1) == len(h2) and all(
            abs(float(a["D12"]) - float(b["D12"])) < 1e-12 for a, b in zip(h1, h2))
        expect(same, "P2 Heun: the same D12 history on 1 and 2 MPI ranks")
    with tempfile.TemporaryDirectory() as d:
        r = run("--out", d, *sets(capsule__element='"p2"', capsule__wall='"shell"',
                                  capsule__thickness=0.01))
        expect(r.returncode == 1 and "capsule.element" in r.stderr, "P2 shell refused, names the key")
        r = run("--out", d, *sets(capsule__element='"p2"', fluid__far_rule='"vertex"'))
        expect(r.returncode == 1 and "fluid.far_rule" in r.stderr, "P2 vertex rule refused")
        r = run("--out", d, *sets(capsule__element='"p3"'))
        expect(r.returncode == 1 and "capsule.element" in r.stderr, "p3 refused")


def check_auto_wall_and_goal():
    """capsule.wall = "auto" (issue 11): the Hooke membrane where bending changes D12 by
    less than goal.tolerance/3 by the measured relation of data/bending_effect.json
    (fitted to the shell/membrane pairs of docs/shear_shell.csv), the shell where it does
    not, below the buckling limit Ca_sL, and for the wrinkles; refusals name the key.
    time.t_end = "steady" runs until steady within time.t_max."""
    be = json.load(open(os.path.join(ROOT, "data", "bending_effect.json")))
    base = sets(capsule__mesh='"icosphere:320"', capsule__wall='"auto"', time__t_end=0.05,
                output__fields="false")
    with tempfile.TemporaryDirectory() as d:
        r = run("--out", d, *base, *sets(capsule__thickness=0.05, flow__Ca_s=0.6))
        s = summary(d)
        est = be["A"] * 0.05 ** 2 * 0.6 ** -be["b"]
        expect(r.returncode == 0 and s["wall_choice"]["wall"] == "membrane"
               and abs(s["wall_choice"]["bending_effect_estimate"] / est - 1) < 1e-9
               and s["model"] == "membrane/hooke" and "auto -> membrane" in r.stdout,
               f"alpha 0.05, Ca_s 0.6, tolerance 1e-2: membrane (bending ~{est:.2g})")
        # Above Ca_sL (0.6 for Hooke): alpha = 0.15 at Ca_s = 0.8 changes D12 by ~1 % by
        # the fit (the measured pair alpha = 0.15, Ca_s = 1/3 differs by 1.6 %): over 1e-3/3.
        r = run("--out", d, *base, *sets(capsule__thickness=0.15, flow__Ca_s=0.8, goal__tolerance=1e-3,
                                                       goal__plan="false"))
        s = summary(d)
        expect(r.returncode == 0 and s["wall_choice"]["wall"] == "shell" and s["model"].startswith("shell")
               and "bending changes" in s["wall_choice"]["reason"],
               f"alpha 0.15, Ca_s 0.8, tolerance 1e-3: shell by bending ({s['wall_choice']['bending_effect_estimate']:.3g})")
        r = run("--out", d, *base, *sets(capsule__thickness=0.01, flow__Ca_s=0.1))
        s = summary(d)
        expect(r.returncode == 0 and s["wall_choice"]["wall"] == "shell" and "buckling" in s["wall_choice"]["reason"],
               "Ca_s 0.1 (below Ca_sL): shell")
        r = run("--out", d, *base, *sets(flow__Ca_s=0.1))
        s = summary(d)
        expect(r.returncode == 0 and s["wall_choice"]["wall"] == "membrane" and "no capsule.thickness" in s["wall_choice"]["reason"],
               "Ca_s 0.1 without a thickness: membrane, and it says why")
        r = run("--out", d, *base, *sets(goal__quantity='"wrinkle_wavelength"'))
        expect(r.returncode == 1 and "capsule.thickness" in r.stderr, "wrinkles without a thickness: refused")
        r = run("--out", d, *base, *sets(capsule__law='"neo_hookean"'))
        expect(r.returncode == 1 and "capsule.law" in r.stderr, "auto with another law: refused")
        r = run("--out", d, *sets(goal__at=2, time__t_end=3))
        expect(r.returncode == 1 and "goal.at" in r.stderr, "goal.at and time.t_end both: refused")
        r = run("--out", d, *sets(goal__quantity='"D13"'))
        expect(r.returncode == 1 and "goal.quantity" in r.stderr, "unknown goal.quantity: refused")
        # Until steady: Hooke Ca_s = 0.6, icosphere:1280 (on icosphere:320 the volume
        # drifts by 5 % before it settles), RKC; default steady tolerance 1e-3.
        r = run("--out", d, *sets(time__t_end='"steady"',
                                  time__scheme='"rkc"', time__tolerance=1e-3, output__fields="false"))
        s = summary(d)
        expect(r.returncode == 0 and "steady" in s.get("stopped", "") and s["t"] < 30
               and s["goal"]["at"] == "steady",
               f"time.t_end = \"steady\": stopped steady at t = {s['t']:.2f} (bound 30)")


def check_plan():
    """capsule plan (issue 11): pilots calibrate the error model, the pick is the cheapest
    candidate predicted within half the tolerance, and its achieved error against an
    independent finer run (P2 icosphere:1280, RKC 1e-4) is within goal.tolerance;
    capsule run on a scene with a [goal] runs the pick and writes error_estimate; keys
    fixed in the scene are kept and a fixed setting that cannot meet the goal gets the
    warning; no [goal] and a wrinkle goal are refused by capsule plan."""
    with tempfile.TemporaryDirectory() as d:
        scene = os.path.join(d, "plan.toml")
        with open(scene, "w") as f:
            f.write('[capsule]\nwall = "membrane"\n[flow]\nCa_s = 0.6\n[output]\nfields = false\n'
                    '[goal]\nquantity = "D12"\ntolerance = 1e-3\nat = 0.3\n')
        out = os.path.join(d, "p")
        cmd = [CAPSULE, "plan", scene, "--out", out]
        r = subprocess.run(cmd, capture_output=True, text=True)
        print("$", " ".join(cmd), "->", r.returncode)
        print(r.stdout, r.stderr, sep="")
        p = json.load(open(os.path.join(out, "plan.json")))
        c = p["candidates"]
        meets = [x for x in c if x["error"] <= p["safety"] * 1e-3]
        cheapest = min(meets, key=lambda x: x["seconds"])
        # 27 candidates: (4 P2 + 5 P1 meshes) x 3 tolerances; the P1 icosphere:20480 and
        # :81920 and the P2 :5120 ones with the treecode far field (issue 22).
        tree = sorted(x["setting"].split(" rkc")[0] for x in c if x["far_field"] == "treecode")
        expect(r.returncode == 0 and len(p["pilots"]) == 5 and len(c) == 27
               and p["chosen"]["setting"] == cheapest["setting"] and "pick:" in r.stdout
               and p["safety"] == 1.0
               and set(tree) == {"p1 icosphere:20480", "p1 icosphere:81920", "p2 icosphere:5120"},
               f"plan: 5 pilots, 27 candidates ({len(tree)} with the treecode), pick {p['chosen']['setting']} = the cheapest "
               f"predicted within the tolerance ({p['pilot_seconds']:.1f} s of pilots)")
        # capsule run on the scene: plans, runs the pick, estimates its error.
        run_dir = os.path.join(d, "r")
        r = run("--out", run_dir, scene=scene)
        s = summary(run_dir)
        expect(r.returncode == 0 and s["plan"]["chosen"] == p["chosen"]["setting"]
               and s["mesh"] == p["chosen"]["mesh"] and s["element"] == p["chosen"]["element"]
               and s["error_estimate"]["value"] > 0 and "error estimate" in r.stdout,
               f"run: the pick ran, error estimate {s['error_estimate']['value']:.2g} "
               f"({s['error_estimate']['method']})")
        # Against an independent finer run (not one of the plan's settings).
        ref_dir = os.path.join(d, "ref")
        r = run("--out", ref_dir, *sets(goal__plan="false", capsule__element='"p2"',
                                        capsule__mesh='"icosphere:1280"', time__scheme='"rkc"',
                                        time__tolerance=1e-4), scene=scene)
        achieved = abs(s["D12"] / summary(ref_dir)["D12"] - 1)
        expect(r.returncode == 0 and achieved <= 1e-3,
               f"achieved error {achieved:.2g} <= goal.tolerance 1e-3 (predicted "
               f"{p['chosen']['predicted_error']:.2g}, estimated {s['error_estimate']['value']:.2g})")
        # Fixed keys are kept; a setting that cannot meet the goal warns.
        fixed = os.path.join(d, "f")
        r = run("--out", fixed, *sets(capsule__mesh='"icosphere:320"', capsule__element='"p1"',
                                      goal__tolerance=1e-4), scene=scene)
        s = summary(fixed)
        pf = json.load(open(os.path.join(fixed, "plan.json")))
        expect(r.returncode == 0 and all(x["mesh"] == "icosphere:320" and x["element"] == "p1"
                                         for x in pf["candidates"])
               and s["mesh"] == "icosphere:320" and "capsule.mesh" in pf["fixed"]
               and any("exceeds goal.tolerance" in w for w in s["warnings"]),
               f"fixed P1 icosphere:320 kept; its error {s['error_estimate']['value']:.2g} > 1e-4 warns")
        # Under mpirun -n 2: the pilots and the pick run on both ranks, rank 0 prints.
        env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
                   OMP_NUM_THREADS="1")
        mpi_dir = os.path.join(d, "mpi")
        cmd = ["mpirun", "-n", "2", "--oversubscribe", CAPSULE, "run", scene, "--no-progress",
               "--out", mpi_dir]
        r = subprocess.run(cmd, capture_output=True, text=True, env=env)
        print("$", " ".join(cmd), "->", r.returncode)
        print(r.stdout, r.stderr, sep="")
        s = summary(mpi_dir)
        expect(r.returncode == 0 and r.stdout.count("pick:") == 1 and s["mpi_ranks"] == 2
               and "error_estimate" in s,
               f"mpirun -n 2: planned run ({s['plan']['chosen']}), printed once")
        bare = os.path.join(d, "bare.toml")
        open(bare, "w").write('[flow]\nCa_s = 0.6\n')
        r = subprocess.run([CAPSULE, "plan", bare, "--out", os.path.join(d, "b")],
                           capture_output=True, text=True)
        expect(r.returncode == 1 and "[goal]" in r.stderr, "plan without a [goal]: refused")
        r = subprocess.run([CAPSULE, "plan", scene, "--out", os.path.join(d, "w"), "--set",
                            'goal.quantity="wrinkle_wavelength"', "--set", "capsule.wall=\"shell\"",
                            "--set", "capsule.thickness=0.01"], capture_output=True, text=True)
        expect(r.returncode == 1 and "wrinkle" in r.stderr, "plan for the wrinkles: refused, says why")


def write_sphere_msh(path, scale):
    """An octahedron as a gmsh 2.2 .msh, scaled by @p scale, or flattened to z = 0."""
    pts = [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]
    tris = [(0, 2, 4), (2, 1, 4), (1, 3, 4), (3, 0, 4), (2, 0, 5), (1, 2, 5), (3, 1, 5), (0, 3, 5)]
    with open(path, "w") as f:
        f.write("$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n6\n")
        for i, p in enumerate(pts):
            x, y, z = p
            if scale == "flat":
                z *= 1e-9
            else:
                x, y, z = x * scale, y * scale, z * scale
            f.write(f"{i + 1} {x!r} {y!r} {z!r}\n")
        f.write("$EndNodes\n$Elements\n8\n")
        for i, t in enumerate(tris):
            f.write(f"{i + 1} 2 2 1 1 {t[0] + 1} {t[1] + 1} {t[2] + 1}\n")
        f.write("$EndElements\n")


def check_output_directory():
    """One run per output directory (DIR/.lock with the PID; issue 9: two runs into one
    --out corrupted history.csv): a second run into a busy directory exits 1 and leaves
    the first run's output intact; a stale lock (dead PID) is taken over; the files of an
    earlier run are removed (no stale fields or profiles beside a new history), other
    files are kept; under MPI an unwritable --out ends every rank with exit 1 (it hung)."""
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "run")
        hold = Hold(after_step=1)  # the first run holds its lock until released
        first = subprocess.Popen([CAPSULE, "run", SCENE, "--no-progress", "--out", out,
                                  *sets(time__t_end=4)], stdout=subprocess.PIPE, text=True,
                                 env=hold.env())
        hold.wait(first, "the first run")
        r = run("--out", out, *sets(time__t_end=0.1))
        expect(r.returncode == 1 and "another run" in r.stderr, "second run refused, names the lock")
        hold.release()
        first.wait()
        expect(first.returncode == 0, "the first run finishes")
        h = history(out)
        expect(abs(float(h[-1]["t"]) - 4) < 1e-9, "the first run's history is complete")
        expect(not os.path.exists(os.path.join(out, ".lock")), "the lock is released")
        with open(os.path.join(out, ".lock"), "w") as f:
            f.write("999999999\n")
        open(os.path.join(out, "notes.txt"), "w").close()
        r = run("--out", out, *sets(time__t_end=0.1, output__fields="false"))
        expect(r.returncode == 0, "a stale lock is taken over")
        left = sorted(os.listdir(out))
        expect("fields.xdmf" not in left and "fields.h5" not in left and "profiles" not in left,
               f"the earlier run's fields and profiles are gone: {left}")
        expect("notes.txt" in left, "other files are kept")
        expect(abs(float(history(out)[-1]["t"]) - 0.1) < 1e-9, "the new history")
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    cmd = ["mpirun", "-n", "2", "--oversubscribe", CAPSULE, "run", SCENE, "--no-progress",
           "--out", "/proc/capsule_no_such_dir"]
    try:
        r = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=120)
        expect(r.returncode == 1 and "cannot create" in r.stderr + r.stdout,
               "mpirun -n 2 with an unwritable --out: exit 1 with the message")
    except subprocess.TimeoutExpired:
        expect(False, "mpirun -n 2 with an unwritable --out hangs")


# --- Issue 20: the defects of the second fault-injection round, each with its test. ---
SMALL = dict(capsule__mesh="icosphere:320")


def tree_bytes(d):
    """Every file under @p d with its bytes (the lock excluded)."""
    out = {}
    for root, _, names in os.walk(d):
        for n in names:
            if n != ".lock":
                path = os.path.join(root, n)
                out[os.path.relpath(path, d)] = open(path, "rb").read()
    return out


def check_lock_race():
    """Two runs never write into one directory (issue 20, item 1). The old lock read a
    stale PID, then unlinked the lock file: a run B that had read a stale .lock removed
    the live lock of a run A taken in between, and both ran to exit 0 (deterministic with
    a delay before B's unlink). Here B opens the stale lock and waits
    (CAPSULE_FAULT_LOCK_DELAY_SECONDS, the fault-injection hook of io/directory_lock.cpp)
    while A starts and takes it (A then holds after its first step): B is released, must
    be refused, A must finish, and the history must be A's alone (every step ordered by
    the hooks, none by a clock). Then three runs started together, five times: exactly
    one runs."""
    args = ["--no-progress", *sets(**SMALL, time__t_end=30, output__fields="false")]
    with tempfile.TemporaryDirectory() as td:
        d = os.path.join(td, "rr")
        os.makedirs(d)
        open(os.path.join(d, ".lock"), "w").write("999999\n")  # stale: no such process
        hold_b = Hold(lock_delay=300)  # B waits with the stale lock open until released
        b = subprocess.Popen([CAPSULE, "run", SCENE, *args, "--out", d], env=hold_b.env(),
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        hold_b.wait(b, "run B")
        short_args = ["--no-progress", *sets(**SMALL, time__t_end=2, output__fields="false")]
        hold_a = Hold(after_step=1)  # A holds the lock after its first step until released
        a = subprocess.Popen([CAPSULE, "run", SCENE, *short_args, "--out", d], env=hold_a.env(),
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        hold_a.wait(a, "run A")
        hold_b.release()
        bo, be = b.communicate(timeout=300)
        hold_a.release()
        ao, ae = a.communicate(timeout=300)
        print(ao, ae, bo, be)
        expect(a.returncode == 0 and b.returncode == 1 and "another run" in be,
               f"the delayed run is refused while the other holds the lock (A exit {a.returncode}, B exit {b.returncode})")
        rows = open(os.path.join(d, "history.csv")).read().splitlines()
        expect(all(len(r.split(",")) == 8 for r in rows) and abs(float(rows[-1].split(",")[0]) - 2) < 1e-9,
               f"history.csv: {len(rows) - 1} well-formed rows of one run to t = 2")
        expect(not os.path.exists(os.path.join(d, ".lock")), "the lock is released at the end")
        import time
        for k in range(5):
            d = os.path.join(td, f"race{k}")
            # Each holds after its first step until released, so the one that took the
            # lock still holds it however late the others start.
            hold = Hold(after_step=1)
            ps = [subprocess.Popen([CAPSULE, "run", SCENE, *short_args, "--out", d],
                                   stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                                   env=hold.env())
                  for _ in range(3)]
            waited = time.monotonic()
            while sum(p.poll() is not None for p in ps) < 2 and time.monotonic() - waited < 120:
                time.sleep(0.01)
            hold.release()
            res = [(p.wait(timeout=300), p.stderr.read()) for p in ps]
            codes = sorted(c for c, _ in res)
            expect(codes == [0, 1, 1] and sum("another run" in e for _, e in res) == 2,
                   f"race {k}: three runs started together, one ran, two refused ({codes})")


def check_resume_refusals():
    """A refused resume changes nothing (issue 20, item 2: deleting or truncating
    history.csv or fields.h5, then `capsule resume`, was refused but removed summary.json
    and the profiles); its time-step message shows numbers, not bits (item 17); a resumed
    run's timings add up over its parts (item 16)."""
    import signal
    args = sets(**SMALL, time__t_end=20, output__checkpoint_interval=0.2)
    with tempfile.TemporaryDirectory() as td:
        base = os.path.join(td, "base")
        hold = Hold(after_step=300)
        p = subprocess.Popen([CAPSULE, "run", SCENE, "--no-progress", "--out", base, *args],
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=hold.env())
        hold.wait(p)
        p.send_signal(signal.SIGTERM)
        p.wait()
        expect(p.returncode == 143 and os.path.exists(os.path.join(base, "checkpoint", "latest")),
               "a stopped run with a checkpoint")
        import shutil
        for name, damage, word in (
                ("history.csv deleted", lambda d: os.remove(os.path.join(d, "history.csv")), "history.csv"),
                ("history.csv truncated", lambda d: open(os.path.join(d, "history.csv"), "w").close(), "history.csv"),
                ("fields.h5 deleted", lambda d: os.remove(os.path.join(d, "fields.h5")), "fields.h5"),
                ("fields.h5 truncated", lambda d: os.truncate(os.path.join(d, "fields.h5"), 1000), "fields.h5")):
            d = os.path.join(td, name.replace(" ", "_"))
            shutil.copytree(base, d)
            damage(d)
            before = tree_bytes(d)
            r = subprocess.run([CAPSULE, "resume", d, "--no-progress"], capture_output=True, text=True)
            print(r.stdout, r.stderr)
            expect(r.returncode == 1 and word in r.stderr and "nothing was changed" in r.stderr,
                   f"{name}: resume refused (exit 1) naming {word}")
            after = tree_bytes(d)
            expect(after == before, f"{name}: all {len(before)} files as they were"
                   + ("" if after == before else f" (changed: {sorted(k for k in set(before) | set(after) if before.get(k) != after.get(k))[:5]})"))
        r = run("--out", base, *args, *sets(time__dt=0.004), "--resume")
        expect(r.returncode == 1 and "dt: checkpoint 0.0" in r.stderr and "this run 0.004" in r.stderr
               and not any(len(w) == 16 and all(c in "0123456789abcdef" for c in w) for w in r.stderr.replace(",", " ").split()),
               "another dt: refused, both time steps shown as numbers")
        r = subprocess.run([CAPSULE, "resume", base, "--no-progress"], capture_output=True, text=True)
        expect(r.returncode == 0, "the undamaged run resumes to its end")
        s = summary(base)
        expect(s["loop_seconds"] >= s["this_part_loop_seconds"] and
               s["wall_seconds"] >= s["this_part_seconds"] and
               s["loop_seconds"] >= s["fluid_seconds"] + s["wall_model_seconds"] - 1e-9 and
               s["loop_seconds"] > s["this_part_loop_seconds"],
               f"timings add up over both parts: loop {s['loop_seconds']:.3f} s (this part "
               f"{s['this_part_loop_seconds']:.3f} s) >= fluid {s['fluid_seconds']:.3f} + wall "
               f"{s['wall_model_seconds']:.3f} s")


def check_hostile_environment():
    """An environment the run cannot survive is refused before the output directory is
    touched (issue 20, item 4: OMP_NUM_THREADS=100000 crashed with SIGSEGV, 50000 made
    libgomp exit 1, and both had deleted the earlier results and left a stale lock)."""
    with tempfile.TemporaryDirectory() as d:
        r = run("--out", d, *sets(**SMALL, time__t_end=0.2))
        expect(r.returncode == 0, "an earlier run's results")
        before = tree_bytes(d)
        for value in ("100000", "50000", "abc", "0", "4,100000"):
            env = dict(os.environ, OMP_NUM_THREADS=value)
            r = subprocess.run([CAPSULE, "run", SCENE, "--no-progress", "--out", d,
                                *sets(**SMALL, time__t_end=0.2)], capture_output=True, text=True,
                               env=env, timeout=120)
            print(r.stderr)
            expect(r.returncode == 1 and "OMP_NUM_THREADS" in r.stderr,
                   f"OMP_NUM_THREADS={value}: refused (exit 1), naming it")
            expect(tree_bytes(d) == before and not os.path.exists(os.path.join(d, ".lock")),
                   f"OMP_NUM_THREADS={value}: the earlier results untouched, no lock left")
        env = dict(os.environ, OMP_NUM_THREADS="2")
        r = subprocess.run([CAPSULE, "run", SCENE, "--no-progress", "--out", d,
                            *sets(**SMALL, time__t_end=0.2)], capture_output=True, text=True, env=env)
        expect(r.returncode == 0, "OMP_NUM_THREADS=2 runs")


def check_viscosity_contrast():
    """flow.viscosity_ratio (issue 21): values outside [0.05, 20] and the vertex far rule
    refused with the reason; the initial deformation rate of a spherical capsule follows the drop factor
    5/(3 + 2 lambda) of the strain (Taylor 1932; Rallison 1984, Annu. Rev. Fluid Mech. 16:
    with no load at t = 0 the wall moves as a drop's surface, the rotation unchanged), so
    D12 after the first step at lambda = 5 is 5/13 of lambda = 1's (P1 and curved P2); a run killed and
    resumed gives the same files byte for byte (the GMRES warm start is in the
    checkpoint); mpirun -n 2 gives the serial history. And the small-deformation theory
    of Barthes-Biesel & Rallison 1981 (J. Fluid Mech. 113; recovered by Regazzi & Leonetti
    2026, arXiv:2602.15626): the steady deformation of a capsule at leading order in
    Ca_s does not depend on lambda (unlike a drop's), so at Ca_s = 0.01 D12 at lambda = 0.2
    and 5 equals lambda = 1's on the same mesh (measured 0.14 % and 0.7 % apart on
    icosphere:320; the inclination, which depends on lambda at O(Ca_s), is printed)."""
    import signal
    for value, words in (("30", "working range"), ("0.01", "working range")):
        r = run("--out", tempfile.mkdtemp(), *sets(flow__viscosity_ratio=value))
        expect(r.returncode == 1 and "flow.viscosity_ratio" in r.stderr and words in r.stderr,
               f"viscosity_ratio = {value} refused with the reason: {r.stderr.strip()[:160]}")
    r = run("--out", tempfile.mkdtemp(), *sets(flow__viscosity_ratio=2, fluid__far_rule='"vertex"'))
    expect(r.returncode == 1 and "fluid.far_rule" in r.stderr,
           "the vertex far rule with a viscosity contrast refused (no double-layer counterpart)")
    # The first step: D12 ~ rate x dt with the strain rate scaled by 5/(3 + 2 lambda).
    d12 = {}
    for lam in (1, 5, 0.2):
        with tempfile.TemporaryDirectory() as d:
            r = run("--out", d, *sets(capsule__mesh='"icosphere:1280"', time__dt=1e-3,
                                      time__t_end=2e-3, output__fields="false",
                                      flow__viscosity_ratio=lam))
            expect(r.returncode == 0, f"lambda = {lam}: two steps of 1e-3")
            d12[lam] = float(history(d)[1]["D12"])
    for lam in (1, 5):  # curved P2 triangles
        with tempfile.TemporaryDirectory() as d:
            r = run("--out", d, *sets(capsule__mesh='"icosphere:320"', capsule__element='"p2"',
                                      time__dt=1e-3, time__t_end=2e-3, output__fields="false",
                                      flow__viscosity_ratio=lam))
            expect(r.returncode == 0, f"P2, lambda = {lam}: two steps of 1e-3")
            d12[("p2", lam)] = float(history(d)[1]["D12"])
    ratio = d12[("p2", 5)] / d12[("p2", 1)]
    expect(abs(ratio / (5 / 13) - 1) < 0.005,
           f"P2 icosphere:320, lambda = 5: first-step D12 ratio {ratio:.5f} vs 5/13 = "
           f"{5 / 13:.5f} ({abs(ratio / (5 / 13) - 1):.1e} relative)")
    for lam in (5, 0.2):
        ratio, want = d12[lam] / d12[1], 5 / (3 + 2 * lam)
        expect(abs(ratio / want - 1) < 0.02,
               f"lambda = {lam}: D12 after one step / lambda = 1's = {ratio:.4f}, drop factor "
               f"5/(3 + 2 lambda) = {want:.4f} ({abs(ratio / want - 1):.1e} relative; the "
               "mesh's own error at icosphere:1280 is ~2e-3, tests/test_contrast.cpp)")
    # capsule.wall = "auto" with lambda: a more viscous inside compresses the membrane at
    # Ca_s = 0.6, where the lambda = 1 capsule is in tension (measured: 58 % of the area at
    # lambda = 5, docs/viscosity_contrast.md; Foessel et al. 2011): auto takes the shell
    for lam, want in ((1, "-> membrane"), (5, "-> shell")):
        with tempfile.TemporaryDirectory() as d:
            r = run("--out", d, *sets(capsule__mesh='"icosphere:320"', capsule__wall='"auto"',
                                      capsule__thickness=0.02, flow__viscosity_ratio=lam,
                                      time__t_end=0.02, output__fields="false"))
            expect(r.returncode == 0 and want in r.stdout and (lam == 1 or "viscosity_ratio" in r.stdout),
                   f"auto at lambda = {lam}, Ca_s = 0.6, alpha = 0.02: {want}")
    small = {}
    for lam in (1, 5, 0.2):
        with tempfile.TemporaryDirectory() as d:
            r = run("--out", d, *sets(capsule__mesh='"icosphere:320"', flow__Ca_s=0.01,
                                      time__t_end=1.0, output__fields="false",
                                      time__scheme='"rkc"', time__tolerance=1e-5,
                                      flow__viscosity_ratio=lam))
            expect(r.returncode == 0, f"small deformation, lambda = {lam}")
            s = summary(d)
            h = history(d)
            d08 = float(min(h, key=lambda x: abs(float(x["t"]) - 0.8))["D12"])
            small[lam] = s["D12"]
            print(f"lambda = {lam}: D12 = {s['D12']:.6f} (t = 0.8: {d08:.6f}), theta/pi = "
                  f"{s['theta_over_pi']:.4f}, {s.get('contrast_krylov_iterations_mean', 0):.2f} "
                  "GMRES iterations per evaluation")
            expect(abs(d08 - s["D12"]) < 0.005 * s["D12"], f"lambda = {lam}: steady to 0.5 %")
            # The O(Ca) theory with lambda (docs/viscosity_contrast.md, "Small deformation";
            # derived in docs/viscosity_contrast/small_deformation/, its drop limit is
            # Rallison's 1984 drop equation): Theta = pi/4 - (209 lambda + 276) Ca / 240
            # (nu_s = 1/2), and D12 relaxes from rest with the slow rate of the l = 2 mode,
            # gamma tau = Ca (2 lambda + 3)(19 lambda + 16) / (95 lambda + 120
            # - sqrt(5377 lambda^2 + 14256 lambda + 9792)).
            ca = 0.01
            dth = (209 * lam + 276) * ca / 240 / math.pi
            got = 0.25 - s["theta_over_pi"]
            expect(abs(got / dth - 1) < 0.1,
                   f"lambda = {lam}: pi/4 - Theta = {got:.5f} pi against the O(Ca) theory's "
                   f"{dth:.5f} pi ({got / dth - 1:+.1%})")
            tau = ca * (2 * lam + 3) * (19 * lam + 16) / (
                95 * lam + 120 - math.sqrt(5377 * lam ** 2 + 14256 * lam + 9792))
            target = (1 - math.exp(-1)) * s["D12"]
            t63 = None
            for a, b in zip(h, h[1:]):
                da, db = float(a["D12"]), float(b["D12"])
                if da < target <= db:
                    ta, tb = float(a["t"]), float(b["t"])
                    t63 = ta + (target - da) / (db - da) * (tb - ta)
                    break
            expect(t63 is not None and abs(t63 / tau - 1) < 0.1,
                   f"lambda = {lam}: D12 reaches 1 - 1/e of its steady value at t = "
                   f"{'never' if t63 is None else f'{t63:.4f}'} "
                   f"against the slow relaxation time {tau:.4f} of the O(Ca) theory "
                   f"({(t63 or 0) / tau - 1:+.1%})")
    for lam in (5, 0.2):
        rel = abs(small[lam] / small[1] - 1)
        expect(rel < 0.01, f"lambda = {lam}: steady D12 / lambda = 1's - 1 = {rel:.1e} < 1 % "
                           "(independent of lambda at leading order)")
    args = sets(capsule__mesh='"icosphere:320"', flow__viscosity_ratio=5, time__t_end=1.2,
                output__fields_interval=0.05)
    with tempfile.TemporaryDirectory() as td:
        ref, cut, par = (os.path.join(td, k) for k in ("ref", "cut", "par"))
        expect(run("--out", ref, *args).returncode == 0, "lambda = 5: reference run")
        s = summary(ref)
        print(f"lambda = 5: {s['contrast_krylov_iterations_mean']:.2f} GMRES iterations per "
              f"evaluation (max {s['contrast_krylov_iterations_max']}), last residual "
              f"{s['contrast_residual_last']:.1e}, {s['contrast_seconds']:.2f} s of "
              f"{s['wall_seconds']:.2f} s")
        expect(s["contrast_residual_last"] <= s["contrast_gmres_rtol"] * 1.0001,
               "the last GMRES residual is within its tolerance")
        ck = sets(output__checkpoint_interval=0.05)
        hold = Hold(after_step=12)
        p = subprocess.Popen([CAPSULE, "run", SCENE, "--no-progress", "--out", cut, *args, *ck],
                             stdout=subprocess.DEVNULL, env=hold.env())
        hold.wait(p)
        p.send_signal(signal.SIGKILL)
        p.wait()
        r = run("--out", cut, *args, *ck, "--resume")
        expect(r.returncode == 0 and "resumed from the checkpoint" in r.stdout,
               "lambda = 5: killed by SIGKILL and resumed")
        same_outputs(cut, ref, "lambda = 5 resumed")
        env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
                   OMP_NUM_THREADS="1")
        r = subprocess.run(["mpirun", "-n", "2", "--oversubscribe", CAPSULE, "run", SCENE,
                            "--no-progress", "--out", par, *args], capture_output=True,
                           text=True, env=env)
        expect(r.returncode == 0, "lambda = 5 under mpirun -n 2")
        worst = max(abs(float(a[k]) - float(b[k])) / max(abs(float(a[k])), 1e-3)
                    for a, b in zip(history(ref), history(par)) for k in a)
        expect(len(history(ref)) == len(history(par)) and worst < 1e-10,
               f"lambda = 5: 2-rank history equals the serial one (max relative {worst:.1e})")


def check_mpi_resume_refusal():
    """Under mpirun, a checkpoint part missing or corrupt on one rank is refused on every
    rank, with the message, instead of a silent hang (issue 20, item 5: rank 1 left for
    PetscFinalize while rank 0 waited in MPI_Allreduce inside create_mesh). A part copied
    over the other rank's (issue 36, item 6: step76.rank0.bin over rank1.bin was accepted,
    the run went on from rank 0's state on rank 1) is refused the same way."""
    import shutil
    import signal
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    mpi = ["mpirun", "-n", "2", "--oversubscribe"]
    args = sets(**SMALL, time__t_end=60, output__checkpoint_interval=0.2)
    with tempfile.TemporaryDirectory() as td:
        base = os.path.join(td, "o")
        hold = Hold(after_step=200)
        p = subprocess.Popen([*mpi, CAPSULE, "run", SCENE, "--no-progress", "--out", base, *args],
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=hold.env(env))
        hold.wait(p)
        p.send_signal(signal.SIGTERM)
        p.wait(timeout=120)
        cdir = os.path.join(base, "checkpoint")
        parts = sorted(f for f in os.listdir(cdir) if f.endswith(".bin"))
        expect(len(parts) == 2, f"a 2-rank checkpoint ({parts})")
        for rank in (1, 0):
            for damage in ("deleted", "corrupt", "the other rank's"):
                d = os.path.join(td, f"r{rank}_{damage.split()[0]}")
                shutil.copytree(base, d)
                part = os.path.join(d, "checkpoint", [f for f in parts if f.endswith(f"rank{rank}.bin")][0])
                if damage == "deleted":
                    os.remove(part)
                elif damage == "the other rank's":
                    other = os.path.join(d, "checkpoint", [f for f in parts if f.endswith(f"rank{1 - rank}.bin")][0])
                    shutil.copyfile(other, part)
                else:
                    data = open(part, "rb").read()
                    open(part, "wb").write(data[:len(data) // 2])
                try:
                    r = subprocess.run([*mpi, CAPSULE, "resume", d, "--no-progress"], capture_output=True,
                                       text=True, env=env, timeout=120)
                except subprocess.TimeoutExpired:
                    expect(False, f"rank {rank}'s part {damage}: mpirun -n 2 capsule resume hangs")
                print(r.stdout, r.stderr)
                expect(r.returncode != 0 and f"rank{rank}.bin" in r.stderr,
                       f"rank {rank}'s part {damage}: every rank stops (exit {r.returncode}), the message names the part")


def check_second_signal():
    """A second SIGTERM/SIGINT stops a run at once, inside a long step, keeping the last
    checkpoint (issue 20, item 6: on icosphere:327680 one step took over 10 min and every
    signal waited for it). The second step of the run lasts 10 minutes (the fault hook
    CAPSULE_FAULT_SLOW_STEP: a step longer than any signal's latency, on any machine):
    the first signal, sent inside it, is taken after the step; the second ends the
    process long before the step would have (within 60 s, where the step takes 600),
    exit 143, with the checkpoint of the first step kept and whole history rows.
    A large run says what it will cost before it starts."""
    import signal
    import time
    with tempfile.TemporaryDirectory() as d:
        args = sets(**SMALL, time__t_end=4, output__checkpoint_interval=0.001,
                    output__fields="false")
        hold = Hold(slow_step=1)  # step 2 waits 600 s before its work
        p = subprocess.Popen([CAPSULE, "run", SCENE, "--no-progress", "--out", d, *args],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                             env=hold.env())
        hist = os.path.join(d, "history.csv")
        hold.wait(p)  # the first step is done and checkpointed, the second has begun
        p.send_signal(signal.SIGTERM)
        # The second signal only once the first was taken (its message on stderr): two
        # signals sent together can merge into one.
        first = ""
        for line in p.stderr:
            first += line
            if "stop signal received" in line:
                break
        t0 = time.monotonic()
        p.send_signal(signal.SIGTERM)
        try:
            out, err = p.communicate(timeout=60)
        except subprocess.TimeoutExpired:
            p.kill()
            out, err = p.communicate()
        dt = time.monotonic() - t0
        err = first + err
        print(out, err)
        expect(p.returncode == 143 and "stop signal received" in err and "second stop signal" in err
               and "interrupted by" not in out and dt < 60,
               f"the second SIGTERM stops at once, inside the step: exit {p.returncode} {dt:.2f} s after it")
        expect(os.path.exists(os.path.join(d, "checkpoint", "latest")), "the last checkpoint is kept")
        rows = open(hist).read().splitlines()
        expect(all(len(r.split(",")) == 8 for r in rows), f"history.csv: {len(rows) - 1} whole rows")
    # The cost warning comes before the run spends it (stopped once it is printed).
    with tempfile.TemporaryDirectory() as d:
        # icosphere:81920 to t = 40 (~16000 Euler steps): a large run by its predicted
        # total (with the treecode far field one evaluation is no longer above 30 s).
        p = subprocess.Popen([CAPSULE, "run", SCENE, "--no-progress", "--out", d,
                              *sets(capsule__mesh="icosphere:81920", time__t_end=40,
                                    output__fields="false")],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        line = ""
        for line in p.stdout:
            if "warning: a large run" in line or "capsule: t =" in line:
                break
        p.send_signal(signal.SIGKILL)
        p.communicate()
        print(line)
        expect("warning: a large run" in line and " per velocity evaluation" in line and "GB of memory" in line,
               "icosphere:81920: a large run says its predicted time and memory first")


def check_steady_t_max():
    """'Until steady' that cannot or did not settle says so (issue 20, item 7: t_max 0.5
    gave status ok and no warning, the plan predicted 0.0014 for a D12 far from steady).
    A bound within one stop.steady_window is refused naming the key; a run that reaches
    time.t_max unsettled has status not_steady and a warning that names time.t_max."""
    with tempfile.TemporaryDirectory() as d:
        r = run("--out", d, *sets(**SMALL, time__t_end='"steady"', time__t_max=0.5))
        expect(r.returncode == 1 and "time.t_max" in r.stderr and "steady_window" in r.stderr,
               "time.t_max = 0.5 within the steady window: refused naming time.t_max")
        goal = os.path.join(d, "goal.toml")
        import re
        text = re.sub(r"(?m)^t_end\s*=.*$", "", open(SCENE).read())  # bounded by time.t_max
        open(goal, "w").write(text + '\n[goal]\nquantity = "D12"\ntolerance = 1e-3\nat = "steady"\n')
        r = run("--out", d, *sets(**SMALL, time__t_max=0.01, goal__plan="false"), scene=goal)
        expect(r.returncode == 1 and "time.t_max" in r.stderr, "goal.at = steady with t_max = 0.01: refused")
        expect(not os.path.exists(os.path.join(d, "summary.json")), "nothing written")
        r = run("--out", d, *sets(**SMALL, time__t_end='"steady"', time__t_max=3,
                                  stop__steady_tolerance=1e-9, output__fields="false"))
        s = summary(d)
        expect(r.returncode == 0 and s["status"] == "not_steady" and abs(s["t"] - 3) < 1e-9,
               f"unsettled at t_max: status {s['status']}")
        w = [x for x in s["warnings"] if x.startswith("not steady")]
        expect(len(w) == 1 and "time.t_max" in w[0] and "time.t_end" not in w[0] and "not steady" in r.stdout
               and s["steady_window_D12_range"] > 1e-9,
               f"one warning, naming time.t_max: {w}")


def check_wrinkles_input():
    """`capsule wrinkles` input (issue 20, items 10-11): a time between frames takes the
    nearest frame within half the frame interval and says which (an Euler run lands on
    2.0135, not 2); beyond that the message names the nearest frame; --times "" is
    refused like ",," and writes nothing; a malformed summary.json is refused naming the
    file."""
    with tempfile.TemporaryDirectory() as d:
        r = run("--out", d, *sets(**SMALL, time__t_end=2.2, time__dt=0.0137,
                                  output__fields_interval=0.5))
        expect(r.returncode == 0, "an Euler run with frames every 0.5 (steps of 0.0137)")
        frames = sorted(float(f[len("profile_yz_t"):-4]) for f in os.listdir(os.path.join(d, "profiles"))
                        if f.startswith("profile_yz_t"))
        near = [f for f in frames if abs(f - 1.5) < 0.25][0]
        expect(near != 1.5, f"frames off the requested times: {frames}")
        r = subprocess.run([CAPSULE, "wrinkles", d, "--times", "1.5"], capture_output=True, text=True)
        print(r.stdout, r.stderr)
        expect(r.returncode == 0, "--times 1.5 between frames: accepted")
        j = json.load(open(os.path.join(d, "wrinkles.json")))
        expect(f"{near:.6g}" in r.stdout and abs(j["instants"][0]["t"] - near) < 1e-9,
               f"--times 1.5 takes the frame at {near} and says so")
        os.remove(os.path.join(d, "wrinkles.json"))
        r = subprocess.run([CAPSULE, "wrinkles", d, "--times", "1.2"], capture_output=True, text=True)
        expect(r.returncode == 1 and "nearest" in r.stderr and f"{[f for f in frames if abs(f - 1) < 0.25][0]:g}" in r.stderr,
               f"--times 1.2 (no frame within 0.25): refused naming the nearest frame: {r.stderr.strip()}")
        for t in ("", ",,"):
            r = subprocess.run([CAPSULE, "wrinkles", d, "--times", t], capture_output=True, text=True)
            expect(r.returncode == 1 and "--times" in r.stderr and not os.path.exists(os.path.join(d, "wrinkles.json")),
                   f"--times {t!r}: refused, no wrinkles.json")
        open(os.path.join(d, "summary.json"), "w").write('{"radius": 1.0, "mesh": ')
        r = subprocess.run([CAPSULE, "wrinkles", d, "--times", "1.5"], capture_output=True, text=True)
        expect(r.returncode == 1 and "summary.json" in r.stderr and "capsule: error" in r.stderr,
               f"malformed summary.json: refused naming the file: {r.stderr.strip()}")


def check_octahedron_roughness():
    """A mesh with no roughness of its own (the octahedron as a .msh: every node alike)
    gave "(infx the undeformed mesh's ...)" (issue 20, item 12): the warning, if any, and
    the summary hold finite numbers."""
    with tempfile.TemporaryDirectory() as d:
        msh = os.path.join(d, "octa.msh")
        write_sphere_msh(msh, 1.0)
        r = run("--out", os.path.join(d, "o"), *sets(capsule__mesh=f'"{msh}"', time__t_end=0.3,
                                                       stop__max_volume_change=0.9,
                                                       output__fields="false"))
        s = summary(os.path.join(d, "o"))
        text = " ".join(s["warnings"]) + r.stdout
        expect(r.returncode == 0 and "inf" not in text.lower() and "nan" not in text.lower()
               and math.isfinite(s["mesh_roughness"]) and s["mesh_roughness_t0"] < 1e-9,
               f"octahedron (roughness {s['mesh_roughness_t0']:.2g} at t = 0): no inf in the warnings")


def check_build_discovery():
    """The build does not run the test executables (issue 20, item 18: gtest_discover_tests
    listed them at build time with a 5 s timeout, and test_shell's PETSc start-up on a
    loaded machine failed the build). With DISCOVERY_MODE PRE_TEST the discovery runs
    from ctest (the include script calls gtest_discover_tests_impl itself, with a 120 s
    timeout) and no build rule runs GoogleTestAddTests.cmake."""
    build = os.path.dirname(CAPSULE)
    tests = os.path.join(build, "tests")
    incs = sorted(f for f in os.listdir(tests) if f.endswith("_include.cmake"))
    expect(len(incs) == 4, f"{len(incs)} gtest discovery scripts: {incs}")
    for f in incs:
        text = open(os.path.join(tests, f)).read()
        expect("gtest_discover_tests_impl(" in text and "TEST_DISCOVERY_TIMEOUT [==[120]==]" in text,
               f"{f}: discovery when ctest runs, timeout 120 s")
    rules = [os.path.join(root, "build.make") for root, _, names in os.walk(os.path.join(tests, "CMakeFiles"))
             if "build.make" in names]
    at_build = [r for r in rules if "GoogleTestAddTests" in open(r).read()]
    expect(rules and not at_build, f"no build rule runs a test executable ({len(rules)} rule files; {at_build})")

def check_planned_resume():
    """A planned run stopped by SIGTERM and continued by `capsule resume DIR` is finished as
    a planned run: its summary gets the plan and the error estimate (issue 19: the resume
    recognised a planned run by the text "goal.plan=false" in its overrides; now the
    checkpoint says so)."""
    import signal
    goal = os.path.join(ROOT, "demos", "plan", "default_goal.toml")
    with tempfile.TemporaryDirectory() as d:
        hold = Hold(after_step=5, out_dir=d)  # the run, not its pilots (~20 RKC steps in all)
        p = subprocess.Popen([CAPSULE, "run", goal, "--no-progress", "--out", d,
                              *sets(goal__tolerance=1e-3, output__checkpoint_interval=0.1)],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                             env=hold.env())
        hold.wait(p)
        p.send_signal(signal.SIGTERM)
        out, err = p.communicate(timeout=300)
        print(out, err)
        expect(p.returncode == 143 and "plan: running" in out and os.path.exists(os.path.join(d, "checkpoint", "latest")),
               "the planned run stopped by SIGTERM with a checkpoint")
        r = subprocess.run([CAPSULE, "resume", d, "--no-progress"], capture_output=True, text=True, timeout=600)
        print(r.stdout, r.stderr)
        s = summary(d)
        expect(r.returncode == 0 and s["status"] == "ok" and "plan" in s and "error_estimate" in s
               and "error estimate" in r.stdout,
               f"capsule resume finishes it as a planned run (chosen {s.get('plan', {}).get('chosen')})")


def check_motion():
    """`capsule motion DIR` on a real run: a nearly spherical capsule (Hooke, Ca_s = 0.02,
    D12 = 0.04) tank-treads, its wall turning at the rate of a rigid sphere in shear,
    gamma_dot/2 (Jeffery 1922, Proc. R. Soc. A 102: period 2 pi (r + 1/r) / gamma_dot,
    r = 1): a period of 4 pi within 1.5 %. Refusals name what is wrong: a window that
    starts after the run's end, a run without field frames, a run in planar extension;
    each writes no motion.json."""
    with tempfile.TemporaryDirectory() as d:
        r = run("--out", d, *sets(**SMALL, flow__Ca_s=0.02, time__scheme='"rkc"',
                                  time__tolerance=1e-4, time__t_end=16,
                                  output__fields_interval=0.1))
        expect(r.returncode == 0, "a run to t = 16 with a frame every 0.1")
        m = subprocess.run([CAPSULE, "motion", d, "--from", "2"], capture_output=True, text=True)
        print(m.stdout, m.stderr)
        j = json.load(open(os.path.join(d, "motion.json")))
        T = j["tank_treading"]["period"]
        expect(m.returncode == 0 and j["motion"] == "tank_treading" and j["tank_treading"]["cycles"] >= 1,
               f"tank_treading ({j['reason']})")
        expect(abs(T - 4 * math.pi) < 0.015 * 4 * math.pi,
               f"tank-treading period {T:.4f} against 4 pi = {4 * math.pi:.4f} ({T / (4 * math.pi) - 1:+.2%})")
        expect(abs(j["inclination"]["mean_over_pi"] - summary(d)["theta_over_pi"]) < 2e-3,
               "the window's mean inclination is the run's")
        os.remove(os.path.join(d, "motion.json"))
        m = subprocess.run([CAPSULE, "motion", d, "--from", "30"], capture_output=True, text=True)
        expect(m.returncode == 1 and "--from 30" in m.stderr and "t = 16" in m.stderr
               and not os.path.exists(os.path.join(d, "motion.json")),
               f"--from after the end: refused: {m.stderr.strip()}")
    with tempfile.TemporaryDirectory() as d:
        r = run("--out", d, *sets(**SMALL, time__t_end=0.2, output__fields="false"))
        m = subprocess.run([CAPSULE, "motion", d], capture_output=True, text=True)
        expect(r.returncode == 0 and m.returncode == 1 and "fields.xdmf" in m.stderr
               and "output.fields" in m.stderr, f"no frames: refused: {m.stderr.strip()}")
        r = run("--out", d, *sets(**SMALL, time__t_end=0.2, flow__type='"planar_extension"'))
        m = subprocess.run([CAPSULE, "motion", d], capture_output=True, text=True)
        expect(r.returncode == 0 and m.returncode == 1 and "simple shear" in m.stderr
               and not os.path.exists(os.path.join(d, "motion.json")),
               f"planar extension: refused: {m.stderr.strip()}")


def check_jeffery_orbit():
    """A stiff prolate capsule tumbles as a rigid spheroid does (issue 23's rigid limit),
    and the periodic stop ends the run: meshes/prolate.geo's spheroid (semi-axes 1.5, 1, 1,
    the long axis along the flow) at Ca_s = 0.01, meshed at h = 0.3 (N_E ~ 500), RKC 1e-4,
    time.t_end = "steady" with stop.periodic_tolerance = 0.02 (window 20, t_max 40). The
    run stops as periodic, tumbling, with Jeffery's period 2 pi (r + 1/r) / gamma_dot =
    13.61 for r = 1.5 (Jeffery 1922, Proc. R. Soc. A 102) within 3 % (measured +1.2 %),
    and `capsule motion` finds tumbling with the same period within 3 % (+1.4 %: from
    the frames, startup included). About 1 min on one thread. The periodic keys' input
    checks are refused with the reason. And a prolate spheroid with its axis along the
    vorticity rolls (15 s)."""
    for extra, word in (({"stop__periodic_tolerance": 0.02}, "time.t_end = \"steady\""),
                        ({"stop__periodic_tolerance": 0.02, "time__t_end": '"steady"',
                          "time__t_max": 15}, "time.t_max")):
        r = run("--out", "/nonexistent/never", *sets(**SMALL, **extra))
        expect(r.returncode == 1 and word in r.stderr, f"refused: {r.stderr.strip()[:160]}")
    with tempfile.TemporaryDirectory() as d:
        geo = os.path.join(d, "prolate.geo")
        text = open(os.path.join(ROOT, "meshes", "prolate.geo")).read()
        open(geo, "w").write(text.replace("= 0.15;", "= 0.3;"))
        out = os.path.join(d, "run")
        r = run("--out", out, *sets(capsule__mesh=f'"{geo}"', flow__Ca_s=0.01,
                                    time__scheme='"rkc"', time__tolerance=1e-4,
                                    time__t_end='"steady"', time__t_max=40,
                                    stop__periodic_tolerance=0.02, output__fields_interval=0.2))
        s = summary(out)
        ref = 2 * math.pi * (1.5 + 1 / 1.5)
        expect(r.returncode == 0 and s["status"] == "ok" and s.get("periodic_motion") == "tumbling"
               and s["t"] < 40, f"stopped as periodic, tumbling, at t = {s['t']:.2f}: {s.get('stopped')}")
        T = s["periodic_theta_period"]
        expect(abs(T / ref - 1) < 0.03,
               f"the periodic stop's tumbling period {T:.3f} against Jeffery's {ref:.3f} ({T / ref - 1:+.1%})")
        m = subprocess.run([CAPSULE, "motion", out, "--from", "0"], capture_output=True, text=True)
        print(m.stdout, m.stderr)
        j = json.load(open(os.path.join(out, "motion.json")))
        expect(j["motion"] == "tumbling", f"capsule motion: tumbling ({j['reason']})")
        T = j["tumbling"]["period"]
        expect(abs(T / ref - 1) < 0.03,
               f"capsule motion's tumbling period {T:.3f} against Jeffery's {ref:.3f} ({T / ref - 1:+.1%})")
    # Its long axis along the vorticity (capsule.orientation = [0, 0, 1], spheroid:2:320): a
    # rigid spheroid there spins about its axis and stays (Jeffery's orbit of orbit
    # constant C = infinity): capsule motion says rolling, the axis within 20 degrees of e_z.
    with tempfile.TemporaryDirectory() as d:
        r = run("--out", d, *sets(capsule__mesh='"spheroid:2:320"', capsule__orientation="[0, 0, 1]",
                                  flow__Ca_s=0.01, time__scheme='"rkc"', time__tolerance=1e-4,
                                  time__t_end=8, output__fields_interval=0.2))
        m = subprocess.run([CAPSULE, "motion", d, "--from", "0"], capture_output=True, text=True)
        print(m.stdout, m.stderr)
        j = json.load(open(os.path.join(d, "motion.json")))
        expect(r.returncode == 0 and j["motion"] == "rolling"
               and j["body_axis"] == "long" and j["body_axis_vorticity_angle_deg"]["max"] < 20,
               f"a prolate along the vorticity rolls ({j['reason']})")

def check_render():
    """`capsule render` draws what the frame holds (issue 24): on a small run, the PNG is
    not blank (the capsule's box is mostly coloured, the image corners are white), the
    colour range is the field's range read from fields.h5 here (independently of the
    renderer), the capsule's box in pixels has the aspect of its positions projected on
    the shear plane; six-node triangles render; --movie writes a GIF with one image per
    frame; bad --range, --time and an unknown field are refused and write no PNG.
    Depth (issue 36: the painter's order of face centroids drew the red cell's far rim over
    its dimple): the z-buffer shows the nearest face where a small near triangle lies in
    front of a large far one whose centroid is nearer, which the painter's order gets
    wrong."""
    import h5py
    import importlib.util
    import matplotlib.image as mpimg
    import numpy as np
    spec = importlib.util.spec_from_file_location("capsule_render", os.path.join(ROOT, "scripts", "capsule_render.py"))
    cr_mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(cr_mod)
    # A: large, far at its bottom edge (depth 0) and near at its apex (9): centroid depth 3.
    # B: small, depth 1 everywhere, centroid depth 1, in front of A's bottom (A ~0.9 there).
    uv = np.array([[-1, -1], [1, -1], [0, 1], [-0.1, -0.9], [0.1, -0.9], [0, -0.7]], float)
    depth = np.array([0, 0, 9, 1, 1, 1], float)
    tri = np.array([[0, 1, 2], [3, 4, 5]])
    colours = np.array([[1, 0, 0, 1], [0, 0, 1, 1]], float)  # A red, B blue
    img = cr_mod.rasterize(uv, depth, tri, colours, 1.0, 200)
    at = lambda u, v: img[int((1 - v) / 2 * 200), int((u + 1) / 2 * 200)]  # row 0 at the top
    painter_b_hidden = np.argsort([depth[t].mean() for t in tri]).tolist() == [1, 0]
    expect(painter_b_hidden and at(0, -0.82)[2] == 1 and at(0, 0.5)[0] == 1 and at(0.9, 0.9)[3] == 0,
           "z-buffer: the near small triangle shows in front of the far large one (the painter's "
           "centroid order would paint it over), the large one elsewhere, nothing outside")
    with tempfile.TemporaryDirectory() as d:
        r = run("--out", d, *sets(**SMALL, flow__Ca_s=0.6, time__t_end=0.6,
                                  output__fields_interval=0.2))
        expect(r.returncode == 0, "a small run with frames")
        png = os.path.join(d, "shear.png")
        m = subprocess.run([CAPSULE, "render", d, "--view", "shear", "--field", "tension1_over_Gs",
                            "--out", png], capture_output=True, text=True)
        print(m.stdout, m.stderr)
        expect(m.returncode == 0 and os.path.exists(png), "capsule render --view shear writes the PNG")
        meta = json.load(open(os.path.join(d, "shear.json")))
        h5 = h5py.File(os.path.join(d, "fields.h5"), "r")
        last = max((k for k in h5.keys() if k.startswith("frame")), key=lambda k: int(k[5:]))
        ten = np.asarray(h5[last]["tension1_over_Gs"]).ravel()
        expect(abs(meta["field_min"] - ten.min()) < 1e-9 * max(1, abs(ten.min()))
               and abs(meta["field_max"] - ten.max()) < 1e-9 * max(1, abs(ten.max()))
               and meta["colour_min"] <= ten.min() and meta["colour_max"] >= ten.max(),
               f"the colour range {meta['colour_min']:.4g}..{meta['colour_max']:.4g} covers "
               f"the field's {ten.min():.4g}..{ten.max():.4g} (read from fields.h5)")
        img = mpimg.imread(png)[:, :, :3]
        x0, y0, x1, y1 = (int(round(v)) for v in meta["capsule_bbox_pixels"])
        inner = img[y0 + (y1 - y0) // 4:y1 - (y1 - y0) // 4, x0 + (x1 - x0) // 4:x1 - (x1 - x0) // 4]
        coloured = (np.abs(inner - 1.0).max(axis=2) > 0.05).mean()
        corners = [img[2, 2], img[2, -3], img[-3, 2], img[-3, -3]]
        expect(coloured > 0.95 and all(np.all(c > 0.98) for c in corners),
               f"not blank: {coloured:.0%} of the capsule's inner box coloured, white corners")
        pos = np.asarray(h5[last]["position"]).reshape(-1, 3)
        want = np.ptp(pos[:, 0]) / np.ptp(pos[:, 1])
        got = (x1 - x0) / (y1 - y0)
        expect(abs(got / want - 1) < 0.02,
               f"the capsule's box in pixels has the aspect of its positions: {got:.3f} vs {want:.3f}")
        gif = os.path.join(d, "movie.gif")
        m = subprocess.run([CAPSULE, "render", d, "--field", "offset", "--movie", gif, "--out",
                            os.path.join(d, "o.png")], capture_output=True, text=True)
        from PIL import Image
        n = 0
        if os.path.exists(gif):
            im = Image.open(gif)
            while True:
                n += 1
                try:
                    im.seek(im.tell() + 1)
                except EOFError:
                    break
        frames = len([k for k in h5.keys() if k.startswith("frame")])
        expect(m.returncode == 0 and n == frames, f"--movie: a GIF of {n} images for {frames} frames")
        # A negative colour range reaches the renderer (it was split into two tokens).
        neg = os.path.join(d, "neg.png")
        m = subprocess.run([CAPSULE, "render", d, "--out", neg, "--range=-0.5:1.5"],
                           capture_output=True, text=True)
        drawn = json.load(open(neg[:-4] + ".json")) if os.path.exists(neg[:-4] + ".json") else {}
        expect(m.returncode == 0 and drawn.get("colour_min") == -0.5 and drawn.get("colour_max") == 1.5,
               f"--range=-0.5:1.5 accepted ({m.stderr.strip()[-120:]}; drawn: {str(drawn)[:120]})")
        for bad, word in ((["--range", "1:0"], "--range"), (["--time", "50"], "--time"),
                          (["--field", "pressure"], "--field")):
            out = os.path.join(d, "bad.png")
            m = subprocess.run([CAPSULE, "render", d, "--out", out, *bad], capture_output=True, text=True)
            expect(m.returncode == 1 and word in m.stderr and not os.path.exists(out),
                   f"{' '.join(bad)}: refused, no PNG: {m.stderr.strip().splitlines()[0]}")
    with tempfile.TemporaryDirectory() as d:
        r = run("--out", d, *sets(capsule__mesh='"icosphere:80"', capsule__element='"p2"',
                                  time__t_end=0.2, output__fields_interval=0.1))
        png = os.path.join(d, "p2.png")
        m = subprocess.run([CAPSULE, "render", d, "--out", png], capture_output=True, text=True)
        print(m.stdout, m.stderr)
        expect(r.returncode == 0 and m.returncode == 0 and os.path.exists(png),
               "six-node triangles (P2 icosphere:80) render")


def write_msh(path, x, tri):
    """A gmsh ASCII 2.2 mesh of nodes x (N x 3) and triangles tri (M x 3, 0-based)."""
    with open(path, "w") as f:
        f.write("$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n%d\n" % len(x))
        for i, p in enumerate(x):
            f.write("%d %.17g %.17g %.17g\n" % (i + 1, p[0], p[1], p[2]))
        f.write("$EndNodes\n$Elements\n%d\n" % len(tri))
        for k, t in enumerate(tri):
            f.write("%d 2 2 1 1 %d %d %d\n" % (k + 1, t[0] + 1, t[1] + 1, t[2] + 1))
        f.write("$EndElements\n")


def check_prestress():
    """Issue 23: the stress-free (reference) surface apart from the initial one.
    1. An inflation prestress (capsule.inflation = 1.05, Lac & Barthes-Biesel 2005) in a
       fluid at rest, each law: the inflated sphere stays (D12 ~ 0, volume kept) and every
       triangle's principal tensions at t = 0 equal the closed-form tension of an isotropic
       stretch s (Barthes-Biesel, Diaz & Dhenin 2002, J. Fluid Mech. 460, Eqs. 2.6-2.8:
       Hooke 3 G_s (s^2 - 1), neo-Hookean G_s (1 - s^-6), Skalak G_s ((s^2 - 1) +
       C s^2 (s^4 - 1))): a flat triangle scaled by s has F = s I exactly.
    2. A capsule started as a spheroid (capsule.initial_shape = "spheroid:1.1") whose
       stress-free shape is the sphere relaxes at rest with the slow time of the linear
       theory, tau = Ca_s (2 lam + 3)(19 lam + 16) / (95 lam + 120 - sqrt(5377 lam^2 +
       14256 lam + 9792)) = 4.026 mu ell / G_s at lam = 1 (docs/viscosity_contrast/
       small_deformation/, derived independently of this code; its shear start-up form is
       checked in cli.viscosity_contrast): within 3 %. Inflated (s = 1.05): D12, Theta in
       shear at Ca_s = 0.01 and the relaxation time against the O(Ca) theory of the
       prestressed capsule (docs/prestress/small_deformation/derive.py). Stopped by SIGTERM
       and resumed: byte-identical to the run that never stopped.
    3. The initial shape as a mesh file with the reference's triangles gives the same start
       as the built-in map; other triangles, a bad spheroid and an inflation below 1 are
       refused (exit 1, the key named, nothing written)."""
    import h5py
    import numpy as np
    s = 1.05
    closed = {"hooke": 3 * (s * s - 1), "neo_hookean": 1 - s ** -6,
              "skalak": (s * s - 1) + 1.0 * s * s * (s ** 4 - 1)}
    for law, tau in closed.items():
        with tempfile.TemporaryDirectory() as d:
            r = run("--out", d, *sets(capsule__law=f'"{law}"', capsule__inflation=s,
                                      flow__type='"rest"', flow__Ca_s=1, time__t_end=0.5,
                                      output__fields_interval=0.5))
            expect(r.returncode == 0, f"{law}: an inflated capsule at rest runs")
            j = summary(d)
            h5 = h5py.File(os.path.join(d, "fields.h5"), "r")
            t1 = np.asarray(h5["frame0"]["tension1_over_Gs"]).ravel()
            t2 = np.asarray(h5["frame0"]["tension2_over_Gs"]).ravel()
            err = max(np.abs(t1 / tau - 1).max(), np.abs(t2 / tau - 1).max())
            expect(err < 1e-6, f"{law}: tensions at t = 0 = the closed form {tau:.6f} G_s "
                               f"to {err:.1e} on every triangle")
            last = max((k for k in h5.keys() if k.startswith("frame")), key=lambda k: int(k[5:]))
            r0 = np.linalg.norm(np.asarray(h5["frame0"]["position"]), axis=1)
            r1 = np.linalg.norm(np.asarray(h5[last]["position"]), axis=1)
            ref = np.linalg.norm(np.asarray(h5["frame0"]["position"])
                                 - np.asarray(h5["frame0"]["displacement"]), axis=1)
            expect(np.abs(r0 / ref - s).max() < 1e-12, f"{law}: the run starts at {s} x the "
                                                        "stress-free sphere")
            expect(abs(j["D12"]) < 1e-9 and abs(j["volume_rel_change"]) < 1e-3
                   and np.abs(r1 / r0 - 1).max() < 1e-3,
                   f"{law}: it stays a sphere at rest (D12 = {j['D12']:.1e}, volume change "
                   f"{j['volume_rel_change']:.1e}, radii within {np.abs(r1 / r0 - 1).max():.1e})")
    # 2. relaxation from a spheroid to the stress-free sphere
    lam = 1.0
    tau = (2 * lam + 3) * (19 * lam + 16) / (95 * lam + 120 - math.sqrt(
        5377 * lam ** 2 + 14256 * lam + 9792))
    with tempfile.TemporaryDirectory() as d:
        r = run("--out", d, *sets(capsule__initial_shape='"spheroid:1.1"', flow__type='"rest"',
                                  flow__Ca_s=1, time__t_end=12, time__scheme='"rkc"',
                                  time__tolerance=1e-4, output__fields="false"))
        expect(r.returncode == 0, "a spheroid relaxing to its stress-free sphere runs")
        h = history(d)
        d0 = float(h[0]["D12"])
        expect(abs(d0 - 0.1 / 2.1) < 2e-3, f"it starts with D12 = {d0:.4f} ((R - 1)/(R + 1) "
                                            f"= {0.1 / 2.1:.4f} for R = 1.1)")
        pts = [(float(e["t"]), float(e["D12"])) for e in h if 4 <= float(e["t"]) <= 12]
        tt = np.array([p[0] for p in pts])
        ld = np.log(np.array([p[1] for p in pts]))
        slope = np.polyfit(tt, ld, 1)[0]
        got = -1 / slope
        expect(abs(got / tau - 1) < 0.03, f"relaxation time {got:.3f} mu ell/G_s against the "
                                          f"linear theory's {tau:.3f} ({100 * (got / tau - 1):+.1f} %)")
        expect(abs(summary(d)["volume_rel_change"]) < 2e-3, "the initial volume is kept "
               f"({summary(d)['volume_rel_change']:.1e})")
    # 2b. prestressed: the O(Ca) theory of the inflated capsule (docs/prestress/
    #     small_deformation/derive.py, sympy, derived independently of this code; its
    #     s = 1 limit is Barthes-Biesel & Rallison 1981). Hooke, lambda = 1, with the
    #     inflated radius s ell as its length: D12 = 5 (13 s^2 - 3) / (12 (25 s^4 - 29 s^2 + 6))
    #     Ca', Theta - pi/4 = -5 (184 s^4 - 96 s^2 + 9) / (12 (13 s^2 - 3)(25 s^4 - 29 s^2 + 6))
    #     Ca', Ca' = s Ca_s; the slow relaxation time 35 / (97 s^2 - 54 - sqrt(1009 s^4 -
    #     732 s^2 + 900)) in mu s ell / G_s.
    s2 = s * s
    ca = 0.01
    d12_th = 5 * (13 * s2 - 3) / (12 * (25 * s2 ** 2 - 29 * s2 + 6)) * s * ca
    th_th = -5 * (184 * s2 ** 2 - 96 * s2 + 9) / (12 * (13 * s2 - 3) * (25 * s2 ** 2 - 29 * s2 + 6)) * s * ca
    tau_s = s * 35 / (97 * s2 - 54 - math.sqrt(1009 * s2 ** 2 - 732 * s2 + 900))
    with tempfile.TemporaryDirectory() as d:
        r = run("--out", d, *sets(capsule__inflation=s, flow__Ca_s=ca, time__t_end=0.4,
                                  time__scheme='"rkc"', time__tolerance=1e-4,
                                  output__fields="false"))
        expect(r.returncode == 0, "an inflated capsule in shear runs")
        j = summary(d)
        th = j["theta_over_pi"] * math.pi - math.pi / 4
        expect(abs(j["D12"] / d12_th - 1) < 0.03,
               f"inflated by {s}, Ca_s = {ca}: D12 = {j['D12']:.5f} against the O(Ca) theory's "
               f"{d12_th:.5f} ({100 * (j['D12'] / d12_th - 1):+.1f} %; unstressed: 25/12 Ca_s "
               f"= {25 / 12 * ca:.5f})")
        expect(abs(th / th_th - 1) < 0.05, f"Theta - pi/4 = {th:.5f} against {th_th:.5f} "
                                           f"({100 * (th / th_th - 1):+.1f} %)")
        expect(abs(j["volume_rel_change"]) < 1e-4, f"volume kept ({j['volume_rel_change']:.1e})")
    with tempfile.TemporaryDirectory() as d:
        r = run("--out", d, *sets(capsule__inflation=s, capsule__initial_shape='"spheroid:1.1"',
                                  flow__type='"rest"', flow__Ca_s=1, time__t_end=8,
                                  time__scheme='"rkc"', time__tolerance=1e-4,
                                  output__fields="false"))
        h = history(d)
        pts = [(float(e["t"]), float(e["D12"])) for e in h if 3 <= float(e["t"]) <= 8]
        got = -1 / np.polyfit([p[0] for p in pts], np.log([p[1] for p in pts]), 1)[0]
        expect(r.returncode == 0 and abs(got / tau_s - 1) < 0.03,
               f"a spheroid relaxing to the inflated sphere: time {got:.3f} against the "
               f"theory's {tau_s:.3f} ({100 * (got / tau_s - 1):+.1f} %)")
    # 2c. resumable: SIGTERM mid-run, capsule resume, byte-identical to the run that never
    #     stopped (the positions start from the initial shape, not the reference)
    import signal
    import time as _time
    with tempfile.TemporaryDirectory() as d:
        args = sets(capsule__inflation=s, capsule__initial_shape='"spheroid:1.2"', flow__Ca_s=0.3,
                    time__t_end=2, output__fields_interval=0.5)
        a, b = os.path.join(d, "a"), os.path.join(d, "b")
        expect(run("--out", a, *args).returncode == 0, "the uninterrupted run")
        hold = Hold(after_step=150)
        p = subprocess.Popen([CAPSULE, "run", SCENE, "--no-progress", "--out", b, *args],
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=hold.env())
        hold.wait(p)
        p.send_signal(signal.SIGTERM)
        rc = p.wait()
        r = subprocess.run([CAPSULE, "resume", b, "--no-progress"], capture_output=True, text=True)
        same = all(open(os.path.join(a, f), "rb").read() == open(os.path.join(b, f), "rb").read()
                   for f in ("history.csv", "fields.xdmf", "profile_xy.csv", "profile_yz.csv"))
        expect(rc == 143 and r.returncode == 0 and "resumed" in r.stdout and same,
               "SIGTERM and capsule resume: history, fields.xdmf and profiles byte-identical "
               f"(exit {rc}, resume exit {r.returncode})")
    # 2d. fluid.keep_volume on a stretched mesh: the prolate spheroid:2:320 (neo-Hookean,
    #     Ca_s = 0.2, RKC 1e-3, t = 10) leaks 3 % of its volume through the discrete single
    #     layer; with the flux removed the incompressible inside keeps it
    dv = {}
    for kv in ("false", "true"):
        with tempfile.TemporaryDirectory() as d:
            r = run("--out", d, *sets(capsule__mesh='"spheroid:2:320"', capsule__law='"neo_hookean"',
                                      flow__Ca_s=0.2, time__scheme='"rkc"', time__tolerance=1e-3,
                                      time__t_end=10, output__fields="false",
                                      fluid__keep_volume=kv))
            expect(r.returncode == 0, f"spheroid:2:320 with fluid.keep_volume = {kv} runs")
            dv[kv] = summary(d)["volume_rel_change"]
    expect(abs(dv["false"]) > 0.01 and abs(dv["true"]) < 1e-3,
           f"fluid.keep_volume: volume change {dv['true']:.1e} against {dv['false']:.1e} without")
    # 3. an initial shape as a mesh file
    with tempfile.TemporaryDirectory() as d:
        r = run("--out", os.path.join(d, "ref"), *sets(capsule__mesh='"icosphere:320"',
                                                        time__t_end=0.01))
        h5 = h5py.File(os.path.join(d, "ref", "fields.h5"), "r")
        x = np.asarray(h5["frame0"]["position"])
        tri = np.asarray(h5["topology"]).astype(int)
        write_msh(os.path.join(d, "sphere.msh"), x, tri)
        R = 2.0
        y = x * np.array([R ** (2 / 3), R ** (-1 / 3), R ** (-1 / 3)])
        write_msh(os.path.join(d, "spheroid.msh"), y, tri)
        write_msh(os.path.join(d, "other.msh"), y, tri[:, [0, 2, 1]][::-1])
        runs = {}
        for name, shape in (("file", os.path.join(d, "spheroid.msh")), ("map", "spheroid:2")):
            out = os.path.join(d, name)
            r = run("--out", out, *sets(capsule__mesh=f'"{os.path.join(d, "sphere.msh")}"',
                                        capsule__initial_shape=f'"{shape}"', flow__type='"rest"',
                                        flow__Ca_s=1, time__t_end=0.05))
            expect(r.returncode == 0, f"initial shape {name} runs")
            runs[name] = history(out)[0]
        expect(all(abs(float(runs["file"][k]) - float(runs["map"][k])) < 1e-9
                   for k in ("D12", "L1", "L2", "L3", "volume")),
               f"the mesh file and the map give the same start (D12 = {runs['map']['D12']})")
        # turned by capsule.orientation = [0, 1, 0]: the file (turned like the reference)
        # and the map (stretched along the axis) agree, and the long axis is in the shear
        # plane at Theta = pi/2
        for name, shape in (("file_y", os.path.join(d, "spheroid.msh")), ("map_y", "spheroid:2")):
            out = os.path.join(d, name)
            r = run("--out", out, *sets(capsule__mesh=f'"{os.path.join(d, "sphere.msh")}"',
                                        capsule__initial_shape=f'"{shape}"',
                                        capsule__orientation="[0, 1, 0]", flow__type='"rest"',
                                        flow__Ca_s=1, time__t_end=0.05))
            runs[name] = history(out)[0]
        expect(all(abs(float(runs["file_y"][k]) - float(runs["map_y"][k])) < 1e-9
                   for k in ("D12", "theta_over_pi", "L1", "L2", "L3", "volume"))
               and abs(float(runs["map_y"]["theta_over_pi"]) - 0.5) < 1e-6
               and abs(float(runs["map_y"]["D12"]) - 1 / 3) < 2e-3,
               f"turned to [0, 1, 0]: file and map agree, Theta/pi = "
               f"{runs['map_y']['theta_over_pi']}, D12 = {runs['map_y']['D12']}")
        # the mapped shapes keep the reference's volume (the header's ratio, and history)
        v_ref = float(history(os.path.join(d, "ref"))[0]["volume"])
        for shape in ("sphere", "red_cell"):
            out = os.path.join(d, shape)
            r = run("--out", out, *sets(capsule__mesh='"icosphere:320"',
                                        capsule__initial_shape=f'"{shape}"', flow__type='"rest"',
                                        flow__Ca_s=1, time__t_end=0.01))
            v0 = float(history(out)[0]["volume"])
            expect(r.returncode == 0 and abs(v0 / v_ref - 1) < 2e-3,
                   f"initial shape {shape}: the reference's volume ({v0 / v_ref:.6f} of it; "
                   "the inertia ellipsoid's measure, the map matches the flat facets)")
        for sets_, key in (
                (sets(capsule__mesh=f'"{os.path.join(d, "sphere.msh")}"',
                      capsule__initial_shape=f'"{os.path.join(d, "other.msh")}"'), "capsule.initial_shape"),
                (sets(capsule__initial_shape='"spheroid:9"'), "capsule.initial_shape"),
                (sets(capsule__inflation=0.9), "capsule.inflation"),
                (sets(capsule__initial_size='"area"'), "capsule.initial_size' = \"area\" scales a mapped"),
                (sets(capsule__initial_size='"areas"', capsule__initial_shape='"red_cell"'),
                 "capsule.initial_size' = \"areas\": expected \"volume\" or \"area\"")):
            out = os.path.join(d, "bad")
            r = run("--out", out, *sets_)
            expect(r.returncode == 1 and key in r.stderr and not os.path.exists(os.path.join(out, "history.csv")),
                   f"refused with exit 1 naming {key}, nothing written: {r.stderr.strip()[-160:]}")


def check_keys_reference():
    """docs/scene_keys.md is what `capsule keys` prints from the key tables (issue 24: the
    reference cannot go stale): fails when a key, its range, default or help changes
    without the docs being regenerated (build/capsule keys > docs/scene_keys.md). And
    every key of `capsule run --help` is in it."""
    r = subprocess.run([CAPSULE, "keys"], capture_output=True, text=True)
    doc = open(os.path.join(ROOT, "docs", "scene_keys.md")).read()
    expect(r.returncode == 0 and r.stdout == doc,
           "docs/scene_keys.md equals `capsule keys` (regenerate: build/capsule keys > "
           "docs/scene_keys.md)")
    h = subprocess.run([CAPSULE, "run", "--help"], capture_output=True, text=True).stdout
    names = [ln.split()[0] for ln in h.split("Scene keys", 1)[1].splitlines()[1:]
             if ln.startswith("  ") and not ln.startswith("   ") and "." in ln.split()[0]]
    missing = [n for n in names if f"| `{n}` |" not in doc]
    expect(len(names) > 30 and not missing,
           f"the {len(names)} keys of capsule run --help are in the reference (missing: {missing})")


def check_far_field():
    """Issue 22: the treecode far field in a run.
    1. icosphere:5120 (auto: the direct sum, below the crossover) against the same run with
       fluid.far_field = "treecode": the treecode's error sampled on this mesh is at most a
       tenth of the mesh's estimated discretization error (summary.json), and D12, Theta at
       t = 0.25 agree within 1e-4 of D12 (the direct sum is the oracle).
    2. auto on icosphere:20480 takes the treecode at the degree the mesh needs (the printed
       line and summary.json say so).
    3. mpirun -n 2 with the treecode: the serial history to 1e-10 (the targets split; each
       rank builds the tree over all sources). A viscosity contrast (lambda = 5): the double
       layer's far sums by the treecode too, D12 within 1e-4 of the direct run's.
    4. Bad settings refused naming the key, nothing written."""
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    base = sets(capsule__mesh="icosphere:5120", time__t_end=0.25, output__fields="false")
    with tempfile.TemporaryDirectory() as d1, tempfile.TemporaryDirectory() as d2, \
            tempfile.TemporaryDirectory() as d3:
        r1 = run("--out", d1, *base)
        r2 = run("--out", d2, *base, *sets(fluid__far_field='"treecode"'))
        expect(r1.returncode == 0 and r2.returncode == 0, "direct and treecode runs succeed")
        s1, s2 = summary(d1), summary(d2)
        f1, f2 = s1["far_field"], s2["far_field"]
        expect(f1["method"] == "direct" and f1["requested"] == "auto",
               f"auto on icosphere:5120 is the direct sum: {f1['reason']}")
        expect(f2["method"] == "treecode" and 0 < f2["sampled_error"] <= 0.1 * f2["estimated_discretization_error"],
               f"treecode degree {f2['degree']}: sampled error {f2['sampled_error']:.2e} <= a tenth of "
               f"{f2['estimated_discretization_error']:.2e}")
        dd, dt = abs(s1["D12"] - s2["D12"]), abs(s1["theta_over_pi"] - s2["theta_over_pi"])
        expect(dd < 1e-4 * s1["D12"] and dt < 1e-4,
               f"D12 {s1['D12']:.7f} vs {s2['D12']:.7f} ({dd:.1e}), theta/pi differs by {dt:.1e}")
        cmd = ["mpirun", "-n", "2", "--oversubscribe", CAPSULE, "run", SCENE, "--no-progress",
               "--out", d3, *base, *sets(fluid__far_field='"treecode"')]
        r3 = subprocess.run(cmd, capture_output=True, text=True, env=env)
        print("$", " ".join(cmd), "->", r3.returncode)
        print(r3.stdout, r3.stderr, sep="")
        expect(r3.returncode == 0, "2-rank treecode run succeeds")
        h2, h3 = history(d2), history(d3)
        worst = max(abs(float(a[k]) - float(b[k])) / (max(abs(float(a[k])), 1e-3) if k != "t" else 1.0)
                    for a, b in zip(h2, h3) for k in a)
        expect(len(h2) == len(h3) and worst < 1e-10,
               f"2 ranks = serial with the treecode: {len(h2)} rows, max relative difference {worst:.1e}")
    with tempfile.TemporaryDirectory() as d:
        # The double layer's far sums (flow.viscosity_ratio != 1) by the treecode too.
        lam = sets(capsule__mesh="icosphere:1280", flow__viscosity_ratio=5, time__t_end=0.25,
                   output__fields="false")
        r1 = run("--out", os.path.join(d, "l5d"), *lam)
        r2 = run("--out", os.path.join(d, "l5t"), *lam, *sets(fluid__far_field='"treecode"', fluid__treecode_degree=6))
        expect(r1.returncode == 0 and r2.returncode == 0, "lambda = 5: direct and treecode runs succeed")
        a, b = summary(os.path.join(d, "l5d")), summary(os.path.join(d, "l5t"))
        expect(abs(a["D12"] - b["D12"]) < 1e-4 * a["D12"] and b["far_field"]["method"] == "treecode",
               f"lambda = 5: D12 {a['D12']:.7f} (direct) vs {b['D12']:.7f} (treecode, degree 6)")
    with tempfile.TemporaryDirectory() as d:
        r = run("--out", d, *sets(capsule__mesh="icosphere:20480", time__dt=1e-4, time__t_end=1e-4,
                                  output__fields="false"))
        expect(r.returncode == 0, "icosphere:20480, one step")
        f = summary(d)["far_field"]
        expect(f["method"] == "treecode" and f["degree"] == 4 and "far field: treecode of degree 4" in r.stdout,
               f"auto on icosphere:20480: {f['reason']}; sampled error {f['sampled_error']:.1e}")
    with tempfile.TemporaryDirectory() as d:
        for sets_, key in ((sets(fluid__far_field='"fmm"'), "fluid.far_field"),
                           (sets(fluid__treecode_degree=0), "fluid.treecode_degree"),
                           (sets(fluid__treecode_degree=2.5), "fluid.treecode_degree"),
                           (sets(fluid__treecode_theta=1), "fluid.treecode_theta")):
            out = os.path.join(d, "bad")
            r = run("--out", out, *sets_)
            expect(r.returncode == 1 and key in r.stderr and not os.path.exists(os.path.join(out, "history.csv")),
                   f"refused with exit 1 naming {key}: {r.stderr.strip()[-140:]}")


def check_contrast_reshaped_start():
    """A viscosity contrast with a capsule started away from its stress-free shape
    (issue 23): (1) a spheroid (R = 1.1) relaxing to its stress-free sphere at rest with
    lambda = 0.3 has the slow time of the linear theory (docs/viscosity_contrast.md:
    gamma_dot tau = Ca_s (2 lambda + 3)(19 lambda + 16) / (95 lambda + 120 - sqrt(5377
    lambda^2 + 14256 lambda + 9792)), 2.803 at lambda = 0.3); (2) strong starts run: a
    sphere started as a spheroid:1.5 at Ca_s = 0.01, lambda = 0.5, and a red cell on a
    stress-free oblate spheroid of its area at lambda = 0.2. Both stopped at t = 0 before:
    the contrast GMRES's error, relative to a right-hand side of ~ell/Ca_s, was above RKC's
    tolerance at any step size (now capped in the flow's velocity unit), and the red cell's
    start, 276 ell*rate at lambda = 0.2 on this mesh, tripped the speed check (its elastic speed bound
    ell/Ca_s now divided by lambda < 1)."""
    import numpy as np
    lam = 0.3
    tau = (2 * lam + 3) * (19 * lam + 16) / (95 * lam + 120 - math.sqrt(
        5377 * lam ** 2 + 14256 * lam + 9792))
    rkc = dict(time__scheme='"rkc"', output__fields="false")
    with tempfile.TemporaryDirectory() as d:
        r = run("--out", d, *sets(capsule__mesh='"icosphere:320"', capsule__initial_shape='"spheroid:1.1"',
                                  flow__type='"rest"', flow__Ca_s=1, flow__viscosity_ratio=lam,
                                  time__t_end=9, time__tolerance=1e-4, **rkc))
        expect(r.returncode == 0, "lambda = 0.3: a spheroid relaxing at rest runs")
        pts = [(float(e["t"]), float(e["D12"])) for e in history(d) if 3 <= float(e["t"]) <= 9]
        got = -1 / np.polyfit([p[0] for p in pts], np.log([p[1] for p in pts]), 1)[0]
        # icosphere:320's own error in D12 is 3.6 % (docs/viscosity_contrast.md); measured -2.3 %
        expect(abs(got / tau - 1) < 0.05, f"relaxation time {got:.3f} mu ell/G_s against the "
                                          f"linear theory's {tau:.3f} ({100 * (got / tau - 1):+.1f} %)")
        for name, extra in (
                ("a sphere started as a spheroid:1.5, Ca_s = 0.01, lambda = 0.5",
                 sets(capsule__initial_shape='"spheroid:1.5"', flow__Ca_s=0.01,
                      flow__viscosity_ratio=0.5, time__t_end=0.002, time__tolerance=1e-3, **rkc)),
                ("a red cell on a stress-free spheroid of its area, lambda = 0.2",
                 sets(capsule__mesh='"spheroid:0.6824:320"', capsule__initial_shape='"red_cell"',
                      capsule__initial_size='"area"', capsule__law='"skalak"',
                      capsule__law_parameters__C=10, flow__Ca_s=0.1, flow__viscosity_ratio=0.2,
                      time__t_end=5e-4, time__tolerance=1e-3, **rkc))):
            out = os.path.join(d, "strong")
            r = run("--out", out, *extra)
            expect(r.returncode == 0 and summary(out)["status"] == "ok",
                   f"{name}: runs ({r.stdout.strip().splitlines()[-1][:100] if r.stdout.strip() else r.stderr[-200:]})")


def check_reshaped_start_guards():
    """Issue 23's review mends, each of which had been checked by hand only:
    1. the mesh-roughness baseline is the initial shape's about its own ellipsoid: a red
       cell (stress-free red_cell:1280 at rest, and an icosphere started as a red cell in
       shear) is far from its ellipsoid without buckling, and must not be warned about;
    2. the run-away check's speed scale includes ell/Ca_s for a start away from the
       stress-free shape: a spheroid relaxing at Ca_s = 0.01 (speeds ~ ell/Ca_s) is not
       stopped as unstable;
    3. capsule plan refuses a mesh-file initial shape (its pilots change the mesh), naming
       the key, writing nothing."""
    with tempfile.TemporaryDirectory() as d:
        for name, args in (("red_cell:1280 at rest", sets(capsule__mesh='"red_cell:1280"', flow__type='"rest"',
                                                          flow__Ca_s=1, time__t_end=0.2)),
                           ("icosphere started as a red cell, shear", sets(capsule__initial_shape='"red_cell"',
                                                                             flow__Ca_s=0.1, time__t_end=0.2))):
            out = os.path.join(d, name.split()[0].replace(":", "_"))
            r = run("--out", out, *args, *sets(output__fields="false"))
            s = summary(out)
            text = (r.stdout + r.stderr).lower()
            expect(r.returncode == 0 and "mesh-scale buckling" not in text
                   and not any("mesh-scale buckling" in w for w in s["warnings"]) and s["mesh_roughness_t0"] > 0,
                   f"{name}: runs, no mesh-scale buckling warning (roughness {s['mesh_roughness']:.3g} "
                   f"against its start's {s['mesh_roughness_t0']:.3g})")
        out = os.path.join(d, "spheroid")
        r = run("--out", out, *sets(capsule__initial_shape='"spheroid:1.1"', flow__type='"rest"',
                                    flow__Ca_s=0.01, time__t_end=0.05, output__fields="false"))
        s = summary(out)
        expect(r.returncode == 0 and s["status"] == "ok",
               f"a spheroid relaxing at Ca_s = 0.01 is not stopped as unstable (status {s['status']}, "
               f"D12 {s['D12']:.4f} at t = 0.05)")
        msh = os.path.join(d, "shape.msh")
        write_sphere_msh(msh, 1.0)
        out = os.path.join(d, "plan")
        r = subprocess.run([CAPSULE, "plan", SCENE, "--out", out, "--set", "goal.tolerance=1e-2",
                            "--set", 'goal.quantity="D12"', "--set", f'capsule.initial_shape="{msh}"'],
                           capture_output=True, text=True)
        print(r.stdout, r.stderr)
        expect(r.returncode == 1 and "capsule.initial_shape" in r.stderr and not os.path.exists(os.path.join(out, "plan.json")),
               f"capsule plan refuses a mesh-file initial shape: {r.stderr.strip()[-150:]}")


def check_default_tolerance():
    """Issue 22: RKC's time.tolerance, when the scene leaves it unset, comes from the mesh:
    the largest of 1e-2, 3e-3, 1e-3, ... whose time error (at most 0.30 x tolerance for P1,
    0.12 x for P2, measured) is below a third of the mesh's estimated discretization error E
    (summary.json tolerance, tolerance_source; the run's first line says so). Then the
    claim behind the rule on one scene: the Hooke capsule at Ca_s = 0.6 on icosphere:320 (E
    2.6e-2, tolerance 1e-2) to t = 2 has a time error in D12, against the same run at
    tolerance 1e-5, below E/3 (docs/time_tolerance.md measures seven scenes). A tolerance
    given is kept; P2 icosphere:80 (E 2.3e-3, bound E/0.36 = 6.5e-3) takes 3e-3; Euler has
    no tolerance."""
    base = sets(capsule__mesh="icosphere:320", time__scheme='"rkc"', time__t_end=2.0,
                output__fields="false")
    with tempfile.TemporaryDirectory() as d:
        out = {k: os.path.join(d, k) for k in ("default", "ref", "given", "p2", "euler")}
        r = run("--out", out["default"], *base)
        s = summary(out["default"])
        e = s["far_field"]["estimated_discretization_error"]
        expect(r.returncode == 0 and s["tolerance"] == 1e-2 and s["tolerance_source"].startswith("default")
               and "time.tolerance = 0.01 (default from the mesh" in r.stdout,
               f"icosphere:320, no time.tolerance: {s['tolerance']:g} ({s['tolerance_source']})")
        expect(s["tolerance"] <= e / 0.9 < s["tolerance"] * 10 / 3,
               f"the largest grid value at most E/(3 x 0.30) = {e / 0.9:.3g}")
        expect(run("--out", out["ref"], *base, *sets(time__tolerance=1e-5)).returncode == 0, "reference run at 1e-5")
        ref = summary(out["ref"])
        err = abs(s["D12"] - ref["D12"]) / ref["D12"]
        expect(err < e / 3, f"time error at the default {err:.2e} < E/3 = {e / 3:.2e} "
               f"({s['evaluations']} evaluations against {ref['evaluations']} at 1e-5)")
        expect(ref["tolerance"] == 1e-5 and ref["tolerance_source"] == "scene", "a given tolerance is kept")
        r = run("--out", out["p2"], *sets(capsule__mesh="icosphere:80", capsule__element='"p2"',
                                          time__scheme='"rkc"', time__t_end=0.1, output__fields="false"))
        s = summary(out["p2"])
        expect(r.returncode == 0 and s["tolerance"] == 3e-3,
               f"P2 icosphere:80 (E {s['far_field']['estimated_discretization_error']:.2g}): {s['tolerance']:g}")
        r = run("--out", out["euler"], *sets(capsule__mesh="icosphere:80", time__t_end=0.1, output__fields="false"))
        expect(r.returncode == 0 and "tolerance" not in summary(out["euler"]), "Euler: no tolerance in summary.json")
        # A checkpoint of an unset tolerance is not one of a given 1e-4 (the old default's
        # value): --resume with the tolerance given is refused naming the key.
        import signal
        cut = os.path.join(d, "cut")
        long = [*base, *sets(time__t_end=30, output__checkpoint_interval=0.2)]
        hold = Hold(after_step=30)
        p = subprocess.Popen([CAPSULE, "run", SCENE, "--no-progress", "--out", cut, *long],
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=hold.env())
        hold.wait(p)
        p.send_signal(signal.SIGTERM)
        p.wait()
        r = run("--out", cut, *long, *sets(time__tolerance=1e-4), "--resume")
        expect(p.returncode == 143 and r.returncode == 1 and "time.tolerance" in r.stderr,
               f"resume with time.tolerance given where the checkpoint's was unset: refused "
               f"({r.stderr.strip().splitlines()[-1][:160] if r.stderr.strip() else ''})")


def check_bending():
    """Issue 23: a Helfrich bending energy on a membrane (capsule.bending_modulus).
    The published case of an initially spherical neo-Hookean capsule with bending in
    shear: Ca = mu a gamma_dot / E_s = 0.05 and E_b/(a^2 E_s) = 0.0375 with E_s = 3 G_s
    (the neo-Hookean tension E_s/(3 l1 l2) (l1^2 - 1/(l1 l2)^2), e.g. Basilisk's
    neo-hookean-ft.h), i.e. Ca_s = 0.15 and E_b = kappa/(G_s ell^2) = 0.1125 here, lambda = 1,
    Helfrich with c0 = 0. Its steady Taylor deformation D in the shear plane is 0.133-0.167
    across six published methods (Pozrikidis 2001 0.143, Le 2010 0.146, Zhu & Brandt 2015
    0.154, Guckenberger et al. 2016 0.133 (their methods C/S, boundary integral), Le 2009 and
    Huang 2012 0.164-0.167; read off the digitized curves of Huet & Wachs' Basilisk test
    bending_shear.c). On icosphere:1280 (RKC, t = 4) D_radii must lie in that range widened
    by 2 %, and the pure membrane must deform more (D12 0.27). mpirun -n 2 equals serial to
    1e-10; SIGTERM + resume equals the uninterrupted run byte for byte; the keys' misuse is
    refused naming the key."""
    case = sets(capsule__law='"neo_hookean"', flow__Ca_s=0.15, time__scheme='"rkc"',
                time__t_end=4.0, output__fields="false")
    with tempfile.TemporaryDirectory() as d:
        b, m = os.path.join(d, "bending"), os.path.join(d, "membrane")
        r = run("--out", b, *case, *sets(capsule__bending_modulus=0.1125))
        s = summary(b)
        expect(r.returncode == 0 and s["model"] == "membrane/neo_hookean+helfrich"
               and abs(s["bending_kappa"] - 0.1125 / 0.15) < 1e-12,
               f"bending run: {s.get('model')}, kappa = E_b G_s ell^2 = {s.get('bending_kappa')}")
        expect(0.133 * 0.98 < s["D_radii"] < 0.167 * 1.02,
               f"D in the shear plane {s['D_radii']:.4f} within the published 0.133-0.167 (+-2 %); "
               f"Guckenberger et al. 2016: 0.1334 ({(s['D_radii'] / 0.1334 - 1) * 100:+.1f} %)")
        expect(run("--out", m, *case).returncode == 0, "the same capsule without bending")
        expect(summary(m)["D12"] > 1.5 * s["D12"],
               f"bending lowers D12: {summary(m)['D12']:.4f} without, {s['D12']:.4f} with")
        # MPI: the distributed membrane adds the (replicated) bending at its owned nodes.
        env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
                   OMP_NUM_THREADS="1")
        short = [*case, *sets(capsule__bending_modulus=0.1125, capsule__mesh="icosphere:320",
                              time__t_end=1.0, capsule__spontaneous_curvature=0.5)]
        one, two = os.path.join(d, "one"), os.path.join(d, "two")
        r1 = run("--out", one, *short)
        r2 = subprocess.run(["mpirun", "-n", "2", "--oversubscribe", CAPSULE, "run", SCENE,
                             "--no-progress", "--out", two, *short], capture_output=True,
                            text=True, env=env)
        h1, h2 = history(one), history(two)
        diff = max(abs(float(a[k]) - float(c[k])) for a, c in zip(h1, h2) for k in a)
        expect(r1.returncode == 0 and r2.returncode == 0 and len(h1) == len(h2) and diff < 1e-10,
               f"mpirun -n 2 with bending and c0 = 0.5: {len(h2)} rows, max difference {diff:.1e}")
        # SIGTERM and resume: the bending wall keeps no state of its own beyond the
        # membrane's; the resumed history equals the uninterrupted one byte for byte.
        import signal
        whole, cut = os.path.join(d, "whole"), os.path.join(d, "cut")
        long = [*short, *sets(time__t_end=12.0, output__checkpoint_interval=0.2)]
        expect(run("--out", whole, *long).returncode == 0, "uninterrupted bending run to t = 12")
        hold = Hold(after_step=40)
        p = subprocess.Popen([CAPSULE, "run", SCENE, "--no-progress", "--out", cut, *long],
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=hold.env())
        hold.wait(p)
        p.send_signal(signal.SIGTERM)
        p.wait()
        r = run("--out", cut, *long, "--resume")
        same = open(os.path.join(whole, "history.csv")).read() == open(os.path.join(cut, "history.csv")).read()
        expect(p.returncode == 143 and r.returncode == 0 and same,
               f"SIGTERM (exit {p.returncode}) and --resume: history.csv byte-identical: {same}")
        for extra, key in ((sets(capsule__wall='"shell"', capsule__thickness=0.05,
                                 capsule__bending_modulus=0.01), "capsule.bending_modulus"),
                           (sets(capsule__spontaneous_curvature=1.0), "capsule.spontaneous_curvature"),
                           (sets(capsule__bending_modulus=-0.01), "capsule.bending_modulus"),
                           (sets(capsule__bending_modulus=0.0), "capsule.bending_modulus")):
            out = os.path.join(d, "bad")
            r = run("--out", out, *extra)
            expect(r.returncode != 0 and key in r.stderr and not os.path.exists(os.path.join(out, "history.csv")),
                   f"refused naming {key}: {r.stderr.strip().splitlines()[-1][:150] if r.stderr.strip() else ''}")


def check_rkc_strong_load():
    """RKC at a strong elastic load: an inflated Hooke capsule (capsule.inflation = 1.05)
    at Ca_s = 0.01 (a prestress load ~30 times the shear's) on icosphere:320 at
    time.tolerance = 1e-5. With the hard switch from the accurate rule to the far rule at
    fluid.correction_factor diameters (fluid.correction_blend = 0) the velocity jumps where
    an element crosses that radius and the step control underflows (at t = 0.009); with
    the default for RKC (a C2 blend over 0.1 of the radius) the run reaches t = 0.04 (4x
    the old failure), and its D12 equals, to 1e-4 (the far rule's split error), the run
    with the accurate rule everywhere (fluid.correction_factor = 100: no switch at all)."""
    base = sets(capsule__mesh="icosphere:320", capsule__inflation=1.05, flow__Ca_s=0.01,
                time__scheme='"rkc"', time__tolerance=1e-5, time__t_end=0.04,
                output__fields="false")
    with tempfile.TemporaryDirectory() as d:
        hard, smooth, exact = (os.path.join(d, k) for k in ("hard", "smooth", "exact"))
        r = run("--out", hard, *base, *sets(fluid__correction_blend=0))
        expect(r.returncode == 3 and "underflow" in r.stdout + r.stderr,
               "the hard switch: step-size underflow (exit 3)")
        r = run("--out", smooth, *base)
        s = summary(smooth)
        expect(r.returncode == 0 and s["correction_blend"] == 0.1 and abs(s["t"] - 0.04) < 1e-12,
               f"the default blend {s.get('correction_blend')}: reaches t = {s.get('t')}")
        r = run("--out", exact, *base, *sets(fluid__correction_factor=100))
        e = summary(exact)
        expect(r.returncode == 0 and abs(s["D12"] - e["D12"]) < 1e-4 * e["D12"],
               f"D12 {s['D12']:.9f} against {e['D12']:.9f} with the accurate rule everywhere")


def check_shell_mpi():
    """Issue 22: the shell wall under mpirun, both layouts (capsule.shell_layout), on the
    shell capsule alpha = 0.02, Ca_s = 0.3, icosphere:320, 2 ranks.
    Replicated (the default): every rank holds the whole shell (its own DOLFINx mesh on
    MPI_COMM_SELF, the sequential condensed solve) and the fluid's targets are split: an
    RKC run (tolerance 1e-4, to 3) equals the serial run byte for byte in history.csv and
    in every summary result, and the same run stopped by SIGTERM and continued by
    `mpirun -n 2 capsule resume` equals it in every output file (checkpoint parts per rank).
    Distributed: the wall mesh partitioned over the 2 ranks, parallel assembly and MUMPS:
    an RKC run within 1e-6 of the serial history (interpolated at the serial times: a
    step decision can flip on a different rounding); explicit Euler (fixed steps) within
    1e-10 of the serial run in every history value and summary result, and the same
    stopped by SIGTERM and resumed within 1e-10 of both the uninterrupted 2-rank run and
    the serial one. Prints the layouts' seconds (not asserted: the machine's load
    decides)."""
    import signal
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    mpi = ["mpirun", "-n", "2", "--oversubscribe"]
    import time
    base = sets(capsule__mesh="icosphere:320", capsule__wall='"shell"', capsule__thickness=0.02,
                flow__Ca_s=0.3, output__fields_interval=0.25)
    args = base + sets(time__t_end=3.0, time__scheme='"rkc"', time__tolerance=1e-4)
    distributed = sets(capsule__shell_layout='"distributed"')

    def stopped_and_resumed(out_dir, run_args, rows, what):
        """A 2-rank run stopped by SIGTERM halfway (checkpoints every 0.1) and continued by
        `mpirun -n 2 capsule resume`. The ranks hold after step rows // 2 until the signal
        (the fault hook): it failed 4 times in 5 when the signal was sent at a history row
        of a 1.7 s run, which ended first."""
        hold = Hold(after_step=rows // 2)
        p = subprocess.Popen([*mpi, CAPSULE, "run", SCENE, "--no-progress", "--out", out_dir,
                              *run_args, *sets(output__checkpoint_interval=0.1)],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                             env=hold.env(dict(env, OMP_NUM_THREADS="1")))
        hold.wait(p, what)
        p.send_signal(signal.SIGTERM)
        out, err = p.communicate(timeout=300)
        ck = os.path.join(out_dir, "checkpoint")
        parts = sorted(f for f in os.listdir(ck) if f.endswith(".bin")) if os.path.isdir(ck) else []
        expect(p.returncode != 0 and len(parts) == 2 and "capsule resume" in out + err,
               f"{what}, SIGTERM under mpirun: exit {p.returncode}, checkpoint parts {parts}")
        r = subprocess.run([*mpi, CAPSULE, "resume", out_dir, "--no-progress"], capture_output=True,
                           text=True, env=dict(env, OMP_NUM_THREADS="1"))
        print(r.stdout[-400:], r.stderr[-400:])
        expect(r.returncode == 0, f"{what}: mpirun -n 2 capsule resume completes the run")
    def results(s):
        return {k: v for k, v in s.items() if not any(n in k for n in NOT_RESULTS)
                and k not in ("mpi_ranks", "omp_threads", "shell_ranks")}
    with tempfile.TemporaryDirectory() as td:
        ser, rep, par = (os.path.join(td, k) for k in ("serial", "replicated", "mpi"))
        r = subprocess.run([CAPSULE, "run", SCENE, "--no-progress", "--out", ser, *args],
                           capture_output=True, text=True, env=dict(env, OMP_NUM_THREADS="2"))
        expect(r.returncode == 0, "serial shell run")
        s1 = summary(ser)
        expect(s1["shell_ranks"] == 1, f"serial: shell_ranks {s1['shell_ranks']}")
        cmd = [*mpi, CAPSULE, "run", SCENE, "--no-progress", "--out", rep, *args]
        r = subprocess.run(cmd, capture_output=True, text=True, env=dict(env, OMP_NUM_THREADS="1"))
        print("$", " ".join(cmd), "->", r.returncode)
        print(r.stdout, r.stderr, sep="")
        expect(r.returncode == 0, "2-rank replicated shell run succeeds")
        same = open(os.path.join(ser, "history.csv")).read() == open(os.path.join(rep, "history.csv")).read()
        s2 = summary(rep)
        diff = [k for k in results(s1) if s1.get(k) != s2.get(k)]
        expect(same and not diff and s2["mpi_ranks"] == 2 and s2["shell_ranks"] == 1,
               f"replicated, 2 ranks = serial: history.csv byte for byte ({len(history(ser))} rows), "
               "summary results equal" + (f"; differ: {diff}" if diff else ""))
        rcut = os.path.join(td, "replicated_cut")
        stopped_and_resumed(rcut, args, len(history(rep)), "replicated")
        same_outputs(rcut, rep, "2-rank replicated shell, SIGTERM + resume")
        cmd = [*mpi, CAPSULE, "run", SCENE, "--no-progress", "--out", par, *args, *distributed]
        r = subprocess.run(cmd, capture_output=True, text=True, env=dict(env, OMP_NUM_THREADS="1"))
        print("$", " ".join(cmd), "->", r.returncode)
        print(r.stdout[-600:], r.stderr[-600:], sep="")
        expect(r.returncode == 0, "2-rank distributed shell run succeeds")
        s3 = summary(par)
        # RKC's adaptive steps: an accept/reject decision near the threshold can go the
        # other way on a different rounding (measured: one step at t = 1.24, 1.2e-8 in D12),
        # so the histories are compared at the serial run's times, interpolated, against a
        # bound far below the time tolerance (1e-4); the 1e-10 comparison is the fixed-step one.
        import numpy as np
        h1, h3 = history(ser), history(par)
        t1 = np.array([float(r["t"]) for r in h1])
        t3 = np.array([float(r["t"]) for r in h3])
        worst = max(np.max(np.abs(np.interp(t1, t3, [float(r[k]) for r in h3])
                                  - np.array([float(r[k]) for r in h1]))) for k in h1[0] if k != "t")
        shifted = sum(1 for a in t1 if np.min(np.abs(t3 - a)) > 1e-12)
        expect(worst <= 1e-6 and s3["shell_ranks"] == 2,
               f"distributed, 2 ranks, RKC: {len(h3)} history rows against serial {len(h1)} "
               f"({shifted} at other times), largest difference {worst:.2e} (<= 1e-6), "
               f"shell_ranks {s3['shell_ranks']}")
        print(f"seconds: 1 rank x 2 threads {s1['loop_seconds']:.2f} (fluid {s1['fluid_seconds']:.2f}, "
              f"wall {s1['wall_model_seconds']:.2f}); 2 ranks x 1 thread, replicated "
              f"{s2['loop_seconds']:.2f} (wall {s2['wall_model_seconds']:.2f}), distributed "
              f"{s3['loop_seconds']:.2f} (wall {s3['wall_model_seconds']:.2f})")

        def close(a, b):
            """Rows, largest history difference, and the summary results off by > 1e-10."""
            ha, hb = history(a), history(b)
            worst = max(abs(float(x[k]) - float(y[k])) for x, y in zip(ha, hb) for k in x) \
                if len(ha) == len(hb) else float("inf")
            ra, sb = results(summary(a)), summary(b)
            off = [(k, v, sb.get(k)) for k, v in ra.items()
                   if isinstance(v, (int, float)) and not isinstance(v, bool)
                   and not abs(v - sb.get(k, float("nan"))) <= 1e-10 * max(1.0, abs(v))]
            return len(ha), worst, off
        # Fixed steps (explicit Euler): the 1e-10 comparisons, resume included.
        euler = base + sets(time__scheme='"euler"', time__t_end=3.0)
        euler_d = euler + distributed
        eser, epar, ecut = (os.path.join(td, k) for k in ("euler_serial", "euler_mpi", "euler_cut"))
        r = subprocess.run([CAPSULE, "run", SCENE, "--no-progress", "--out", eser, *euler],
                           capture_output=True, text=True, env=dict(env, OMP_NUM_THREADS="1"))
        expect(r.returncode == 0, "serial shell run, explicit Euler")
        r = subprocess.run([*mpi, CAPSULE, "run", SCENE, "--no-progress", "--out", epar, *euler_d],
                           capture_output=True, text=True, env=dict(env, OMP_NUM_THREADS="1"))
        expect(r.returncode == 0, "2-rank distributed shell run, explicit Euler")
        n, worst, off = close(eser, epar)
        expect(worst <= 1e-10 and not off and summary(epar)["shell_ranks"] == 2,
               f"distributed, 2 ranks, explicit Euler ({n} rows): history within {worst:.1e} of "
               f"serial (<= 1e-10), every summary result within 1e-10" + (f"; off: {off}" if off else ""))
        stopped_and_resumed(ecut, euler_d, n, "distributed")
        expect(summary(ecut).get("resumed_from_step", 0) > 0, "the run was resumed from a checkpoint")
        for ref, what in ((epar, "the uninterrupted 2-rank run"), (eser, "the serial run")):
            n, worst, off = close(ref, ecut)
            expect(worst <= 1e-10 and not off,
                   f"distributed, stopped by SIGTERM and resumed: history within {worst:.1e} of "
                   f"{what} (<= 1e-10), summary results within 1e-10" + (f"; off: {off}" if off else ""))

# --- Issue 36: the defects of the third fault-injection round, each with its test. ---
def check_start_guards():
    """Starts that cannot be right are refused before step 1, and starts that are right
    run (issue 36, item 2):
    - 11: capsule.mesh = "red_cell:1280" with capsule.initial_shape = "red_cell" mapped the
      cell's nodes through the sphere-to-cell map again (six huge flat triangles, nodes
      moved by 0.86 ell; every wall stopped at step 1): now the identity, so its first
      history row equals the reference start's, byte for byte; a start that squashes the
      mesh (a .msh start with a node moved 99 % of the way to a neighbour) is refused
      naming both keys, nothing written, while a wide start that fits (a red_cell mesh
      started as a sphere) runs; a mirror-image .msh start is refused too (the reader
      turns its triangles outward, so they are no longer the reference's).
    - 5: capsule.bending_modulus = 100 (inside its documented range [0, 100]) stopped at
      step 1 as a run-away ("a node moves at 138 ell*rate") at any time step: the bending
      relaxation of the discrete sphere moves nodes at ~0.25 (E_b/Ca_s)(ell/dx) ell*rate
      (measured, icosphere:80-5120). Now RKC runs it to t = 1 on icosphere:320, the volume
      held to 1e-3.
    - 4: stop.steady_window = 0.01 stopped "steady" after one step (D12 = 0.010 against
      ~0.40): a window below one unit of flow time is refused naming the key.
    - Minor: a range error shows the value as given (20.0000001 was printed as 20);
      OMP_NUM_THREADS = '1,' is refused."""
    with tempfile.TemporaryDirectory() as td:
        short = sets(time__t_end=0.02, output__fields="false")
        ref, same = os.path.join(td, "ref"), os.path.join(td, "same")
        r1 = run("--out", ref, *short, *sets(capsule__mesh='"red_cell:1280"'))
        r2 = run("--out", same, *short, *sets(capsule__mesh='"red_cell:1280"',
                                              capsule__initial_shape='"red_cell"'))
        row0 = lambda d: open(os.path.join(d, "history.csv")).read().splitlines()[1]
        expect(r1.returncode == 0 and r2.returncode == 0 and row0(ref) == row0(same),
               "red_cell:1280 started as \"red_cell\": the identity (the first history row "
               "equals the reference start's)")
        # A wide start that fits (a red_cell mesh started as a sphere: stretches 1.27, 0.096)
        # runs; one that squashes the mesh is refused.
        r = run("--out", os.path.join(td, "sph"), *short, *sets(capsule__mesh='"red_cell:1280"',
                                                                 capsule__initial_shape='"sphere"'))
        expect(r.returncode == 0, "red_cell:1280 started as a sphere runs")
        r = subprocess.run([CAPSULE, "run", SCENE, "--no-progress", "--out", os.path.join(td, "m"),
                            *sets(capsule__mesh='"icosphere:80"', time__t_end=0.001, time__dt=0.001)],
                           capture_output=True, text=True)
        import h5py
        with h5py.File(os.path.join(td, "m", "fields.h5"), "r") as f:
            x = f["frame0/position"][:] - f["frame0/displacement"][:]
            tri = f["topology"][:]

        def write_msh(path, pts):
            with open(path, "w") as f:
                f.write("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Entities\n0 0 1 0\n1 -2 -2 -2 2 2 2 0 0\n$EndEntities\n")
                f.write(f"$Nodes\n1 {len(pts)} 1 {len(pts)}\n2 1 0 {len(pts)}\n")
                f.write("".join(f"{i + 1}\n" for i in range(len(pts))))
                f.write("".join(f"{p[0]:.17g} {p[1]:.17g} {p[2]:.17g}\n" for p in pts))
                f.write(f"$EndNodes\n$Elements\n1 {len(tri)} 1 {len(tri)}\n2 1 2 {len(tri)}\n")
                f.write("".join(f"{k + 1} {t[0] + 1} {t[1] + 1} {t[2] + 1}\n" for k, t in enumerate(tri)))
                f.write("$EndElements\n")
        # node 0 moved 99 % of the way to a neighbour: its triangles squashed to ~0.01
        squashed = x.copy()
        nb = [int(v) for t in tri if 0 in t for v in t if v != 0][0]
        squashed[0] = x[0] + 0.99 * (x[nb] - x[0])
        mesh = os.path.join(td, "squashed.msh")
        write_msh(mesh, squashed)
        out = os.path.join(td, "bad")
        r = run("--out", out, *short, *sets(capsule__mesh='"icosphere:80"', capsule__initial_shape=f'"{mesh}"'))
        words = ("capsule.initial_shape", "capsule.mesh", "compressed")
        expect(r.returncode == 1 and all(w in r.stderr for w in words) and not os.path.exists(out),
               f"a squashed start: refused before step 1 naming {words}, nothing written")
        # An inside-out start: the reference mirrored (x -> -x) as a .msh of the same
        # triangles.
        mesh = os.path.join(td, "mirror.msh")
        write_msh(mesh, x * [-1, 1, 1])
        out = os.path.join(td, "mirror")
        r = run("--out", out, *short, *sets(capsule__mesh='"icosphere:80"',
                                             capsule__initial_shape=f'"{mesh}"'))
        expect(r.returncode == 1 and "capsule.initial_shape" in r.stderr and not os.path.exists(out),
               "a mirror-image start: refused naming capsule.initial_shape, nothing written")
        # 5: a stiff bending energy inside its range
        out = os.path.join(td, "eb100")
        r = run("--out", out, *sets(capsule__mesh='"icosphere:320"', capsule__bending_modulus=100,
                                    time__scheme='"rkc"', time__t_end=1.0, output__fields="false"))
        s = summary(out) if os.path.exists(os.path.join(out, "summary.json")) else {}
        expect(r.returncode == 0 and s.get("status") == "ok" and abs(s["volume_rel_change"]) < 1e-3,
               f"capsule.bending_modulus = 100 (E_b/Ca_s = 167) on icosphere:320, RKC: runs to t = 1 "
               f"(exit {r.returncode}, volume change {s.get('volume_rel_change', float('nan')):.1e})")
        # 4: a steady window that proves nothing
        for w in (0.01, 0.1):
            out = os.path.join(td, f"w{w}")
            r = run("--out", out, *sets(capsule__mesh='"icosphere:320"', time__t_end='"steady"',
                                        stop__steady_window=w))
            expect(r.returncode == 1 and "stop.steady_window" in r.stderr and not os.path.exists(out),
                   f"stop.steady_window = {w}: refused naming the key, nothing written")
        # Minor: the value of a range error as given; OMP_NUM_THREADS = '1,'
        r = run("--out", os.path.join(td, "vr"), *sets(flow__viscosity_ratio=20.0000001))
        expect(r.returncode == 1 and "20.0000001" in r.stderr, "a range error shows 20.0000001, not 20")
        r = run("--out", os.path.join(td, "inf"), *sets(capsule__inflation=1.5000001))
        expect(r.returncode == 1 and "1.5000001" in r.stderr, "a range error shows 1.5000001, not 1.5")
        r = subprocess.run([CAPSULE, "run", SCENE, "--out", os.path.join(td, "omp")],
                           capture_output=True, text=True, env=dict(os.environ, OMP_NUM_THREADS="1,"))
        expect(r.returncode == 1 and "OMP_NUM_THREADS" in r.stderr, "OMP_NUM_THREADS = '1,': refused")


def check_earlier_results_kept():
    """A new run into a directory never loses the earlier run's results before it has
    started (issue 36, item 2): the earlier files are set aside (DIR/.replaced) and put
    back if the run cannot start, deleted once its first step is done.
    - 2: OMP_STACKSIZE=100G: libgomp could not start its threads after the directory had
      been cleared (summary, xdmf and profiles lost): the threads now start first.
    - 1: a disk full at the start (a tmpfs, root only; skipped elsewhere): exit 4 on the
      lock file, and history.csv, fields.h5, fields.xdmf were gone: now every file stays.
    - a run killed before its first step: the earlier files are all in DIR or DIR/.replaced,
      and the next run puts them back before it sets them aside again.
    - 3: a resume while fields.h5 is held open by a reader (h5py, as ParaView): it said
      "missing or not HDF5" after deleting summary.json and the profiles: now it says the
      file is held open and changes nothing.
    - 10: a resume over a frame dataset of the wrong shape ended 0 with fields.h5 no
      longer matching fields.xdmf: refused, naming the dataset, nothing changed."""
    import h5py
    import shutil
    import signal
    small = sets(**SMALL, time__t_end=0.5, output__fields_interval=0.25)
    with tempfile.TemporaryDirectory() as td:
        d = os.path.join(td, "run")
        expect(run("--out", d, *small).returncode == 0, "the earlier run")
        before = tree_bytes(d)
        r = subprocess.run([CAPSULE, "run", SCENE, "--no-progress", "--out", d, *small],
                           capture_output=True, text=True,
                           env=dict(os.environ, OMP_NUM_THREADS="2", OMP_STACKSIZE="100G"))
        print(r.stdout, r.stderr)
        expect(r.returncode != 0 and tree_bytes(d) == before and not os.path.exists(os.path.join(d, ".replaced")),
               f"OMP_STACKSIZE=100G: the run cannot start (exit {r.returncode}) and every earlier file is as it was")
        # Killed before its first step (the fault hook holds step 1 back).
        hold = Hold(slow_step=0)
        p = subprocess.Popen([CAPSULE, "run", SCENE, "--no-progress", "--out", d, *small],
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=hold.env())
        hold.wait(p)
        p.send_signal(signal.SIGKILL)
        p.wait()
        aside = os.path.join(d, ".replaced")
        kept = {**{k: v for k, v in tree_bytes(d).items() if not k.startswith(".replaced")},
                **tree_bytes(aside)}
        expect(all(kept.get(k) == v for k, v in before.items()),
               "killed before its first step: every earlier file is in DIR or DIR/.replaced, unchanged")
        hold = Hold(slow_step=0)
        p = subprocess.Popen([CAPSULE, "run", SCENE, "--no-progress", "--out", d, *small],
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=hold.env())
        hold.wait(p)
        restored = tree_bytes(aside)
        p.send_signal(signal.SIGKILL)
        p.wait()
        expect(all(restored.get(k) == v for k, v in before.items()),
               "the next start put them back before setting them aside again")
        r = run("--out", d, *small, *sets(time__t_end=0.3))
        expect(r.returncode == 0 and not os.path.exists(aside)
               and abs(float(history(d)[-1]["t"]) - 0.3) < 1e-9,
               "a run that starts replaces them (DIR/.replaced removed after its first step)")
        # A resume while a reader holds fields.h5 open, and over a frame of the wrong shape.
        stopped = os.path.join(td, "stopped")
        hold = Hold(after_step=20)
        p = subprocess.Popen([CAPSULE, "run", SCENE, "--no-progress", "--out", stopped,
                              *sets(**SMALL, time__t_end=2, output__fields_interval=0.05)],
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=hold.env())
        hold.wait(p)
        p.send_signal(signal.SIGTERM)
        expect(p.wait() == 143, "a stopped run with its checkpoint")
        before = tree_bytes(stopped)
        with h5py.File(os.path.join(stopped, "fields.h5"), "r"):
            r = subprocess.run([CAPSULE, "resume", stopped, "--no-progress"], capture_output=True, text=True)
        print(r.stdout, r.stderr)
        expect(r.returncode == 1 and "holds it open" in r.stderr and tree_bytes(stopped) == before,
               "resume with fields.h5 open in h5py: refused, saying the file is held open; nothing changed")
        bad = os.path.join(td, "bad_frame")
        shutil.copytree(stopped, bad)
        with h5py.File(os.path.join(bad, "fields.h5"), "a") as f:
            n = f["frame1/load"].shape[0]
            del f["frame1/load"]
            f.create_dataset("frame1/load", data=[[0.0, 0.0]] * n)
        before = tree_bytes(bad)
        r = subprocess.run([CAPSULE, "resume", bad, "--no-progress"], capture_output=True, text=True)
        print(r.stdout, r.stderr)
        expect(r.returncode == 1 and "/frame1/load has shape" in r.stderr and tree_bytes(bad) == before,
               "resume over a frame dataset of the wrong shape: refused naming it, nothing changed")
        r = subprocess.run([CAPSULE, "resume", stopped, "--no-progress"], capture_output=True, text=True)
        expect(r.returncode == 0, "the untouched copy resumes")
    # A disk full at the start, over a finished run (a tmpfs: root only).
    with tempfile.TemporaryDirectory() as td, SmallDisk(os.path.join(td, "mnt"), "2m") as mounted:
        if not mounted:
            return
        mnt = os.path.join(td, "mnt")
        d = os.path.join(mnt, "run")
        expect(run("--out", d, *small).returncode == 0, "the earlier run on the tmpfs")
        before = tree_bytes(d)
        fill_disk(mnt)
        r = run("--out", d, *small)
        expect(r.returncode == 4 and tree_bytes(d) == before,
               f"a disk full at the start over a finished run: exit {r.returncode}, every earlier file kept")


def fill_disk(mnt):
    """Fill the file system of @p mnt (a SmallDisk) with MNT/filler until it is full."""
    try:
        with open(os.path.join(mnt, "filler"), "wb") as f:
            while True:
                f.write(b"\0" * 4096)
                f.flush()
    except OSError:
        pass


class SmallDisk:
    """A tmpfs of @p size mounted on the folder @p mnt for a with-block (root only): its
    value is True when mounted, False where mount is not permitted (the caller skips)."""

    def __init__(self, mnt, size):
        self.mnt, self.size, self.mounted = mnt, size, False

    def __enter__(self):
        os.makedirs(self.mnt, exist_ok=True)
        m = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={self.size}", "tmpfs", self.mnt],
                           capture_output=True, text=True)
        self.mounted = m.returncode == 0
        if not self.mounted:
            print("SKIPPED (the full-disk part): cannot mount a tmpfs here:", m.stderr)
        return self.mounted

    def __exit__(self, *exc):
        if self.mounted:
            subprocess.run(["umount", self.mnt])
        return False


def running(pid):
    """Process @p pid exists and is not a zombie (a dead child not yet reaped)."""
    try:
        return open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def check_outputs_and_children():
    """Failed writes and child processes (issue 36, item 2):
    - 8: `capsule keys > /dev/full` (also laws, run --help, characterize --json) exited 0
      with nothing written: now exit 4 with "cannot write to standard output".
    - 9: `capsule render` on a full disk left a Python traceback and a 0-byte PNG: the PNG
      is written beside and renamed, so a failed write is exit 4 with a message and no
      file (a 64 KiB tmpfs; root only, skipped elsewhere); --out into a missing folder is
      refused without a traceback.
    - 7: SIGTERM to `capsule render --movie` left capsule_render.py running: the signal
      reaches it and it ends with capsule; a gmsh reader dies with its parent.
    - Minor: NaN refused by render --time, wrinkles --window/--surface, motion --tolerance;
      `capsule frobnicate` names the unknown command; wrinkles on a history without its
      columns says so (it threw map::at); --out as a dangling symlink says so (it said "File
      exists"); a .geo with System is refused unless CAPSULE_ALLOW_GEO_COMMANDS=1."""
    import signal
    import time
    for cmd in (["keys"], ["laws"], ["run", "--help"],
                ["characterize", "--radius", "163e-6", "--Gs", "0.219", "--json"]):
        with open("/dev/full", "w") as full:
            r = subprocess.run([CAPSULE, *cmd], stdout=full, stderr=subprocess.PIPE, text=True)
        expect(r.returncode == 4 and "cannot write to standard output" in r.stderr,
               f"capsule {' '.join(cmd)} > /dev/full: exit {r.returncode}, says so")
    r = subprocess.run([CAPSULE, "frobnicate"], capture_output=True, text=True)
    expect(r.returncode == 1 and "unknown command 'frobnicate'" in r.stderr, "capsule frobnicate: names it")
    with tempfile.TemporaryDirectory() as td:
        d = os.path.join(td, "run")
        expect(run("--out", d, *sets(**SMALL, time__t_end=0.6, output__fields_interval=0.05)).returncode == 0,
               "a small run with frames")
        for cmd, opt in ((["render", d, "--time", "nan"], "--time"),
                         (["wrinkles", d, "--window", "nan"], "--window"),
                         (["wrinkles", d, "--surface", "nan"], "--surface"),
                         (["motion", d, "--tolerance", "nan"], "--tolerance")):
            r = subprocess.run([CAPSULE, *cmd], capture_output=True, text=True)
            expect(r.returncode == 1 and opt in r.stderr + r.stdout, f"{' '.join(cmd[:1] + cmd[2:])}: refused")
        r = subprocess.run([CAPSULE, "render", d, "--out", os.path.join(td, "no", "such", "p.png")],
                           capture_output=True, text=True)
        expect(r.returncode == 1 and "does not exist" in r.stderr and "Traceback" not in r.stderr,
               "render --out into a missing folder: refused, no traceback")
        bad = os.path.join(td, "bad")
        os.makedirs(bad)
        for f in ("summary.json",):
            open(os.path.join(bad, f), "w").write(open(os.path.join(d, f)).read())
        import shutil
        shutil.copytree(os.path.join(d, "profiles"), os.path.join(bad, "profiles"))
        open(os.path.join(bad, "history.csv"), "w").write("t,x\n0,1\n0.5,2\n")
        r = subprocess.run([CAPSULE, "wrinkles", bad, "--times", "0.5"], capture_output=True, text=True)
        expect(r.returncode == 1 and "has no theta_over_pi column" in r.stderr and "map::at" not in r.stderr,
               "wrinkles on a history without its columns: says which")
        link = os.path.join(td, "dangling")
        os.symlink(os.path.join(td, "nowhere"), link)
        r = run("--out", link, *sets(**SMALL, time__t_end=0.01))
        expect(r.returncode == 1 and "symbolic link" in r.stderr and "does not exist" in r.stderr,
               "--out a dangling symlink: says so")
        # A movie stopped by SIGTERM: the renderer ends too.
        hold = Hold()  # the renderer waits once it runs (CAPSULE_FAULT_RENDER_HOLD)
        p = subprocess.Popen([CAPSULE, "render", d, "--movie", os.path.join(td, "m.gif")],
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                             env=hold.env(dict(os.environ, CAPSULE_FAULT_RENDER_HOLD="1")))
        hold.wait(p, "capsule render")
        out = subprocess.run(["pgrep", "-f", "capsule_render.py " + d], capture_output=True, text=True).stdout
        kids = [int(x) for x in out.split()]
        p.send_signal(signal.SIGTERM)
        code = p.wait(timeout=120)
        for _ in range(500):  # the renderer's exit after the signal (at most 10 s)
            if not any(running(k) for k in kids):
                break
            time.sleep(0.02)
        alive = [k for k in kids if running(k)]
        for k in alive:
            os.kill(k, signal.SIGKILL)
        expect(kids and not alive and code == 128 + signal.SIGTERM,
               f"SIGTERM to capsule render --movie: exit {code}, the renderer ended too (children {kids}, left {alive})")
        # SIGTERM during a gmsh read: the forked reader dies with capsule (a sphere meshed
        # at h = 0.002: minutes of meshing, the signal lands inside it).
        big = os.path.join(td, "big.geo")
        open(big, "w").write('SetFactory("OpenCASCADE");\nSphere(1) = {0, 0, 0, 1};\n'
                             'Mesh.MeshSizeMax = 0.002;\nMesh.MeshSizeMin = 0.002;\n')
        p = subprocess.Popen([CAPSULE, "mesh", big], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        kids = []
        while not kids and p.poll() is None:
            try:
                kids = [int(x) for x in open(f"/proc/{p.pid}/task/{p.pid}/children").read().split()]
            except OSError:
                pass
            time.sleep(0.01)
        p.send_signal(signal.SIGTERM)
        p.wait(timeout=60)
        for _ in range(500):
            if not any(running(k) for k in kids):
                break
            time.sleep(0.02)
        alive = [k for k in kids if running(k)]
        for k in alive:
            try:
                os.kill(k, signal.SIGKILL)
            except OSError:
                pass
        expect(kids and not alive, f"SIGTERM during a gmsh read: the reader ended too (children {kids}, left {alive})")
        geo = os.path.join(td, "evil.geo")
        flag = os.path.join(td, "ran")
        open(geo, "w").write(f'System "touch {flag}";\nSphere(1) = {{0, 0, 0, 1}};\n')
        r = subprocess.run([CAPSULE, "mesh", geo], capture_output=True, text=True)
        expect(r.returncode == 1 and "CAPSULE_ALLOW_GEO_COMMANDS" in r.stderr and not os.path.exists(flag),
               "a .geo with System: refused, the command not run")
        r = subprocess.run([CAPSULE, "mesh", geo], capture_output=True, text=True,
                           env=dict(os.environ, CAPSULE_ALLOW_GEO_COMMANDS="1"))
        expect(os.path.exists(flag), "with CAPSULE_ALLOW_GEO_COMMANDS=1 it is the user's to run")
        # A full disk under render (a 64 KiB tmpfs).
        mnt = os.path.join(td, "mnt")
        with SmallDisk(mnt, "64k") as mounted:
            if not mounted:
                return
            png = os.path.join(mnt, "p.png")
            r = subprocess.run([CAPSULE, "render", d, "--out", png, "--dpi", "300"], capture_output=True, text=True)
            print(r.stdout, r.stderr)
            expect(r.returncode == 4 and "Traceback" not in r.stderr and not os.listdir(mnt),
                   f"render on a full disk: exit {r.returncode}, a message, no file left ({os.listdir(mnt)})")


def check_drop_volume():
    """A wall with a large isotropic tension keeps its volume (issue 36, item 3): a drop, the
    law W = G_s Js (forms/laws/surface_tension.py: an interfacial tension gamma = G_s),
    Ca = mu gamma_dot ell / gamma = 0.05, RKC 1e-3.
    - P2 icosphere:320: the volume correction held the flat polyhedron's volume while the
      run measures the curved one; the drop swelled (+4.8 % by t = 3 at lambda = 0.2,
      +1 % at lambda = 1 with fluid.keep_volume). Now within 1e-3 at lambda = 1 (t = 3) and
      0.2 (t = 1), and D12 at lambda = 1 within 5 % of Taylor's small-deformation drop,
      D = Ca (19 lambda + 16) / (16 lambda + 16) = 35/32 Ca (Taylor 1932, Proc. R. Soc. A
      138; for lambda = 1 also Barthes-Biesel & Acrivos 1973).
    - P1 icosphere:1280 at lambda = 1: the single layer's discrete flux under the load at
      rest lost 5 % by t = 2.5 (stopped as unstable): a law with a tension at rest now
      keeps the volume by default, as a prestressed capsule does; at lambda = 0.2 (the
      contrast path keeps it always) within 1e-3 too."""
    drop = sets(capsule__law='"surface_tension"', flow__Ca_s=0.05, time__scheme='"rkc"',
                time__tolerance=1e-3, output__fields="false")
    taylor = 0.05 * 35 / 32
    cases = (("P2 icosphere:320, lambda = 1", sets(capsule__mesh='"icosphere:320"', capsule__element='"p2"',
                                                   fluid__keep_volume="true", time__t_end=3.0), True),
             ("P2 icosphere:320, lambda = 0.2", sets(capsule__mesh='"icosphere:320"', capsule__element='"p2"',
                                                     flow__viscosity_ratio=0.2, time__t_end=1.0), False),
             ("P1 icosphere:1280, lambda = 1", sets(capsule__mesh='"icosphere:1280"', time__t_end=3.0), False),
             ("P1 icosphere:1280, lambda = 0.2", sets(capsule__mesh='"icosphere:1280"',
                                                      flow__viscosity_ratio=0.2, time__t_end=1.0), False))
    with tempfile.TemporaryDirectory() as td:
        for k, (name, extra, against_taylor) in enumerate(cases):
            out = os.path.join(td, f"c{k}")
            r = run("--out", out, *drop, *extra)
            s = summary(out) if os.path.exists(os.path.join(out, "summary.json")) else {}
            dv = s.get("volume_rel_change", float("nan"))
            expect(r.returncode == 0 and abs(dv) < 1e-3,
                   f"{name}: exit {r.returncode}, volume change {dv:.2e} (|.| < 1e-3), D12 {s.get('D12', float('nan')):.4f}")
            if against_taylor:
                expect(abs(s["D12"] / taylor - 1) < 0.05,
                       f"{name}: D12 {s['D12']:.4f} against Taylor's {taylor:.4f} ({100 * (s['D12'] / taylor - 1):+.1f} %)")


def check_ros2():
    """The linearly implicit scheme time.scheme = "ros2" (issue 37) against independent
    references: RKC at a tolerance 1e-4 to 1e-3 finer (a different method), its error
    falling with the tolerance; stable at 190x Euler's default step, where Euler at that step is
    not (L-stability); the local preconditioner changes the iterations, not the result;
    a shell (no assembled tangent: finite differences of its load, preconditioned by the
    Hooke membrane of its in-plane modulus) agrees with RKC; the
    preconditioner key is refused for other schemes."""
    base = dict(capsule__mesh="icosphere:320", output__fields="false", time__t_end=1)
    D = lambda d: float(history(d)[-1]["D12"])
    with tempfile.TemporaryDirectory() as td:
        out = lambda name: os.path.join(td, name)
        # 1. Ca_s = 0.6 to t = 1: the global error follows the tolerance (measured D12
        # errors 1.7e-4 and 1.6e-5 at 1e-3 and 1e-4 against RKC at 1e-7).
        expect(run("--out", out("ref"), *sets(**base, time__scheme="rkc", time__tolerance=1e-7)).returncode == 0,
               "RKC reference at 1e-7")
        err = {}
        for tol in (1e-3, 1e-4):
            r = run("--out", out(f"r{tol}"), *sets(**base, time__scheme="ros2", time__tolerance=tol))
            expect(r.returncode == 0 and summary(out(f"r{tol}"))["status"] == "ok", f"ros2 at {tol} runs")
            err[tol] = abs(D(out(f"r{tol}")) - D(out("ref")))
            expect(err[tol] < tol, f"ros2 at {tol}: D12 error {err[tol]:.2e} < {tol:g}")
        expect(err[1e-3] / err[1e-4] > 4, f"the error falls with the tolerance ({err[1e-3] / err[1e-4]:.1f}x for 10x)")
        # 2. Ca_s = 0.005: Euler's Eq. 19 step is 2.7e-4; ROS2 at a fixed 0.05 is stable and
        # accurate (D12 within 2 % of RKC at 1e-6; measured 0.7 %), Euler at 0.05 is not.
        stiff = dict(base, flow__Ca_s=0.005)
        expect(run("--out", out("sref"), *sets(**stiff, time__scheme="rkc", time__tolerance=1e-6)).returncode == 0,
               "stiff RKC reference")
        r = run("--out", out("sfix"), *sets(**stiff, time__scheme="ros2", time__dt=0.05))
        expect(r.returncode == 0, "ros2 at dt = 0.05 (190x Euler's default step) runs to the end")
        rel = abs(D(out("sfix")) / D(out("sref")) - 1)
        expect(rel < 0.02, f"ros2 at dt = 0.05: D12 {D(out('sfix')):.5f} within 2 % of RKC's {D(out('sref')):.5f} ({100 * rel:.2f} %)")
        r = run("--out", out("seul"), *sets(**stiff, time__scheme="euler", time__dt=0.05))
        expect(r.returncode == 3, "Euler at the same dt goes unstable (exit 3)")
        # 2b. ROS34PW2 (third order, stiffly accurate) on the same stiff scene: measured D12
        # error 2.1e-6 at tolerance 1e-3 (ROS2: 6.5e-5), in 27 steps.
        r = run("--out", out("s34"), *sets(**stiff, time__scheme="ros34pw2", time__tolerance=1e-3))
        e34 = abs(D(out("s34")) - D(out("sref")))
        expect(r.returncode == 0 and e34 < 1e-5, f"ros34pw2 at 1e-3: D12 error {e34:.1e} < 1e-5")
        expect(summary(out("s34"))["scheme_order"] == 3, "ros34pw2 reports order 3")
        # 2c. J's single layer as an operator built once and kept while no edge vector has
        # changed by more than time.jacobian_refresh = 0.02 of its length (the default),
        # rebuilt every step (0), or the run's kernel at every Krylov iteration: each within
        # 1e-5 of RKC (measured 3.3e-6, 3.5e-6, 2.1e-6: J changes the W-method's error, not
        # its order); the default builds it in fewer steps than it takes (measured 13 of 27)
        # and keeps the preconditioner with it (18 factorizations against 31).
        for name, extra in (("op0", dict(time__jacobian_refresh=0)),
                            ("kern", dict(time__jacobian_fluid='"kernel"'))):
            r = run("--out", out(name), *sets(**stiff, time__scheme="ros34pw2", time__tolerance=1e-3, **extra))
            e = abs(D(out(name)) - D(out("sref")))
            expect(r.returncode == 0 and e < 1e-5, f"ros34pw2 with {extra}: D12 error {e:.1e} < 1e-5")
        s_def, s_op0, s_kern = summary(out("s34")), summary(out("op0")), summary(out("kern"))
        expect(s_def["jacobian_fluid"] == "operator" and s_kern["jacobian_fluid"] == "kernel"
               and s_kern["jacobian_operator_builds"] == 0, "summary.json says how J applied the fluid")
        expect(s_op0["jacobian_operator_builds"] == s_op0["steps"],
               f"refresh 0: one build per step ({s_op0['jacobian_operator_builds']} for {s_op0['steps']})")
        expect(0 < s_def["jacobian_operator_builds"] < 0.75 * s_def["steps"],
               f"refresh 0.02: {s_def['jacobian_operator_builds']} builds in {s_def['steps']} steps")
        expect(s_def["preconditioner_factorizations"] < s_kern["preconditioner_factorizations"],
               f"the preconditioner kept with the operator: {s_def['preconditioner_factorizations']} "
               f"factorizations against {s_kern['preconditioner_factorizations']}")
        r = run("--out", out("bad"), *sets(**stiff, time__scheme="rkc", time__jacobian_refresh=1))
        expect(r.returncode == 1 and "time.jacobian_refresh" in r.stderr and "linearly implicit" in r.stderr,
               "time.jacobian_refresh refused for rkc, naming the key")
        # 3. The preconditioner: the same solution (to the Krylov tolerance), fewer iterations.
        k = {}
        for pre in ("local", "none"):
            expect(run("--out", out(pre), *sets(**stiff, time__scheme="ros2", time__tolerance=1e-3,
                                                time__preconditioner=f'"{pre}"')).returncode == 0, f"ros2, preconditioner {pre}")
            sm = summary(out(pre))
            expect(sm["preconditioner"] == pre, f"summary.json says preconditioner {sm['preconditioner']}")
            k[pre] = sm["ros2_krylov_per_solve_mean"]
        expect(abs(D(out("local")) - D(out("none"))) < 1e-5,
               f"local and no preconditioner: D12 {D(out('local')):.7f} and {D(out('none')):.7f}")
        expect(k["local"] < k["none"] / 2, f"Krylov iterations per solve {k['local']:.1f} (local) < half of {k['none']:.1f} (none)")
        # 4. A shell: the tangent by finite differences of its load.
        sh = dict(base, capsule__wall="shell", capsule__thickness=0.02, time__t_end=0.3)
        expect(run("--out", out("shref"), *sets(**sh, time__scheme="rkc", time__tolerance=1e-6)).returncode == 0, "shell RKC")
        expect(run("--out", out("shr"), *sets(**sh, time__scheme="ros2", time__tolerance=1e-3)).returncode == 0, "shell ros2")
        sm = summary(out("shr"))
        expect(sm["jacobian_tangent"] == "finite differences" and sm["preconditioner"] == "local",
               "the shell's tangent: finite differences; preconditioned by the Hooke membrane's")
        e = abs(D(out("shr")) - D(out("shref")))
        expect(e < 1e-3, f"shell: ros2 D12 within {e:.1e} of RKC's (< 1e-3)")
    # 5. MPI: the distributed membrane's tangent gathered on every rank gives the serial
    # preconditioner, so 2 ranks take the serial steps and Krylov iterations (measured:
    # histories within 4e-12 relative, 149 iterations both).
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               OMP_NUM_THREADS="1")
    args = sets(capsule__mesh="icosphere:320", output__fields="false", time__t_end=0.5,
                time__scheme="ros2", time__tolerance=1e-3, flow__Ca_s=0.05)
    with tempfile.TemporaryDirectory() as d1, tempfile.TemporaryDirectory() as d2:
        expect(run("--out", d1, *args).returncode == 0, "ros2 serial run")
        cmd = ["mpirun", "-n", "2", "--oversubscribe", CAPSULE, "run", SCENE, "--no-progress",
               "--out", d2, *args]
        r2 = subprocess.run(cmd, capture_output=True, text=True, env=env)
        print("$", " ".join(cmd), "->", r2.returncode, r2.stdout, r2.stderr)
        expect(r2.returncode == 0, "ros2 on 2 ranks")
        h1, h2 = history(d1), history(d2)
        worst = max(abs(float(a[k]) - float(b[k])) / max(abs(float(a[k])), 1e-3)
                    for a, b in zip(h1, h2) for k in a)
        s1, s2 = summary(d1), summary(d2)
        expect(len(h1) == len(h2) and worst < 1e-9 and s2["preconditioner"] == "local"
               and s1["ros2_krylov_iterations"] == s2["ros2_krylov_iterations"],
               f"2 ranks: the serial {len(h1)} steps within {worst:.1e}, "
               f"{s2['ros2_krylov_iterations']:.0f} Krylov iterations, preconditioned")
    # 6. The key belongs to the linearly implicit schemes.
    r = run("--out", "/nonexistent/x", *sets(time__scheme="rkc", time__preconditioner='"none"'))
    expect(r.returncode == 1 and "time.preconditioner" in r.stderr and "ros2" in r.stderr,
           "time.preconditioner with rkc is refused naming the key")


LAW_EXAMPLES = os.path.join(ROOT, "demos", "laws")
try:
    import matplotlib  # noqa: F401  (capsule law draws law.png with the build's Python)
    RENDER_PYTHON_OK = True
except ImportError:
    RENDER_PYTHON_OK = False


def law_env(cache):
    """The environment of a run whose law files compile into @p cache (not the user's)."""
    return dict(os.environ, CAPSULE_LAW_CACHE=cache)


def capsule_cmd(args, env, what):
    r = subprocess.run([CAPSULE, *args], capture_output=True, text=True, env=env)
    print("$", " ".join(args), "->", r.returncode)
    print(r.stdout, r.stderr, sep="")
    expect(r.returncode >= 0, f"{what}: no crash (signal {-r.returncode})")
    return r


def check_law_files():
    """A law file compiled when the run starts (issue 40): a copy of forms/laws/hooke.py
    named by capsule.law (relative to the scene) gives a history byte-identical to the
    built-in law on P1 and P2; its second run does not compile again; three processes
    compiling the same file at once leave one complete cache entry; a resume after the
    file changed is refused naming law_file; capsule laws lists it."""
    import shutil
    import signal
    import time
    with tempfile.TemporaryDirectory() as td:
        cache = os.path.join(td, "cache")
        env = law_env(cache)
        os.makedirs(os.path.join(td, "laws"))
        shutil.copy(os.path.join(ROOT, "forms", "laws", "hooke.py"), os.path.join(td, "laws", "my_hooke.py"))
        scene = os.path.join(td, "scene.toml")
        with open(scene, "w") as f:
            f.write('[capsule]\nmesh = "icosphere:80"\nwall = "membrane"\nlaw = "laws/my_hooke.py"\n'
                    '[flow]\nCa_s = 0.1\n[time]\nt_end = 0.2\n[output]\nfields = false\n')
        for element in ("p1", "p2"):
            outs = {}
            for law in ("hooke", "laws/my_hooke.py"):
                out = os.path.join(td, f"{element}_{law.replace('/', '_')}")
                t0 = time.time()
                r = capsule_cmd(["run", scene, "--no-progress", "--out", out, "--set", f'capsule.law="{law}"',
                                 "--set", f'capsule.element="{element}"'], env, f"{element} {law}")
                expect(r.returncode == 0, f"{element}, law {law}: the run succeeds")
                if law != "hooke" and element == "p1":
                    expect("compiling the law file" in r.stderr, "the first run compiles the file")
                    print(f"info: first run with the law file, compile included: {time.time() - t0:.1f} s")
                if law != "hooke" and element == "p2":
                    expect("compiling" not in r.stderr, "the second run loads the compiled law at once")
                outs[law] = open(os.path.join(out, "history.csv"), "rb").read()
            expect(outs["hooke"] == outs["laws/my_hooke.py"],
                   f"{element}: history.csv byte-identical, built in and compiled at run time")
        entries = [e for e in os.listdir(cache)]
        expect(len(entries) == 1, f"one cache entry: {entries}")
        r = capsule_cmd(["laws"], env, "capsule laws")
        expect("my_hooke.py (compiled)" in r.stdout, "capsule laws lists the compiled law file")
        # Three compiles of a new file at once: all succeed, one entry, nothing half-written.
        shutil.copy(os.path.join(ROOT, "forms", "laws", "neo_hookean.py"), os.path.join(td, "laws", "nh.py"))
        procs = [subprocess.Popen([CAPSULE, "law", os.path.join(td, "laws", "nh.py")], env=env,
                                  stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
                 for _ in range(3)]
        outs = [p.communicate() for p in procs]
        expect(all(p.returncode == 0 for p in procs), "three concurrent compiles succeed")
        expect(all("K_s = 3" in o[0] for o in outs), "each reads the compiled law (K_s = 3)")
        entries = sorted(os.listdir(cache))
        expect(len(entries) == 2 and not any(e.startswith(".") for e in entries),
               f"one more complete entry, no build folder left: {entries}")
        # Two MPI ranks compile a new file at once (each in its own folder) and give the
        # serial history.
        shutil.copy(os.path.join(LAW_EXAMPLES, "mooney_rivlin.py"), os.path.join(td, "laws", "mr.py"))
        mpi_env = dict(env, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
        hist = {}
        for ranks in (2, 1):
            out = os.path.join(td, f"mr_{ranks}")
            cmd = ["mpirun", "-n", str(ranks), "--oversubscribe", CAPSULE, "run", scene, "--no-progress",
                   "--out", out, "--set", 'capsule.law="laws/mr.py"']
            r = subprocess.run(cmd, capture_output=True, text=True, env=mpi_env)
            print("$", " ".join(cmd), "->", r.returncode)
            print(r.stdout, r.stderr, sep="")
            expect(r.returncode == 0, f"{ranks} rank(s) with a law file: the run succeeds")
            hist[ranks] = history(out)
        worst = max(abs(float(a["D12"]) - float(b["D12"])) for a, b in zip(hist[1], hist[2]))
        expect(len(hist[1]) == len(hist[2]) and worst < 1e-12, f"2 ranks = serial: D12 within {worst:.1e}")
        entries = sorted(os.listdir(cache))
        expect(len(entries) == 3 and not any(e.startswith(".") for e in entries),
               f"the 2-rank compile left one complete entry: {entries}")
        # A resume after the law file changed is refused.
        run_dir = os.path.join(td, "held")
        hold = Hold(after_step=5)
        p = subprocess.Popen([CAPSULE, "run", scene, "--no-progress", "--out", run_dir,
                              "--set", "time.t_end=20", "--set", "output.checkpoint_interval=0.01"],
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=hold.env(env))
        hold.wait(p)
        p.send_signal(signal.SIGTERM)
        p.wait()
        expect(os.path.exists(os.path.join(run_dir, "checkpoint", "latest")), "a stopped run with a checkpoint")
        with open(os.path.join(td, "laws", "my_hooke.py"), "a") as f:
            f.write("# edited\n")
        r = capsule_cmd(["resume", run_dir, "--no-progress"], env, "resume after the edit")
        expect(r.returncode != 0 and "law_file" in r.stderr, "resume refused, naming law_file")
        # capsule laws --prune: the entry of the file before its edit goes, and an
        # abandoned compile of two hours ago; the current entries stay.
        stale = os.path.join(cache, ".build-abandoned")
        os.makedirs(stale)
        os.utime(stale, (time.time() - 7200, time.time() - 7200))
        before = sorted(e for e in os.listdir(cache) if not e.startswith("."))
        r = capsule_cmd(["laws", "--prune"], env, "capsule laws --prune")
        after = sorted(os.listdir(cache))
        expect(r.returncode == 0 and "2 entries removed" in r.stdout and len(after) == len(before) - 1
               and not os.path.exists(stale), f"--prune: {before} -> {after}")
        r = capsule_cmd(["law", os.path.join(td, "laws", "mr.py")], env, "a kept entry")
        expect(r.returncode == 0 and "compiling" not in r.stderr, "a current entry is kept (no recompile)")


def check_law_file_errors():
    """Malformed law files (issue 40) give the error with the file and line and run
    nothing: no output folder, exit code 1; also an unknown name and a missing file."""
    cases = {
        "syntax.py": ("from membrane_kinematics import *\nW = G_s * (tr(E)\n", "syntax.py:2"),
        "name.py": ("from membrane_kinematics import *\nW = G_s * tr(Q)\n", "name.py:2"),
        "tensor.py": ("from membrane_kinematics import *\nW = G_s * E\n"
                      "R_s, M, tensions = membrane_forms(W)\n", "must be a scalar"),
        "missing.py": ("from membrane_kinematics import *\nW = G_s * tr(E) ** 2\n"
                       "R_s, M, tensions = membrane_forms(W)\n", "missing 'forms'"),
        "nodefault.py": ("from membrane_kinematics import *\nk = Constant(cell)\nW = k * G_s * tr(E) ** 2\n"
                         "R_s, M, tensions = membrane_forms(W)\nforms = [R_s, M]\n"
                         "expressions = [(tensions, tension_points)]\n", "constant 'k' has no default"),
        "raises.py": ("from membrane_kinematics import *\nraise RuntimeError('deliberate')\n", "raises.py:2"),
        "empty.py": ("", "missing 'R_s'"),
    }
    with tempfile.TemporaryDirectory() as td:
        env = law_env(os.path.join(td, "cache"))
        for name, (text, word) in cases.items():
            path = os.path.join(td, name)
            with open(path, "w") as f:
                f.write(text)
            out = os.path.join(td, "out_" + name)
            r = capsule_cmd(["run", SCENE, "--no-progress", "--out", out, "--set", 'capsule.wall="membrane"',
                             "--set", f'capsule.law="{path}"'], env, name)
            expect(r.returncode == 1 and word in r.stderr and "Traceback" not in r.stderr,
                   f"{name}: refused (exit 1) with '{word}', no traceback")
            expect(not os.path.exists(out), f"{name}: nothing written")
        r = capsule_cmd(["run", SCENE, "--no-progress", "--out", os.path.join(td, "o"), "--set",
                         'capsule.wall="membrane"', "--set", 'capsule.law="no_such.py"'], env, "missing file")
        expect(r.returncode == 1 and "no_such.py" in r.stderr and "does not exist" in r.stderr,
               "a missing law file is refused by name")
        r = capsule_cmd(["law", "mooney"], env, "unknown law")
        expect(r.returncode == 1 and "unknown membrane law 'mooney'" in r.stderr, "unknown law name refused")
        for bad in (["law", "skalak", "--set", "C"], ["law", "skalak", "--set", "C=nan"],
                    ["law", "skalak", "--set", "D=1"], ["law", "skalak", "--set", "C=-3"],
                    ["law", "hooke", "--stretch", "1.5:3"], ["law", "hooke", "--stretch", "0.5"]):
            r = capsule_cmd(bad, env, " ".join(bad))
            expect(r.returncode == 1 and "error" in r.stderr, f"{' '.join(bad)}: refused with a message")


def check_law_command():
    """capsule law (issue 40) prints the moduli of the built-in laws (hooke and
    neo-Hookean K_s = 3 G_s, Skalak K_s = G_s (1 + 2C): Barthes-Biesel, Diaz & Dhenin 2002),
    and the three example law files of demos/laws/ match their closed-form inflation
    tensions (the formulas in each file's comment) and moduli; --out writes the CSVs and
    the picture."""
    with tempfile.TemporaryDirectory() as td:
        env = law_env(os.path.join(td, "cache"))
        for args, moduli in ((["hooke"], "G_s = 1   K_s = 3   E_s = 3   nu_s = 0.5"),
                             (["neo_hookean"], "G_s = 1   K_s = 3   E_s = 3   nu_s = 0.5"),
                             (["skalak", "--set", "C=10"], "G_s = 1   K_s = 21"),
                             (["skalak", "--set", "C=0.25"], "G_s = 1   K_s = 1.5")):
            r = capsule_cmd(["law", *args], env, " ".join(args))
            expect(r.returncode == 0 and moduli in r.stdout, f"capsule law {' '.join(args)}: {moduli}")
        r = capsule_cmd(["law", "neo_hookean"], env, "neo_hookean")
        expect("peaks at lambda = 1.383" in r.stdout, "neo-Hookean inflation limit point at 7^(1/6) = 1.383")
        expect("inflation T(lam) = G_s - G_s/lam**6" in r.stdout,
               "neo-Hookean closed form derived from W: G_s (1 - lam^-6)")
        r = capsule_cmd(["law", "skalak"], env, "skalak")
        expect("K_s = G_s*(2*C + 1)" in r.stdout, "Skalak's K_s = G_s (1 + 2C) derived from W")
        # A Mooney-Rivlin balloon has a pressure maximum only for C2/C1 < 0.214 (Needleman
        # 1977, Int. J. Solids Struct. 13; Psi = C2/(C1 + C2) < 0.1766 here).
        mr = os.path.join(LAW_EXAMPLES, "mooney_rivlin.py")
        r = capsule_cmd(["law", mr, "--set", "Psi=0.15", "--stretch", "0.5:4"], env, "MR Psi 0.15")
        expect(r.returncode == 0 and "pressure peaks" in r.stdout, "Mooney-Rivlin C2/C1 = 0.176: a limit point")
        r = capsule_cmd(["law", mr, "--set", "Psi=0.2", "--stretch", "0.5:4"], env, "MR Psi 0.2")
        expect(r.returncode == 0 and "no limit point" in r.stdout, "Mooney-Rivlin C2/C1 = 0.25: none")
        closed = {
            "mooney_rivlin.py": (["--set", "Psi=0.3"], 3.0,
                                 lambda l: 0.7 * (1 - l ** -6) + 0.3 * (l ** 2 - l ** -4)),
            "yeoh.py": (["--set", "c2=-0.1", "--set", "c3=0.02"], 3.0,
                        lambda l: (1 + 2 * -0.1 * (2 * l * l + l ** -4 - 3) + 3 * 0.02 * (2 * l * l + l ** -4 - 3) ** 2)
                        * (1 - l ** -6)),
            "evans_skalak.py": (["--set", "C=1000"], 1000.0, lambda l: 1000 * (l * l - 1)),
        }
        for name, (sets_, K, T) in closed.items():
            out = os.path.join(td, name)
            r = capsule_cmd(["law", os.path.join(LAW_EXAMPLES, name), *sets_, "--out", out], env, name)
            expect(r.returncode == 0, f"{name}: capsule law succeeds")
            j = json.load(open(os.path.join(out, "law.json")))
            expect(abs(j["G_s"] - 1) < 1e-6 and abs(j["K_s"] - K) < 1e-6 * K,
                   f"{name}: G_s = {j['G_s']:.8g}, K_s = {j['K_s']:.8g} (expected 1, {K:g})")
            rows = [x for x in csv.DictReader(open(os.path.join(out, "curves.csv")))
                    if x["law"] == j["law"] and x["test"] == "equibiaxial"]
            err = max(abs(float(x["T1"]) - T(float(x["stretch"]))) / (1 + abs(T(float(x["stretch"]))))
                      for x in rows)
            expect(len(rows) > 10 and err < 1e-9, f"{name}: inflation tension = closed form to {err:.1e}")
            expect(j["stress_free"] and j["frame_error"] < 1e-10 and j["isotropy_error"] < 1e-10,
                   f"{name}: stress-free, frame-indifferent, isotropic")
            # Two independent evaluations of the file: SymPy over its UFL tree and the
            # FFCx-compiled kernel.
            agree = j.get("closed_form_agreement")
            expect(agree is not None and agree < 1e-12,
                   f"{name}: the closed form derived from W matches the compiled law ({agree})")
            refs = {x["law"] for x in csv.DictReader(open(os.path.join(out, "curves.csv")))}
            expect(len(refs) == 4, f"{name}: curves beside the three built-in laws: {sorted(refs)}")
            if RENDER_PYTHON_OK:
                expect(os.path.exists(os.path.join(out, "law.png")), f"{name}: law.png written")

def check_small_deformation_moduli():
    """Small-deformation D12 of laws whose K_s != 3 G_s (issue 40), with the moduli that
    `capsule law` prints: Barthes-Biesel & Rallison (1981)'s D12 = (5/4)(2 + nu_s)/(1 + nu_s)
    Ca_s = 5 (3 K_s + G_s)/(8 K_s) Ca_s (25/12 at K_s = 3 G_s, Dupont et al. 2015 Eq. 29;
    15/8 for an area-incompressible wall). Ca_s = 0.01, icosphere:1280, RKC, to t = 0.4:
    hooke (K_s = 3 G_s), skalak C = 10 (K_s = 21 G_s) and the Evans-Skalak law file at
    C = 100. Each within 3 % of the formula; the ratio to hooke's D12 on the same mesh
    (the discretization error cancels: measured -1.2 to -1.6 % for all three) within 1 %."""
    cases = (("hooke", {}), ("skalak", {"C": 10.0}),
             (os.path.join(LAW_EXAMPLES, "evans_skalak.py"), {"C": 100.0}))
    with tempfile.TemporaryDirectory() as td:
        env = law_env(os.path.join(td, "cache"))
        D, theory = {}, {}
        for law, params in cases:
            out = os.path.join(td, os.path.basename(law))
            r = capsule_cmd(["law", law, *[x for k, v in params.items() for x in ("--set", f"{k}={v}")],
                             "--out", out + "_law"], env, f"capsule law {law}")
            expect(r.returncode == 0, f"{law}: capsule law succeeds")
            m = json.load(open(os.path.join(out + "_law", "law.json")))
            G, K = m["G_s"], m["K_s"]
            theory[law] = 5 * (3 * K + G) / (8 * K) * 0.01 / G
            args = ["run", SCENE, "--no-progress", "--out", out, "--set", 'capsule.wall="membrane"',
                    "--set", f'capsule.law="{law}"', "--set", "flow.Ca_s=0.01", "--set", "time.t_end=0.4",
                    "--set", 'time.scheme="rkc"', "--set", "output.fields=false"]
            for k, v in params.items():
                args += ["--set", f"capsule.law_parameters.{k}={v}"]
            r = capsule_cmd(args, env, f"run {law}")
            expect(r.returncode == 0, f"{law}: the run succeeds")
            D[law] = summary(out)["D12"]
            err = D[law] / theory[law] - 1
            expect(abs(err) < 0.03, f"{os.path.basename(law)} (K_s/G_s = {K / G:.4g}): D12 = {D[law]:.5f} "
                                    f"vs 5(3K_s + G_s)/(8K_s) Ca_s = {theory[law]:.5f}: {100 * err:+.2f} %")
        for law, _ in cases[1:]:
            ratio, expected = D[law] / D["hooke"], theory[law] / theory["hooke"]
            expect(abs(ratio / expected - 1) < 0.01,
                   f"{os.path.basename(law)}: D12 / D12_hooke = {ratio:.4f} vs {expected:.4f}")


def check_law_stability_warning():
    """The run-time warning of issue 40: a law that loses strong ellipticity at moderate
    stretch (the generalized Hooke energy damped by exp(-2 tr E); `capsule law` finds it
    non-elliptic from (0.875, 0.875) and along uniaxial stretch past about 1.3) run at
    Ca_s = 1 to t = 2 on icosphere:80 warns and records law_not_elliptic_first_t; the
    Hooke law in the same run (elliptic wherever it is stretched there) does not."""
    soft = ('"""A softening law (test)."""\nfrom membrane_kinematics import *\n'
            "W = G_s * (inner(E, E) + tr(E) ** 2) * exp(-2 * tr(E))\n"
            "R_s, M, tensions = membrane_forms(W)\nforms = [R_s, M]\n"
            "expressions = [(tensions, tension_points)]\n")
    with tempfile.TemporaryDirectory() as td:
        env = law_env(os.path.join(td, "cache"))
        path = os.path.join(td, "soft.py")
        with open(path, "w") as f:
            f.write(soft)
        for law, warned in ((path, True), ("hooke", False)):
            out = os.path.join(td, "out_" + os.path.basename(law))
            r = capsule_cmd(["run", SCENE, "--no-progress", "--out", out, "--set", 'capsule.wall="membrane"',
                             "--set", f'capsule.law="{law}"', "--set", 'capsule.mesh="icosphere:80"',
                             "--set", "flow.Ca_s=1", "--set", "time.t_end=2", "--set", "output.fields=false"],
                            env, law)
            expect(r.returncode == 0, f"{law}: the run succeeds")
            s = summary(out)
            has = "law_not_elliptic_first_t" in s and any("not strongly elliptic" in w for w in s["warnings"])
            expect(has == warned, f"{os.path.basename(law)}: {'warns' if warned else 'no warning'} "
                                  f"(first t {s.get('law_not_elliptic_first_t')}, area fraction "
                                  f"{s.get('law_not_elliptic_area_fraction')})")


def check_law_fuzz():
    """Mutated law files (issue 40; 12 mutants of random deletions, duplications and swaps
    of characters of demos/laws/yeoh.py, seed 40): each run either succeeds or is
    refused with 'capsule: error:', never a crash or a traceback."""
    import random
    rng = random.Random(40)
    base = open(os.path.join(LAW_EXAMPLES, "yeoh.py")).read()
    with tempfile.TemporaryDirectory() as td:
        env = law_env(os.path.join(td, "cache"))
        outcomes = {"ok": 0, "refused": 0}
        for i in range(12):
            text = list(base)
            for _ in range(rng.randint(1, 4)):
                k = rng.randrange(len(text))
                op = rng.randrange(4)
                if op == 0:
                    del text[k:k + rng.randint(1, 12)]
                elif op == 1:
                    text.insert(k, rng.choice("()*+-/[]{}:=,.'\"\\\n x0G_sW"))
                elif op == 2:
                    j = rng.randrange(len(text))
                    text[k], text[j] = text[j], text[k]
                else:
                    text[k:k] = text[k:k + rng.randint(1, 30)]
            path = os.path.join(td, f"mutant_{i}.py")
            with open(path, "w") as f:
                f.write("".join(text))
            r = subprocess.run([CAPSULE, "law", path, "--stretch", "0.8:1.5"], capture_output=True,
                               text=True, env=env)
            ok = r.returncode == 0
            refused = r.returncode == 1 and "capsule: error:" in r.stderr and "Traceback" not in r.stderr
            if not (ok or refused):
                print(r.stdout[-2000:], r.stderr[-4000:])
            expect(ok or refused, f"mutant {i}: {'ran' if ok else 'refused'} (exit {r.returncode})")
            outcomes["ok" if ok else "refused"] += 1
        print("info:", outcomes)
        expect(outcomes["refused"] > 0, "some mutants are refused")


def expect_two_ranks_match_serial(td, args, what):
    """`mpirun -n 2 capsule run` with @p args gives the serial history to 1e-10 relative
    in every column and row (outputs under @p td)."""
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    one, two = os.path.join(td, "mpi_one"), os.path.join(td, "mpi_two")
    run("--out", one, *args)
    r = subprocess.run(["mpirun", "-n", "2", "--oversubscribe", CAPSULE, "run", SCENE,
                        "--no-progress", "--out", two, *args], capture_output=True, text=True, env=env)
    h1, h2 = history(one), (history(two) if r.returncode == 0 else [])
    worst = max((abs(float(a[k]) - float(b[k])) / (max(abs(float(a[k])), 1e-3) if k != "t" else 1.0)
                 for a, b in zip(h1, h2) for k in a), default=float("inf"))
    expect(r.returncode == 0 and len(h1) == len(h2) and worst < 1e-10,
           f"{what}: exit {r.returncode}, {len(h2)} rows, max relative difference {worst:.1e}")


def check_plane_wall():
    """A capsule over a no-slip plane wall (issue 38, boundary.type = "plane", Blake's image):
    - bad input refused (exit 1) naming the key: a boundary without capsule.position, a
      capsule started across the wall, planar extension (not zero on the wall), a viscosity
      contrast and P2 elements (not built yet), an unknown type, a [goal] (the planner's
      pilots are unbounded);
    - ROS34PW2, whose J holds the wall's image, agrees with RKC at 1e-6 to 1e-5; a gap
      below the mesh size is warned about; 2 MPI ranks give the serial history to 1e-10;
    - capsule.position alone is a translation: the same D12 history in unbounded shear;
    - in wall shear the capsule migrates away from the wall (cy grows: the deformed
      capsule's stresslet, whose image lifts it; a rigid sphere would not move off), and far
      from it (h = 4, t in [2.5, 3]) at the rate the wall's image of its own load dipole
      predicts (summary.json lift_point_dipole, the far-field theory of Smart & Leighton
      1991) within 15 % (the near field's share at h = 4 is ~7 %, docs/plane_wall.md);
      history.csv has the centroid and the gap;
    - a run killed between checkpoints and resumed gives the same files byte for byte."""
    import signal
    base = sets(capsule__mesh='"icosphere:320"', flow__Ca_s=0.1, time__scheme='"rkc"',
                time__t_end=1.5, output__fields="false")
    plane = sets(boundary__type='"plane"')
    with tempfile.TemporaryDirectory() as td:
        for what, extra, needle in (
                ("no position", [], "capsule.position[1]"),
                ("across the wall", sets(capsule__position="[0, 0.5, 0]"), "starts across the wall"),
                ("planar extension", sets(capsule__position="[0, 2, 0]", flow__type='"planar_extension"'),
                 "planar extension"),
                ("viscosity contrast", sets(capsule__position="[0, 2, 0]", flow__viscosity_ratio=0.5),
                 "flow.viscosity_ratio"),
                ("P2", sets(capsule__position="[0, 2, 0]", capsule__element='"p2"'), "capsule.element"),
                ("unknown type", sets(capsule__position="[0, 2, 0]", boundary__type='"sphere"'), "not one of"),
                ("a [goal]", sets(capsule__position="[0, 2, 0]", goal__tolerance=0.01), "capsule plan's model")):
            out = os.path.join(td, "bad")
            r = run("--out", out, *base, *plane, *extra)
            expect(r.returncode == 1 and needle in r.stderr and not os.path.exists(out),
                   f"refused: {what} (exit {r.returncode}: {r.stderr.strip().splitlines()[-1] if r.stderr.strip() else ''})")
        # A translation in unbounded shear (z does not enter u = rate y e_x).
        a, b = os.path.join(td, "origin"), os.path.join(td, "moved")
        run("--out", a, *base)
        run("--out", b, *base, *sets(capsule__position="[0, 0, 5]"))
        ha, hb = history(a), history(b)
        dmax = max(abs(float(x["D12"]) - float(y["D12"])) for x, y in zip(ha, hb))
        expect(len(ha) == len(hb) and dmax < 1e-9 and abs(float(hb[-1]["cz"]) - 5) < 1e-6,
               f"capsule.position = [0, 0, 5]: the same {len(ha)} rows, D12 within {dmax:.1e}, cz = {float(hb[-1]['cz']):.6f}")
        # Migration away from the wall, and against the far-field theory at h = 4.
        for h in (2, 4):
            out = os.path.join(td, f"h{h}")
            r = run("--out", out, *base, *plane, *sets(capsule__position=f"[0, {h}, 0]", time__t_end=3.0))
            hist, s = history(out), summary(out)
            last = [x for x in hist if float(x["t"]) >= 2.5]  # the shape near steady
            t = [float(x["t"]) for x in last]
            cy = [float(x["cy"]) for x in last]
            mt, my = sum(t) / len(t), sum(cy) / len(cy)
            v = sum((p - mt) * (q - my) for p, q in zip(t, cy)) / sum((p - mt) ** 2 for p in t)
            expect(r.returncode == 0 and v > 0 and set(hist[0]) >= {"cx", "cy", "cz", "gap"},
                   f"h = {h}: migrates away from the wall at {v:.3e} rate a (history columns {list(hist[0])[-4:]})")
            if h == 4:
                expect(abs(v / s["lift_point_dipole"] - 1) < 0.15,
                       f"h = 4: migration {v:.3e} against the load dipole's image {s['lift_point_dipole']:.3e} "
                       f"({100 * (v / s['lift_point_dipole'] - 1):+.1f} %, within 15 %)")
        # ROS34PW2 (J with the wall's image) against RKC at 1e-6, at Ca_s 0.02 and h = 1.5.
        stiff = [*base, *plane, *sets(capsule__position="[0, 1.5, 0]", flow__Ca_s=0.02, time__t_end=1.0)]
        ends = {}
        for scheme, tol in (("rkc", 1e-6), ("ros34pw2", 1e-4)):
            out = os.path.join(td, scheme)
            r = run("--out", out, *stiff, *sets(time__scheme=f'"{scheme}"', time__tolerance=tol))
            ends[scheme] = history(out)[-1]
            expect(r.returncode == 0, f"{scheme} over the wall: exit {r.returncode}")
        dd = max(abs(float(ends["rkc"][k]) - float(ends["ros34pw2"][k])) for k in ("D12", "cy", "cx"))
        expect(dd < 1e-5, f"ROS34PW2 at 1e-4 against RKC at 1e-6 over the wall: D12, cx, cy within {dd:.1e} (1e-5)")
        # Two MPI ranks (the image at each rank's targets): the serial history to 1e-10.
        expect_two_ranks_match_serial(td, [*base, *plane, *sets(capsule__position="[0, 2, 0]", time__t_end=1.0)],
                                      "2 MPI ranks over the wall")
        # A capsule closer to the wall than the mesh size is warned about.
        out = os.path.join(td, "close")
        r = run("--out", out, *base, *plane, *sets(capsule__position="[0, 1.2, 0]", time__t_end=0.3))
        s = summary(out)
        expect(r.returncode == 0 and "came within" in r.stdout and abs(s["boundary_min_gap"] - 0.2) < 0.05,
               f"a gap of {s.get('boundary_min_gap', float('nan')):.3f} ell below dx = 0.298: warned")
        # Resume byte for byte.
        args = [*base, *plane, *sets(capsule__position="[0, 2, 0]", time__t_end=1.0,
                                     output__fields="true", output__fields_interval=0.1)]
        ref, cut = os.path.join(td, "ref"), os.path.join(td, "cut")
        run("--out", ref, *args)
        ck = sets(output__checkpoint_interval=0.2)
        n = len(history(ref))
        hold = Hold(after_step=n // 2)
        p = subprocess.Popen([CAPSULE, "run", SCENE, "--no-progress", "--out", cut, *args, *ck],
                             stdout=subprocess.DEVNULL, env=hold.env())
        hold.wait(p, "plane wall run")
        p.send_signal(signal.SIGKILL)
        p.wait()
        r = run("--out", cut, *args, *ck, "--resume")
        expect(r.returncode == 0 and "resumed from the checkpoint" in r.stdout, "plane wall: resumed")
        same_outputs(cut, ref, "plane wall resume")


def check_capsule_pair():
    """Two capsules (issue 38, capsule.pair = the vector between their centres):
    - bad input refused (exit 1) naming the key: capsules that overlap at the start, a zero
      offset, P2, a shell, a viscosity contrast, a steady stop or tolerance;
    - two capsules side by side along the vorticity are each other's mirror image: the same
      D12 history to 1e-9 and centroids -/+ each other; they push each other apart, at
      r = 6 at the rate the other's load dipole predicts in unbounded fluid
      (summary.json interaction_point_dipole, the far-field theory) within 20 % on
      icosphere:320 (0.87 there; docs/two_surfaces.md);
    - crossing in shear with a 0.3 a offset, contact.range = 0.3 (strength 10) keeps the
      smallest gap 1.5x larger than without (0.20 a against 0.11 a); the contact keys
      alone are refused;
    - two MPI ranks give the serial history to 1e-10; a gap between them below the mesh
      size is warned about (pair_min_gap);
    - a pair over the plane wall runs (history has both capsules and the gap);
    - in contact from t = 0, ROS34PW2 (the repulsion's tangent in J) agrees with RKC;
    - a run in contact killed between checkpoints and resumed gives the same files byte
      for byte (contact_pairs_max too)."""
    import signal
    base = sets(capsule__mesh='"icosphere:320"', flow__Ca_s=0.1, time__scheme='"rkc"',
                time__t_end=1.0, output__fields="false")
    with tempfile.TemporaryDirectory() as td:
        for what, extra, needle in (
                ("overlapping", sets(capsule__pair="[1.5, 0, 0]"), "overlap at the start"),
                ("zero offset", sets(capsule__pair="[0, 0, 0]"), "on each other"),
                ("P2", sets(capsule__pair="[0, 0, 4]", capsule__element='"p2"'), "P1 elements"),
                ("shell", sets(capsule__pair="[0, 0, 4]", capsule__wall='"shell"', capsule__thickness=0.05), "membrane walls"),
                ("viscosity contrast", sets(capsule__pair="[0, 0, 4]", flow__viscosity_ratio=0.5), "flow.viscosity_ratio"),
                ("steady", sets(capsule__pair="[0, 0, 4]", time__t_end='"steady"'), "fixed time.t_end"),
                ("a steady tolerance", sets(capsule__pair="[0, 0, 4]", stop__steady_tolerance=1e-3), "fixed time.t_end")):
            out = os.path.join(td, "bad")
            r = run("--out", out, *base, *extra)
            expect(r.returncode == 1 and needle in r.stderr and not os.path.exists(out),
                   f"refused: {what} (exit {r.returncode}: {r.stderr.strip().splitlines()[-1] if r.stderr.strip() else ''})")
        out = os.path.join(td, "side")
        r = run("--out", out, *base, *sets(capsule__pair="[0, 0, 6]", time__t_end=3.0))
        hist, s = history(out), summary(out)
        dd = max(abs(float(h["D12"]) - float(h["D12_2"])) for h in hist)
        dc = max(abs(float(h[a]) + float(h[a + "_2"])) for h in hist for a in ("cx", "cy", "cz"))
        expect(r.returncode == 0 and dd < 1e-9 and dc < 1e-9,
               f"side by side: mirror images (D12 within {dd:.1e}, centroids -/+ within {dc:.1e})")
        last = [h for h in hist if float(h["t"]) >= 2.0]
        t = [float(h["t"]) for h in last]
        z = [float(h["cz_2"]) for h in last]
        mt, mz = sum(t) / len(t), sum(z) / len(z)
        v = sum((a - mt) * (b - mz) for a, b in zip(t, z)) / sum((a - mt) ** 2 for a in t)
        pred = s["interaction_point_dipole"][1][2]
        expect(v > 0 and abs(v / pred - 1) < 0.2,
               f"r = 6: the capsules part at {v:.3e} rate a, the other's load dipole predicts {pred:.3e} "
               f"({100 * (v / pred - 1):+.1f} %, within 20 %)")
        # Crossing in shear with a small offset: the repulsion keeps them further apart.
        for what, extra, needle in (("contact.range alone", sets(contact__range=0.3), "there is neither"),
                                    ("contact.strength alone", sets(capsule__pair="[0, 0, 4]", contact__strength=2),
                                     "needs contact.range")):
            out = os.path.join(td, "bad")
            r = run("--out", out, *base, *extra)
            expect(r.returncode == 1 and needle in r.stderr and not os.path.exists(out),
                   f"refused: {what} (exit {r.returncode})")
        gaps = {}
        for name, extra in (("none", []), ("contact", sets(contact__range=0.3, contact__strength=10))):
            out = os.path.join(td, f"cross_{name}")
            r = run("--out", out, *base, *sets(capsule__pair="[-4, 0.3, 0]", time__t_end=14.0), *extra)
            gaps[name] = min(float(h["pair_gap"]) for h in history(out))
            s = summary(out)
            expect(r.returncode == 0 and s["status"] == "ok", f"crossing in shear ({name}): exit {r.returncode}, "
                   f"smallest gap {gaps[name]:.3f} ell, contact pairs at most {s.get('contact_pairs_max', 0)}")
        expect(gaps["contact"] > 1.5 * gaps["none"],
               f"contact.range = 0.3, strength 10: the smallest gap {gaps['contact']:.3f} against {gaps['none']:.3f} without")
        # ROS34PW2 (J with the repulsion's tangent) against RKC at 1e-6, in contact from t = 0.
        ends = {}
        for scheme, tol in (("rkc", 1e-6), ("ros34pw2", 1e-4)):
            out = os.path.join(td, f"contact_{scheme}")
            r = run("--out", out, *base, *sets(capsule__pair="[0, 0, 2.2]", contact__range=0.3,
                                               contact__strength=10, time__scheme=f'"{scheme}"',
                                               time__tolerance=tol))
            ends[scheme] = history(out)[-1] if r.returncode == 0 else {}
        dd = max((abs(float(ends["rkc"][k]) - float(ends["ros34pw2"][k])) for k in ("D12", "cz", "cz_2", "pair_gap")),
                 default=float("inf")) if ends["rkc"] and ends["ros34pw2"] else float("inf")
        expect(dd < 1e-5, f"in contact: ROS34PW2 at 1e-4 against RKC at 1e-6, D12, cz, cz_2, pair_gap within {dd:.1e} (1e-5)")
        # Two MPI ranks: the serial history to 1e-10.
        expect_two_ranks_match_serial(td, [*base, *sets(capsule__pair="[-3, 0.5, 0]")], "a pair on 2 MPI ranks")
        out = os.path.join(td, "close")
        r = run("--out", out, *base, *sets(capsule__pair="[0, 0, 2.2]", time__t_end=0.3))
        s = summary(out)
        expect(r.returncode == 0 and "came within" in r.stdout and abs(s["pair_min_gap"] - 0.2) < 0.05
               and "pair_gap" in history(out)[0],
               f"a pair gap of {s.get('pair_min_gap', float('nan')):.3f} ell below dx = 0.298: warned")
        out = os.path.join(td, "wall")
        r = run("--out", out, *base, *sets(capsule__pair="[0, 0, 3]", capsule__position="[0, 2, 0]",
                                           boundary__type='"plane"'))
        hist = history(out)
        expect(r.returncode == 0 and {"gap", "cy_2", "D12_2"} <= set(hist[0]) and float(hist[-1]["cy_2"]) > 2,
               f"a pair over the plane wall: both capsules in history.csv, both rise (cy_2 = {float(hist[-1]['cy_2']):.5f})")
        # Resume byte for byte.
        args = [*base, *sets(capsule__pair="[0, 0, 2.2]", contact__range=0.3, contact__strength=10,
                             output__fields="true", output__fields_interval=0.1)]
        ref, cut = os.path.join(td, "ref"), os.path.join(td, "cut")
        run("--out", ref, *args)
        ck = sets(output__checkpoint_interval=0.2)
        hold = Hold(after_step=len(history(ref)) // 2)
        p = subprocess.Popen([CAPSULE, "run", SCENE, "--no-progress", "--out", cut, *args, *ck],
                             stdout=subprocess.DEVNULL, env=hold.env())
        hold.wait(p, "pair run")
        p.send_signal(signal.SIGKILL)
        p.wait()
        r = run("--out", cut, *args, *ck, "--resume")
        expect(r.returncode == 0 and "resumed from the checkpoint" in r.stdout, "pair: resumed")
        same_outputs(cut, ref, "pair resume")


if __name__ == "__main__":
    CAPSULE = os.path.abspath(sys.argv[1])
    globals()["check_" + sys.argv[2]]()
