#!/usr/bin/python3
"""Plot D12(t) and the final shear-plane profile of one run: OUT/shear_membrane.png.

usage: plot.py OUT [OUT2 ...]   (several runs are overlaid; the first names the file)
"""
import csv
import json
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt


def read_csv(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: [float(r[k]) for r in rows] for k in rows[0]}


def main(dirs):
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4.2))
    for d in dirs:
        s = json.load(open(os.path.join(d, "summary.json")))
        h = read_csv(os.path.join(d, "history.csv"))
        label = f"{s['law']}, Ca_s={s['Ca_s']:g}, {s['mesh']}, dt={s['dt']:.3g}"
        a1.plot(h["t"], h["D12"], label=label)
        p = read_csv(os.path.join(d, "profile_xy.csv"))
        for i in range(len(p["x0"])):
            a2.plot([p["x0"][i], p["x1"][i]], [p["y0"][i], p["y1"][i]], "k-", lw=1)
    a1.set_xlabel(r"$\dot\gamma t$")
    a1.set_ylabel(r"$D_{12}$")
    a1.grid(alpha=0.3)
    a1.legend(fontsize=7)
    a2.set_aspect("equal")
    a2.set_xlabel(r"$x/\ell$")
    a2.set_ylabel(r"$y/\ell$")
    a2.set_title(f"shear-plane profile at $\\dot\\gamma t$ = {s['t']:g}")
    a2.grid(alpha=0.3)
    fig.tight_layout()
    out = os.path.join(dirs[0], "shear_membrane.png")
    fig.savefig(out, dpi=120)
    print(f"plot: wrote {out}")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
