#!/usr/bin/python3
"""Steady D12 against Ca_s for the three membrane laws (Hooke, neo-Hookean, Skalak).

Runs demos/shear_membrane/scene.toml for Ca_s in {0.05, 0.2, 0.6, 1.2} and every law,
to gamma_dot t = 4 (the paper's steady-state time), and writes
  docs/figures/membrane_D12_vs_Ca.png   D12 at t_end against Ca_s, with (25/12) Ca_s
  docs/membrane_sweep.csv               one row per run (mesh, dt, D12, theta/pi, ...)
The CSV also gives |D12(t_end) - D12(t_end - 0.5)| to show how steady each run is.

usage: demos/shear_membrane/sweep.py [--mesh icosphere:1280] [--ca 0.05,0.2,0.6,1.2]
       [--laws hooke,neo_hookean,skalak] [--t-end 4] [--out-dir out/sweep]
"""
import argparse
import csv
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "demos"))
import capsule_runs as cr  # noqa: E402

CAPSULE = cr.CAPSULE
SCENE = os.path.join(ROOT, "demos", "shear_membrane", "scene.toml")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--capsule", default=CAPSULE, help="capsule binary")
    ap.add_argument("--mesh", default="icosphere:1280")
    ap.add_argument("--ca", default="0.05,0.2,0.6,1.2")
    ap.add_argument("--laws", default="hooke,neo_hookean,skalak")
    ap.add_argument("--t-end", type=float, default=4.0)
    ap.add_argument("--out-dir", default=os.path.join(ROOT, "out", "sweep"))
    ap.add_argument("--csv", default=os.path.join(ROOT, "docs", "membrane_sweep.csv"))
    ap.add_argument("--png", default=os.path.join(ROOT, "docs", "figures", "membrane_D12_vs_Ca.png"))
    a = ap.parse_args()
    rows = []
    for law in a.laws.split(","):
        for ca in map(float, a.ca.split(",")):
            out = os.path.join(a.out_dir, f"{law}_Ca{ca:g}")
            try:
                # exit 3 (stopped as unstable) is a result here: the plot marks it
                s = cr.run_scene(SCENE, out, {"capsule.mesh": a.mesh, "capsule.law": law,
                                              "flow.Ca_s": ca, "time.t_end": a.t_end,
                                              "output.fields": False},
                                 a.capsule, ok_codes=(0, 3), reuse=False)
            except cr.RunFailed as e:
                sys.exit(f"sweep: {e}")
            h = cr.read_history(out)
            t_last = float(h[-1]["t"])
            earlier = min(h, key=lambda x: abs(float(x["t"]) - (t_last - 0.5)))
            drift = abs(float(h[-1]["D12"]) - float(earlier["D12"]))
            row = dict(law=law, Ca_s=ca, mesh=s["mesh"], dt=s["dt"], t=s["t"],
                       status=s["status"], D12=s["D12"], theta_over_pi=s["theta_over_pi"],
                       D12_change_last_half_time=drift,
                       volume_rel_change=s["volume_rel_change"],
                       seconds_per_step=s["seconds_per_step"])
            rows.append(row)
            print(f"{law:12s} Ca_s={ca:<5g} {s['status']:8s} t={s['t']:.3g} D12={s['D12']:.4f} "
                  f"theta/pi={s['theta_over_pi']:.4f} (D12 drift over last 0.5: {drift:.1e})",
                  flush=True)
    os.makedirs(os.path.dirname(a.csv), exist_ok=True)
    with open(a.csv, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    fig, ax = plt.subplots(figsize=(5.5, 4.2))
    markers = {"hooke": "o", "neo_hookean": "s", "skalak": "^"}
    for law in a.laws.split(","):
        rr = [r for r in rows if r["law"] == law and r["status"] == "ok"]
        ax.plot([r["Ca_s"] for r in rr], [r["D12"] for r in rr], marker=markers.get(law, "x"),
                label=law)
        bad = [r for r in rows if r["law"] == law and r["status"] != "ok"]
        if bad:
            ax.plot([r["Ca_s"] for r in bad], [r["D12"] for r in bad], "rx",
                    label=f"{law}: stopped (unstable)")
    cas = [0, 0.15]
    ax.plot(cas, [25 / 12 * c for c in cas], "k--", lw=1, label=r"$\frac{25}{12}Ca_s$ (Eq. 29)")
    ax.set_xlabel(r"$Ca_s$")
    ax.set_ylabel(r"$D_{12}$ at $\dot\gamma t$ = %g" % a.t_end)
    ax.set_title(f"membrane capsule, {a.mesh}, dt from Eq. 19", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    os.makedirs(os.path.dirname(a.png), exist_ok=True)
    fig.savefig(a.png, dpi=120)
    print(f"sweep: wrote {a.csv} and {a.png}")


if __name__ == "__main__":
    main()
