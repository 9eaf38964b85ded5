#!/usr/bin/python3
"""Wrinkle wavelength and amplitude from a run's yz profile (Dupont et al. 2015, Sec. IV D).

As in the paper (Fig. 8): the final capsule section by the plane x = x_c
(profile_yz.csv) minus the section of the ellipsoid of inertia (L1, L2, Theta from
summary.json, L3 along z), as a function of the arc length s along the profile from the
shear plane (s = 0 at z = 0, y > 0); in s/ell in [-1.28, 1.28] the distances between
successive minima and between successive maxima give the mean wavelength lambda_w, and
lambda_e = lambda_w cos(Theta) the equatorial one; A is |delta rho| at the extremum
nearest s = 0. By default the final profile; with --times the frames nearest those
times (RUN_DIR/profiles/, written with every field frame; the shape measures from
history.csv), pooled as the paper does over gamma_dot t = 3, 3.5, 4, 4.5 (Fig. 9).

usage: demos/wrinkles/wavelength.py RUN_DIR [--times 3,3.5,4,4.5]
"""
import csv
import json
import math
import os
import sys


def analyze(path, L1, L2, L3, th):
    """Minima and maxima of delta rho(s) in |s/ell| <= 1.28 on one yz profile:
    (gaps between successive like extrema, amplitude at the extremum nearest s = 0,
    number of minima, number of maxima)."""
    pts = set()
    for r in csv.DictReader(open(path)):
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
        prof.append((a, math.hypot(y, z) - r_e, y, z))
    prof.sort()
    # Arc length from the point nearest a = 0 (shear plane, y > 0).
    i0 = min(range(len(prof)), key=lambda k: abs(prof[k][0]))
    sarc = [0.0] * len(prof)
    for k in range(i0 + 1, len(prof)):
        sarc[k] = sarc[k - 1] + math.dist(prof[k][2:], prof[k - 1][2:])
    for k in range(i0 - 1, -1, -1):
        sarc[k] = sarc[k + 1] - math.dist(prof[k][2:], prof[k + 1][2:])
    box = [(sarc[k], prof[k][1]) for k in range(len(prof)) if abs(sarc[k]) <= 1.28]
    mins = [box[k][0] for k in range(1, len(box) - 1)
            if box[k][1] < box[k - 1][1] and box[k][1] < box[k + 1][1]]
    maxs = [box[k][0] for k in range(1, len(box) - 1)
            if box[k][1] > box[k - 1][1] and box[k][1] > box[k + 1][1]]
    gaps = [b_ - a_ for e in (mins, maxs) for a_, b_ in zip(e, e[1:])]
    amp = 0.0
    if mins or maxs:
        ext = min(mins + maxs, key=abs)
        amp = abs(min(box, key=lambda p: abs(p[0] - ext))[1])
    return gaps, amp, len(mins), len(maxs)


def main():
    import argparse
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run_dir", nargs="?", default="out/wrinkles")
    ap.add_argument("--times", default=None, help="e.g. 3,3.5,4,4.5")
    a = ap.parse_args()
    d = a.run_dir
    s = json.load(open(os.path.join(d, "summary.json")))
    cases = []
    if a.times:
        hist = list(csv.DictReader(open(os.path.join(d, "history.csv"))))
        frames = {}
        for f in os.listdir(os.path.join(d, "profiles")):
            if f.startswith("profile_yz_t"):
                frames[float(f[len("profile_yz_t"):-4])] = os.path.join(d, "profiles", f)
        for t in map(float, a.times.split(",")):
            tf = min(frames, key=lambda x: abs(x - t))
            h = min(hist, key=lambda r: abs(float(r["t"]) - tf))
            cases.append((tf, frames[tf], float(h["L1"]), float(h["L2"]), float(h["L3"]),
                          float(h["theta_over_pi"]) * math.pi))
    else:
        cases.append((s["t"], os.path.join(d, "profile_yz.csv"), s["L1"], s["L2"], s["L3"],
                      s["theta_over_pi"] * math.pi))
    step = (f"dt = {s['dt']:.4g}" if "dt" in s else
            f"{s['scheme']} tolerance {s.get('rkc_tolerance', '?')}, mean dt = {s['dt_mean']:.4g}")
    print(f"{d}: mesh {s['mesh']}, {step}, {s['model']}, "
          f"alpha = {s.get('thickness', 0)}, Ca_s = {s['Ca_s']}")
    le_all = []
    for t, path, L1, L2, L3, th in cases:
        gaps, amp, nmin, nmax = analyze(path, L1, L2, L3, th)
        if not gaps:
            print(f"  t = {t:.4g}: fewer than two minima or maxima: no wrinkles found")
            continue
        lw = sum(gaps) / len(gaps)
        le_all += [g * math.cos(th) for g in gaps]
        print(f"  t = {t:.4g}: {nmin} minima, {nmax} maxima in |s/ell| <= 1.28; "
              f"lambda_w/ell = {lw:.3f}, Theta/pi = {th / math.pi:.4f}, "
              f"lambda_e/ell = {lw * math.cos(th):.3f}, A/ell = {amp:.4f}")
    if not le_all:
        sys.exit("wavelength: no wrinkles found")
    m = sum(le_all) / len(le_all)
    sd = (sum((g - m) ** 2 for g in le_all) / len(le_all)) ** 0.5
    print(f"  lambda_e/ell = {m:.3f} +- {sd:.3f} ({len(le_all)} wavelengths"
          f"{', pooled over ' + str(len(cases)) + ' instants' if len(cases) > 1 else ''})")


if __name__ == "__main__":
    main()
