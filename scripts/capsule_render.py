#!/usr/bin/python3
"""capsule render: a shaded 3D picture of a run's capsule at a field frame.

Reads DIR/fields.xdmf and fields.h5 (the frames `capsule run` writes), draws the surface
in an orthographic view with matplotlib (no display needed): each flat triangle (a
six-node triangle as 16 flat pieces of its quadratic map) coloured by a field and shaded by
its angle to the light, back faces culled, and the rest rasterized into a depth buffer (a
z-buffer at twice the picture's resolution, averaged down): every pixel shows the nearest
face, so concave shapes are right too (issue 36: the painter's order of face centroids
drew the red cell's far rim over its dimple).

Fields: tension1_over_Gs, tension2_over_Gs (principal tensions / G_s, per triangle),
normal_load_over_Gs, displacement (its magnitude / ell), load (its magnitude), and
offset: the distance along the ray from the centroid between the surface and the
ellipsoid of inertia of the same frame (the paper's wrinkle measure, Sec. IV D), / ell,
minus its area-weighted mean. A signed field whose range spans 0 gets a colour range
symmetric about 0 (white at 0: compressed zones blue).

Writes the PNG (default DIR/render_tT_FIELD_VIEW.png) and beside it a JSON with what it
drew: frame time, field, its range, the colour range, and the capsule's bounding box in
pixels (tests/cli_checks.py check_render reads it). --movie FILE.gif draws every frame.
Called by `capsule render` (which parses and checks the options); runnable alone too.
"""
import argparse
import json
import math
import os
import re
import sys

FIELDS = ("tension1_over_Gs", "tension2_over_Gs", "normal_load_over_Gs", "displacement",
          "load", "offset")
VIEWS = ("shear", "oblique", "side")


def die(msg, code=1):
    """The error on stderr and exit @p code (1 bad input, 4 an output error)."""
    print(f"capsule render: {'output error' if code == 4 else 'error'}: {msg}", file=sys.stderr)
    sys.exit(code)


def write_atomically(path, write):
    """write(tmp) into a file beside @p path, then rename it to @p path: a failed write (a
    full disk, issue 36: a traceback and a 0-byte PNG) is an output error (exit 4) that
    leaves no file; a missing folder is bad input (exit 1)."""
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        die(f"cannot write '{path}': the folder '{folder}' does not exist")
    tmp = os.path.join(folder, "." + os.path.basename(path) + ".tmp")
    try:
        write(tmp)
        os.replace(tmp, path)
    except OSError as e:
        try:
            os.remove(tmp)
        except OSError:
            pass
        die(f"cannot write '{path}' ({e.strerror or e})", 4)


def read_frames(d):
    """[(t, {dataset name: h5 path}, topology path, topology type)] of DIR/fields.xdmf."""
    path = os.path.join(d, "fields.xdmf")
    try:
        text = open(path).read()
    except OSError as e:
        die(f"cannot read '{path}' ({e.strerror}; run with output.fields = true)")
    frames = []
    for g in re.findall(r'<Grid Name="surface" GridType="Uniform">(.*?)</Grid>', text, re.S):
        t = re.search(r'<Time Value="([^"]+)"/>', g)
        topo = re.search(r'<Topology TopologyType="([^"]+)"[^>]*>\s*<DataItem[^>]*>[^:<]*:([^<]+)</DataItem>', g)
        geo = re.search(r'<Geometry[^>]*>\s*<DataItem[^>]*>[^:<]*:([^<]+)</DataItem>', g)
        if not (t and topo and geo):
            continue
        data = {"position": geo.group(1)}
        for name, center, p in re.findall(
                r'<Attribute Name="([^"]+)"[^>]*Center="(Node|Cell)">\s*<DataItem[^>]*>[^:<]*:([^<]+)</DataItem>', g):
            data[name] = (center, p)
        frames.append((float(t.group(1)), data, topo.group(2), topo.group(1)))
    if not frames:
        die(f"'{path}' lists no frames")
    return frames


def surface_triangles(x, tri, kind, k=4):
    """Flat triangles to draw: (positions, triangles, parent cell of each, node map).

    Three-node triangles as they are. Six-node ones (v0 v1 v2 m01 m12 m20) are curved:
    each is cut into k^2 flat pieces at points of its quadratic map, so the picture shows
    the curved surface; a node field is interpolated with the same shape functions
    (the returned map holds, per new point, the 6 node indices and their weights)."""
    import numpy as np
    if kind == "Triangle":
        return x, tri, np.arange(len(tri)), None
    if kind != "Triangle_6":
        die(f"topology '{kind}' is not a triangle mesh")
    pts = [(i / k, j / k) for j in range(k + 1) for i in range(k + 1 - j)]
    index = {p: n for n, p in enumerate(pts)}
    W = []
    for s_, t_ in pts:
        l0 = 1 - s_ - t_
        W.append([l0 * (2 * l0 - 1), s_ * (2 * s_ - 1), t_ * (2 * t_ - 1), 4 * l0 * s_,
                  4 * s_ * t_, 4 * t_ * l0])
    W = np.array(W)                                     # (points, 6)
    local = []
    for j in range(k):
        for i in range(k - j):
            a, b, c = index[(i / k, j / k)], index[((i + 1) / k, j / k)], index[(i / k, (j + 1) / k)]
            local.append((a, b, c))
            if i + j < k - 1:
                d = index[((i + 1) / k, (j + 1) / k)]
                local.append((b, d, c))
    local = np.array(local)
    ne, npp = len(tri), len(pts)
    xn = np.einsum("pk,ekd->epd", W, x[tri]).reshape(-1, 3)
    trin = (local[None, :, :] + npp * np.arange(ne)[:, None, None]).reshape(-1, 3)
    parent = np.repeat(np.arange(ne), len(local))
    return xn, trin, parent, (tri, W)


def ellipsoid_offset(x, tri):
    """Per node: |x - c| minus the inertia ellipsoid's radius in the same direction."""
    import numpy as np
    a, b, c = x[tri[:, 0]], x[tri[:, 1]], x[tri[:, 2]]
    vol6 = np.einsum("ij,ij->i", a, np.cross(b, c))          # 6 x signed tetra volume from 0
    V = vol6.sum() / 6
    cen = ((a + b + c) * vol6[:, None]).sum(0) / (24 * V)
    a, b, c = a - cen, b - cen, c - cen
    vol6 = np.einsum("ij,ij->i", a, np.cross(b, c))
    # second moments of the tetrahedra (0, a, b, c): V/20 (sum p p^T + s s^T), s = a + b + c
    s = a + b + c
    M = np.zeros((3, 3))
    for p in (a, b, c, s):
        M += np.einsum("i,ij,ik->jk", vol6 / 120, p, p)
    w, R = np.linalg.eigh(M)
    axes = np.sqrt(np.maximum(5 * w / V, 1e-30))             # solid ellipsoid: M = V/5 diag(a^2)
    y = (x - cen) @ R
    r = np.linalg.norm(y, axis=1)
    d = y / r[:, None]
    re_ = 1 / np.sqrt(((d / axes) ** 2).sum(1))
    return r - re_


def view_basis(view):
    """(toward the viewer, right, up) unit vectors of an orthographic view."""
    import numpy as np
    if view == "shear":       # the shear plane xy, flow along +x at the top
        toward = np.array([0.0, 0.0, 1.0])
        up = np.array([0.0, 1.0, 0.0])
    elif view == "side":      # along the flow: the yz plane (the wrinkle profile's)
        toward = np.array([1.0, 0.0, 0.0])
        up = np.array([0.0, 1.0, 0.0])
    else:                     # oblique, from above the shear plane (the paper's Figs. 4, 7)
        az, el = math.radians(-55.0), math.radians(30.0)   # the viewer at +x, -y, +z
        toward = np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az),
                           math.sin(el)])
        up = np.array([0.0, 0.0, 1.0])
    right = np.cross(up, toward)
    right /= np.linalg.norm(right)
    up = np.cross(toward, right)
    return toward, right, up


def rasterize(uv, depth, tri, colours, lim, size):
    """The picture of flat triangles by a z-buffer: @p uv (points x 2) the view-plane
    coordinates in [-lim, lim]^2, @p depth (points) larger = nearer, @p tri (faces x 3),
    @p colours (faces x 4) RGBA. Returns an RGBA image (size x size, row 0 at the top),
    white and transparent where no face is, each pixel the nearest face at its centre."""
    import numpy as np
    px = (uv + lim) / (2 * lim) * size          # pixel coordinates, pixel centres at k + 0.5
    a, b, c = px[tri[:, 0]], px[tri[:, 1]], px[tri[:, 2]]
    za, zb, zc = depth[tri[:, 0]], depth[tri[:, 1]], depth[tri[:, 2]]
    lo = np.floor(np.minimum(np.minimum(a, b), c) - 0.5).astype(np.int64)
    hi = np.ceil(np.maximum(np.maximum(a, b), c) - 0.5).astype(np.int64)
    lo = np.clip(lo, 0, size - 1)
    hi = np.clip(hi, 0, size - 1)
    ext = hi - lo + 1
    det = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (c[:, 0] - a[:, 0]) * (b[:, 1] - a[:, 1])
    ok = np.abs(det) > 1e-12
    cand_pix, cand_z, cand_f = [], [], []
    # Visit every pixel of every face's bounding box, offset by offset, over the faces
    # whose box is that large (small faces drop out early).
    order = np.argsort(-(ext[:, 0] * ext[:, 1]))
    for dy in range(int(ext[:, 1].max()) if len(tri) else 0):
        rows = order[ext[order, 1] > dy]
        for dx in range(int(ext[rows, 0].max()) if len(rows) else 0):
            f = rows[ext[rows, 0] > dx]
            f = f[ok[f]]
            if not len(f):
                continue
            X = lo[f, 0] + dx + 0.5
            Y = lo[f, 1] + dy + 0.5
            l1 = ((X - a[f, 0]) * (c[f, 1] - a[f, 1]) - (c[f, 0] - a[f, 0]) * (Y - a[f, 1])) / det[f]
            l2 = ((b[f, 0] - a[f, 0]) * (Y - a[f, 1]) - (X - a[f, 0]) * (b[f, 1] - a[f, 1])) / det[f]
            l0 = 1 - l1 - l2
            inside = (l0 >= -1e-9) & (l1 >= -1e-9) & (l2 >= -1e-9)
            if not inside.any():
                continue
            f, l0, l1, l2 = f[inside], l0[inside], l1[inside], l2[inside]
            cand_pix.append((lo[f, 1] + dy) * size + lo[f, 0] + dx)
            cand_z.append(l0 * za[f] + l1 * zb[f] + l2 * zc[f])
            cand_f.append(f)
    img = np.ones((size * size, 4))
    img[:, 3] = 0
    if cand_pix:
        pix, z, f = np.concatenate(cand_pix), np.concatenate(cand_z), np.concatenate(cand_f)
        o = np.lexsort((-z, pix))               # by pixel, the nearest first
        pix, f = pix[o], f[o]
        first = np.ones(len(pix), bool)
        first[1:] = pix[1:] != pix[:-1]
        img[pix[first]] = colours[f[first]]
    return img.reshape(size, size, 4)[::-1]


def draw(ax, frame, h5, field, view, vrange, cmap, pixels=540):
    """Draw one frame into @p ax, @p pixels across (None: only its values and range);
    returns (t, the field values drawn, their (lo, hi), the view-plane coordinates)."""
    import numpy as np
    t, data, topo_path, kind = frame
    x0 = np.asarray(h5[data["position"]], dtype=float).reshape(-1, 3)
    tri_all = np.asarray(h5[topo_path], dtype=np.int64)
    x, tri, parent, p2map = surface_triangles(x0, tri_all.reshape(len(tri_all), -1), kind)
    if field == "offset":
        node_val = ellipsoid_offset(x, tri)
        val = node_val[tri].mean(1)
        # minus its area-weighted mean: the flat facets' ellipsoid sits slightly inside the
        # nodes (and a capsule is no ellipsoid), the pattern is what shows wrinkles
        area = 0.5 * np.linalg.norm(np.cross(x[tri[:, 1]] - x[tri[:, 0]], x[tri[:, 2]] - x[tri[:, 0]]), axis=1)
        val = val - (val * area).sum() / area.sum()
    else:
        if field not in data:
            have = [k for k in data if k != "position"] + ["offset"]
            die(f"the frame at t = {t:g} has no field '{field}' (it has: {', '.join(have)})")
        center, p = data[field]
        v = np.asarray(h5[p], dtype=float)
        v = v.reshape(v.shape[0], -1)
        v = np.linalg.norm(v, axis=1) if v.shape[1] == 3 else v[:, 0]
        if center == "Node" and p2map is not None:   # interpolated at the drawn points
            t6, W = p2map
            v = np.einsum("pk,ek->ep", W, v[t6]).reshape(-1)
        val = v[parent] if center == "Cell" else v[tri].mean(1)
    toward, right, up = view_basis(view)
    p0, p1, p2 = x[tri[:, 0]], x[tri[:, 1]], x[tri[:, 2]]
    n = np.cross(p1 - p0, p2 - p0)
    n /= np.maximum(np.linalg.norm(n, axis=1), 1e-300)[:, None]
    front = n @ toward > 0
    idx = np.nonzero(front)[0]
    xy = np.stack([x @ right, x @ up], axis=1)
    lo, hi = vrange if vrange else (float(val.min()), float(val.max()))
    if not vrange and lo < 0 < hi and field != "displacement" and field != "load":
        m = max(-lo, hi)  # signed: white at 0 (compressed zones blue, tension red)
        lo, hi = -m, m
    if hi <= lo:
        hi = lo + max(abs(lo), 1.0) * 1e-6
    light = toward * 0.8 + up * 0.45 - right * 0.35
    light /= np.linalg.norm(light)
    shade = 0.5 + 0.5 * np.clip(n[idx] @ light, 0, 1)
    colours = cmap((val[idx] - lo) / (hi - lo))
    colours[:, :3] *= shade[:, None]
    lim = np.abs(xy).max() * 1.15
    # The z-buffer at twice the resolution, averaged over 2 x 2 (anti-aliased edges).
    if pixels:
        big = rasterize(xy, x @ toward, tri[idx], colours, lim, 2 * pixels)
        img = big.reshape(pixels, 2, pixels, 2, 4).mean(axis=(1, 3))
        ax.imshow(img, extent=(-lim, lim, -lim, lim), origin="upper", interpolation="bilinear")
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_aspect("equal")
    ax.axis("off")
    return t, val, (lo, hi), xy


def axis_note(ax, view, lim):
    """Which way x, y, z point in the picture (bottom right)."""
    import numpy as np
    toward, right, up = view_basis(view)
    def name(v):
        k = int(np.argmax(np.abs(v)))
        return ("-" if v[k] < 0 else "") + "xyz"[k] if abs(v[k]) > 0.99 else None
    r, u = name(right), name(up)
    text = (f"right: {r}, up: {u}" if r and u else "viewer at +x, -y, +z; z up")
    ax.text(0.98 * lim, -0.98 * lim, text, fontsize=7, color="0.3", ha="right", va="bottom")


def flow_arrows(ax, view, lim):
    """The shear's direction: u = (y, 0, 0), arrows above and below in the shear view."""
    kw = dict(arrowstyle="->", color="0.3", lw=1.2)
    if view == "shear":
        for yy, sgn in ((0.92, 1), (-0.92, -1)):
            ax.annotate("", xy=(sgn * 0.45 * lim, yy * lim), xytext=(-sgn * 0.45 * lim, yy * lim),
                        arrowprops=kw)
        ax.text(0, 0.89 * lim, "flow u = γ̇ y e_x", ha="center", va="top", fontsize=8, color="0.3")
    else:
        ax.text(-0.98 * lim, -0.98 * lim, "flow u = γ̇ y e_x", fontsize=7,
                color="0.3", va="bottom")


def main():
    ap = argparse.ArgumentParser(prog="capsule render", description=__doc__.splitlines()[0])
    ap.add_argument("dir")
    ap.add_argument("--time", type=float, default=None, help="frame nearest this time (default: the last)")
    ap.add_argument("--field", default="tension1_over_Gs", help="one of: " + ", ".join(FIELDS))
    ap.add_argument("--view", default="oblique", choices=VIEWS)
    ap.add_argument("--out", default=None, help="PNG file (default DIR/render_tT_FIELD_VIEW.png)")
    ap.add_argument("--movie", default=None, help="also a GIF of every frame (FILE.gif)")
    ap.add_argument("--range", default=None, help="colour range lo:hi (default: the field's)")
    ap.add_argument("--dpi", type=int, default=150)
    a = ap.parse_args()
    if os.environ.get("CAPSULE_FAULT_RENDER_HOLD") == "1" and os.environ.get("CAPSULE_FAULT_MARKER"):
        # Fault hook for the signal test (tests/cli_checks.py): the renderer says it runs,
        # then waits to be signalled (10 minutes at most).
        import time
        open(os.environ["CAPSULE_FAULT_MARKER"], "w").close()
        time.sleep(600)
    if a.field not in FIELDS:
        die(f"--field '{a.field}': not a field (one of: {', '.join(FIELDS)})")
    vrange = None
    if a.range:
        try:
            lo, hi = (float(v) for v in a.range.split(":"))
            assert math.isfinite(lo) and math.isfinite(hi) and hi > lo
            vrange = (lo, hi)
        except Exception:
            die(f"--range '{a.range}': give lo:hi with lo < hi (e.g. --range -0.1:0.5)")
    try:
        import h5py
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        import numpy as np
    except ImportError as e:
        die(f"needs numpy, h5py and matplotlib ({e}): apt-get install python3-h5py python3-matplotlib")
    frames = read_frames(a.dir)
    h5path = os.path.join(a.dir, "fields.h5")
    try:
        h5 = h5py.File(h5path, "r")
    except OSError as e:
        die(f"cannot open '{h5path}' ({e})")
    k = len(frames) - 1 if a.time is None else min(range(len(frames)), key=lambda i: abs(frames[i][0] - a.time))
    if a.time is not None and len(frames) > 1:
        gap = max(frames[i + 1][0] - frames[i][0] for i in range(len(frames) - 1))
        if abs(frames[k][0] - a.time) > gap:
            die(f"--time {a.time:g}: no frame near it (frames from {frames[0][0]:g} to {frames[-1][0]:g})")
    cmap = plt.get_cmap("coolwarm" if a.field != "displacement" and a.field != "load" else "viridis")
    summary = {}
    try:
        summary = json.load(open(os.path.join(a.dir, "summary.json")))
    except Exception:
        pass
    label = {"tension1_over_Gs": "largest principal tension / G_s",
             "tension2_over_Gs": "smallest principal tension / G_s",
             "normal_load_over_Gs": "normal load q·n / G_s", "displacement": "|displacement| / ℓ",
             "load": "|load q|", "offset": "offset from the inertia ellipsoid / ℓ (minus its mean)"}[a.field]

    def picture(fr, path):
        fig, ax = plt.subplots(figsize=(5.2, 4.6))
        # the capsule's square is ~3.6 in of the figure: one z-buffer pixel a picture pixel
        t, val, (lo, hi), xy = draw(ax, fr, h5, a.field, a.view, vrange, cmap,
                                    pixels=int(3.6 * a.dpi))
        lim = ax.get_xlim()[1]
        flow_arrows(ax, a.view, lim)
        axis_note(ax, a.view, lim)
        sm = plt.cm.ScalarMappable(cmap=cmap, norm=plt.Normalize(lo, hi))
        fig.colorbar(sm, ax=ax, shrink=0.75, label=label)
        title = f"t = {t:.3g}"
        for key, fmt in (("mesh", "{}"), ("model", "{}"), ("Ca_s", "Ca_s = {:g}"),
                         ("viscosity_ratio", "λ = {:g}")):
            if key in summary and not (key == "viscosity_ratio" and summary[key] == 1):
                title += ", " + fmt.format(summary[key])
        ax.set_title(title, fontsize=8)
        fig.tight_layout()
        fig.canvas.draw()
        # the capsule's bounding box in pixels (origin top left), for checks
        disp = ax.transData.transform(xy)
        H = fig.canvas.get_width_height()[1] * a.dpi / fig.dpi
        s = a.dpi / fig.dpi
        bbox = [float(disp[:, 0].min() * s), float(H - disp[:, 1].max() * s),
                float(disp[:, 0].max() * s), float(H - disp[:, 1].min() * s)]
        if path:
            write_atomically(path, lambda tmp: fig.savefig(tmp, dpi=a.dpi, format="png"))
        plt.close(fig)
        return t, val, lo, hi, bbox

    out = a.out or os.path.join(a.dir, f"render_t{frames[k][0]:.4g}_{a.field}_{a.view}.png")
    if not out.lower().endswith(".png"):
        die(f"--out '{out}': give a .png file")
    t, val, lo, hi, bbox = picture(frames[k], out)
    meta = dict(file=out, run=a.dir, t=t, field=a.field, view=a.view,
                field_min=float(val.min()), field_max=float(val.max()), colour_min=lo,
                colour_max=hi, capsule_bbox_pixels=bbox, frames=len(frames))
    if a.movie:
        if not a.movie.lower().endswith(".gif"):
            die(f"--movie '{a.movie}': give a .gif file")
        from PIL import Image
        images = []
        allv = vrange
        if allv is None:  # one colour range over the movie: every frame's
            los, his = [], []
            for fr in frames:
                fig, ax = plt.subplots()
                _, v, (l1, h1), _ = draw(ax, fr, h5, a.field, a.view, None, cmap, pixels=None)
                plt.close(fig)
                los.append(l1)
                his.append(h1)
            vrange = (min(los), max(his))
        import tempfile
        with tempfile.TemporaryDirectory() as td:
            for i, fr in enumerate(frames):
                p = os.path.join(td, f"f{i:04d}.png")
                picture(fr, p)
                images.append(Image.open(p).convert("P", palette=Image.ADAPTIVE))
            write_atomically(a.movie, lambda tmp: images[0].save(
                tmp, format="GIF", save_all=True, append_images=images[1:], duration=120, loop=0))
        meta["movie"] = a.movie
        print(f"wrote {a.movie} ({len(images)} frames)")
    def write_meta(tmp):
        with open(tmp, "w") as f:
            json.dump(meta, f, indent=2)
    write_atomically(os.path.splitext(out)[0] + ".json", write_meta)
    print(f"wrote {out} (t = {t:g}, {a.field} from {meta['field_min']:.4g} to {meta['field_max']:.4g})")


if __name__ == "__main__":
    main()
