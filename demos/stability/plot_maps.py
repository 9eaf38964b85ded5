#!/usr/bin/python3
"""Draw the stability maps recorded by eq19_limit.py --map and fit Eq. 19 per method.

Each probe run is a point (Ca_s, gamma_dot dt ell / dx): o finished, x stopped as
unstable, colour by mesh. Per (wall, scheme) the fitted constant is the largest C with
C Ca_s / (1 + Ca_s) below every measured limit (the driver's form of Eq. 19); the line
of the driver's constant (0.36) and its default (half of it) are drawn.

usage: demos/stability/plot_maps.py [docs/stability_map.csv]
writes docs/figures/stability_maps.png and docs/stability_fit.csv
"""
import collections
import csv
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def main():
    path = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "docs", "stability_map.csv")
    rows = list(csv.DictReader(open(path)))
    for r in rows:
        for k in ("dx_over_ell", "Ca_s", "dt"):
            r[k] = float(r[k])
        r["stable"] = int(r["stable"])
        r["method"] = (f"{r['wall']}" + (f" alpha={r['thickness']}" if r["wall"] == "shell" else "")
                       + f", {r['scheme']}")
    methods = sorted({r["method"] for r in rows})
    meshes = sorted({r["mesh"] for r in rows}, key=lambda m: -float(
        next(x["dx_over_ell"] for x in rows if x["mesh"] == m)))
    colors = dict(zip(meshes, ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple"]))
    fits = []
    fig, axes = plt.subplots(1, len(methods), figsize=(5 * len(methods), 4.4), squeeze=False)
    for ax, meth in zip(axes[0], methods):
        mr = [r for r in rows if r["method"] == meth]
        groups = collections.defaultdict(list)
        for r in mr:
            groups[(r["mesh"], r["Ca_s"])].append(r)
            y = r["dt"] / r["dx_over_ell"]
            ax.semilogx(r["Ca_s"], y, "o" if r["stable"] else "x", color=colors[r["mesh"]],
                        mfc="none", ms=6)
        cmin = None
        for (mesh, ca), g in groups.items():
            ok = [r["dt"] for r in g if r["stable"]]
            bad = [r["dt"] for r in g if not r["stable"]]
            if not ok or not bad:
                continue
            dtc = max(d for d in ok if d < min(bad)) if any(d < min(bad) for d in ok) else None
            if dtc is None:
                continue
            c = dtc * (1 + ca) / (g[0]["dx_over_ell"] * ca)
            fits.append(dict(method=meth, mesh=mesh, Ca_s=ca, dx_over_ell=g[0]["dx_over_ell"],
                             dt_stable=dtc, dt_unstable=min(bad), C_fit_form=round(c, 4)))
            cmin = c if cmin is None else min(cmin, c)
        cas = sorted({r["Ca_s"] for r in mr})
        if len(cas) == 1:
            cas = [cas[0] / 2, cas[0] * 2]
        xs = [cas[0] * (cas[-1] / cas[0]) ** (k / 50) for k in range(51)]
        ax.plot(xs, [0.36 * x / (1 + x) for x in xs], "k-", lw=1, label="0.36 Ca/(1+Ca) (driver)")
        ax.plot(xs, [0.18 * x / (1 + x) for x in xs], "k:", lw=1, label="default dt (x 0.5)")
        if cmin:
            ax.plot(xs, [cmin * x / (1 + x) for x in xs], "g--", lw=1,
                    label=f"fit here: C = {cmin:.3f}")
        for m in meshes:
            ax.plot([], [], "s", color=colors[m], label=m)
        ax.plot([], [], "ko", mfc="none", label="stable")
        ax.plot([], [], "kx", label="stopped: unstable")
        ax.set_yscale("log")
        ax.set_title(meth, fontsize=10)
        ax.set_xlabel("Ca_s")
        ax.set_ylabel("gamma_dot dt ell / dx")
        ax.legend(fontsize=6.5)
    fig.tight_layout()
    png = os.path.join(ROOT, "docs", "figures", "stability_maps.png")
    fig.savefig(png, dpi=120)
    out = os.path.join(ROOT, "docs", "stability_fit.csv")
    with open(out, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(fits[0]))
        w.writeheader()
        w.writerows(fits)
    for meth in methods:
        cs = [x["C_fit_form"] for x in fits if x["method"] == meth]
        if cs:
            print(f"{meth}: C (in dt = C dx Ca_s/(ell (1+Ca_s))) = {min(cs):.3f} .. {max(cs):.3f}")
    print(f"wrote {png} and {out}")


if __name__ == "__main__":
    main()
