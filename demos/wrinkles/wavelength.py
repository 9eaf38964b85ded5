#!/usr/bin/python3
"""Wrinkle wavelength and amplitude from a run's yz profile (Dupont et al. 2015, Sec. IV D).

As in the paper (Fig. 8): the final capsule section by the plane x = x_c
(profile_yz.csv) minus the section of the ellipsoid of inertia (L1, L2, Theta from
summary.json, L3 along z), as a function of the arc length s along the profile from the
shear plane (s = 0 at z = 0, y > 0); in s/ell in [-1.28, 1.28] the distances between
successive minima and between successive maxima give the mean wavelength lambda_w, and
lambda_e = lambda_w cos(Theta) the equatorial one; A is |delta rho| at the extremum
nearest s = 0. One instant only (the paper averages gamma_dot t = 3, 3.5, 4, 4.5).

usage: demos/wrinkles/wavelength.py RUN_DIR
"""
import csv
import json
import math
import os
import sys


def main():
    d = sys.argv[1] if len(sys.argv) > 1 else "out/wrinkles"
    s = json.load(open(os.path.join(d, "summary.json")))
    L1, L2, L3, th = s["L1"], s["L2"], s["L3"], s["theta_over_pi"] * math.pi
    pts = set()
    for r in csv.DictReader(open(os.path.join(d, "profile_yz.csv"))):
        pts.add((float(r["y0"]), float(r["z0"])))
        pts.add((float(r["y1"]), float(r["z1"])))
    cy = sum(p[0] for p in pts) / len(pts)
    cz = sum(p[1] for p in pts) / len(pts)
    # Section of the inertia ellipsoid (axes L1, L2 in the shear plane at angle Theta,
    # L3 along z) by x = 0: semi-axes b along y and L3 along z.
    b = 1 / math.sqrt(math.sin(th) ** 2 / L1 ** 2 + math.cos(th) ** 2 / L2 ** 2)
    prof = []
    for y, z in pts:
        y, z = y - cy, z - cz
        a = math.atan2(z, y)
        r_e = 1 / math.sqrt((math.cos(a) / b) ** 2 + (math.sin(a) / L3) ** 2)
        prof.append((a, math.hypot(y, z), math.hypot(y, z) - r_e, y, z))
    prof.sort()
    # Arc length from the point nearest a = 0 (shear plane, y > 0).
    i0 = min(range(len(prof)), key=lambda k: abs(prof[k][0]))
    sarc = [0.0] * len(prof)
    for k in range(i0 + 1, len(prof)):
        sarc[k] = sarc[k - 1] + math.dist(prof[k][3:], prof[k - 1][3:])
    for k in range(i0 - 1, -1, -1):
        sarc[k] = sarc[k + 1] - math.dist(prof[k][3:], prof[k + 1][3:])
    box = [(sarc[k], prof[k][2]) for k in range(len(prof)) if abs(sarc[k]) <= 1.28]
    mins = [box[k][0] for k in range(1, len(box) - 1)
            if box[k][1] < box[k - 1][1] and box[k][1] < box[k + 1][1]]
    maxs = [box[k][0] for k in range(1, len(box) - 1)
            if box[k][1] > box[k - 1][1] and box[k][1] > box[k + 1][1]]
    gaps = [b_ - a_ for e in (mins, maxs) for a_, b_ in zip(e, e[1:])]
    if not gaps:
        sys.exit("wavelength: fewer than two minima or maxima: no wrinkles found")
    lw = sum(gaps) / len(gaps)
    sd = (sum((g - lw) ** 2 for g in gaps) / len(gaps)) ** 0.5
    ext = min(mins + maxs, key=abs)
    amp = abs(min(box, key=lambda p: abs(p[0] - ext))[1])
    print(f"{d}: t = {s['t']:.3g}, mesh {s['mesh']}, dt = {s['dt']:.4g}, {s['model']}, "
          f"alpha = {s.get('thickness', 0)}, Ca_s = {s['Ca_s']}")
    print(f"  {len(mins)} minima, {len(maxs)} maxima in |s/ell| <= 1.28; "
          f"lambda_w/ell = {lw:.3f} +- {sd:.3f}, Theta/pi = {s['theta_over_pi']:.4f}, "
          f"lambda_e/ell = lambda_w cos(Theta) = {lw * math.cos(th):.3f}, "
          f"A/ell = {amp:.4f} (extremum at s/ell = {ext:.3f})")


if __name__ == "__main__":
    main()
