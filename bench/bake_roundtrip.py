#!/usr/bin/python3
"""Round trip of `relief bake`: bake HIGH into LOW, render both, compare the shading normals.

    /usr/bin/python3 bench/bake_roundtrip.py --relief build/relief [--size 1024] [--views 8]
        [--width 320 --height 240] [--spp 4] [--workdir DIR] [--no-bake-4k] [--compare-4k]
        [--smooth-sides] [--low-offset D] [--bake-args "--bits 16"]

1. Builds the pair with bake_pair.py (or reuses DIR's; --regen rebuilds, so does a different
   --smooth-sides / --low-offset).
2. `relief bake DIR/high.glb DIR/low.glb -o DIR/baked.png --maps normal,height --size N
   --max-front F --max-back B --output-asset DIR/low_baked.glb --threads 2` (F, B as bake_pair
   suggests; --bake-args appends more), timed as wall time, loading included; again at 4096^2
   (timed and checked; --compare-4k renders it too).
3. Checks the baked maps themselves, texel by texel, against what an exact bake writes: on the two
   top halves HIGH's analytic normal in LOW's tangent frame (T = +x on the left half, -x on the
   mirrored right half, B = -z, N = +y) and its analytic height (decoded with the scale and
   midlevel the bake prints), also with x flipped (what a mirrored half baked with the wrong sign
   would match); on the four side/bevel strips HIGH's profile ray cast along LOW's interpolated
   normal (T = the edge direction there).
4. Renders --views fixed views from the upper hemisphere (elevations 40-70 degrees, azimuths
   22.5 + k 360/views, all at the panel's centre, the panel filling 92% of the frame) with
   `relief render FILE --look-from ... --look-at ... --fov 40 --width W --height H --spp S
   --aov normal,uv,albedo -o view.exr -q --env 1,1,1 --threads 2 --max-depth 1` (AOVs are
   first-hit attributes, so one bounce is enough): (a) HIGH, (b) low_baked.glb, (c) low.glb
   without a map, (d) low_baked.glb with --tangents uv-derivative.
5. Per pixel where both HIGH and the variant hit (normal AOV non-zero in both): the angle between
   the two shading normals. Reports the median, the 99th percentile, and the 99th percentile over
   pixels within 3 px of a UV seam of LOW: where a 4-neighbour shows another UV island of LOW
   (from its uv AOV and bake_pair's layout), or where the uv jumps by more than 0.02 between
   fully covered 4-neighbours; dilated by 3 px. Also over 'detail' pixels only (where HIGH and
   LOW's own normals (c) differ by more than 1 degree: on most of the panel HIGH is flat and
   every variant is right, which makes the plain median say little), and split by where the
   pixels are (top, sides + bevels, seam band, silhouette = partly covered pixels).

Two more rows explain the figures without changing them. "ideal map" puts, at every fully covered
pixel of LOW away from seams and creases, HIGH's exact normal at the LOW point the pixel shows
(its UV mapped back to the panel; on the strips, ray cast along LOW's normal to HIGH's profile),
i.e. what a perfect bake rendered without filtering would show; its angle to HIGH is the floor set
by parallax (HIGH's relief stands above LOW, so the same pixel sees different points) and by pixel
filtering. "(b) vs ideal" compares the baked render with that ideal, so parallax drops out.

The coverage of a pixel is its albedo AOV divided by the material's base colour (0.8): AOVs are
sums over the pixel's samples divided by the sample count, misses included, so a silhouette pixel's
uv is scaled down and would look like a seam otherwise.

Reads the renders' EXRs and the baked PNGs with relief's Python module (relief.read_exr,
relief.read_image), found next to the binary, in its build tree, $RELIEF_PYTHON or
/work/main/build/python. Needs Python 3 with numpy (/usr/bin/python3 here).

Writes per-view error images (DIR/err_VARIANT_vK.png, 0 to 10 degrees black to white, red where
only one hits), preview renders under a grazing directional light (DIR/preview_high.png,
preview_low_baked.png, preview_low_baked_flip.png with --shading-normals flip, preview_low.png, and
their .normal.png), DIR/roundtrip.json and DIR/commands.log. Exit status 0 unless a command fails
(then the command and its output are printed, and the status is 1).
"""
import argparse
import glob
import importlib.util
import json
import math
import os
import re
import shlex
import struct
import subprocess
import sys
import tempfile
import time
import zlib

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.dont_write_bytecode = True  # no bench/__pycache__ in the source tree
import bake_pair  # noqa: E402

GOALS = {"median": 0.5, "p99": 3.0, "seam_p99": 3.0, "bake_1024_s": 10.0}
BASE_COLOUR = 0.8  # bake_pair's material


class CommandFailed(Exception):
    pass


def run(cmd, log=None, check=True):
    """Runs cmd (a list); returns (seconds, stdout, stderr). Raises CommandFailed with the
    command line and its output when it fails."""
    t0 = time.perf_counter()
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    dt = time.perf_counter() - t0
    if log is not None:
        log.write("$ " + shlex.join(cmd) + f"\n# {dt:.2f} s, exit {p.returncode}\n{p.stdout}{p.stderr}\n")
        log.flush()
    if check and p.returncode != 0:
        raise CommandFailed(f"command failed (exit {p.returncode}):\n  {shlex.join(cmd)}\n"
                            f"--- stdout ---\n{p.stdout[-4000:]}\n--- stderr ---\n{p.stderr[-4000:]}")
    return dt, p.stdout, p.stderr, p.returncode


# ---------------------------------------------------------------------------------------------
# Images: PNG read/write (any filter, 8/16-bit grey/RGB/RGBA), EXR through relief's module


_MODULE = None  # relief's Python module, found once by Renderer (find_relief_module)


def read_png(path):
    """H x W x C uint8/uint16 codes of a PNG, decoded by relief's own reader (relief.read_image)."""
    return _MODULE.read_image(path)


def write_png(path, img):
    """8-bit RGB (H x W x 3) or grey (H x W) PNG, filter 0."""
    img = np.ascontiguousarray(img.astype(np.uint8))
    h, w = img.shape[:2]
    ctype = 2 if img.ndim == 3 else 0
    raw = b"".join(b"\0" + img[y].tobytes() for y in range(h))

    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)

    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, ctype, 0, 0, 0))
                + chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b""))


def find_relief_module(relief_bin):
    if os.environ.get("RELIEF_PYTHON"):
        cands = [os.environ["RELIEF_PYTHON"]]
    else:
        cands = []
    d = os.path.dirname(os.path.abspath(relief_bin))
    cands += [os.path.join(d, "python"), d, os.path.join(d, "build", "python"), "/work/main/build/python"]
    for c in cands:
        for so in sorted(glob.glob(os.path.join(c, "relief*.so"))):
            try:
                spec = importlib.util.spec_from_file_location("relief", so)
                mod = importlib.util.module_from_spec(spec)
                spec.loader.exec_module(mod)
                if hasattr(mod, "read_exr") and hasattr(mod, "read_image"):
                    return mod, so
            except Exception:  # another Python's build, a stale module: try the next
                continue
    return None, None


class Renderer:
    def __init__(self, a, log):
        self.a, self.log = a, log
        global _MODULE
        self.mod, self.mod_path = find_relief_module(a.relief)
        if self.mod is None:
            raise SystemExit("bake_roundtrip: needs relief's Python module with read_exr and read_image "
                             "(build/python next to the binary, or $RELIEF_PYTHON)")
        _MODULE = self.mod
        self.seconds = {}

    def render(self, scene, view, out_stem, extra=()):
        """Renders one view; returns dict normal (H,W,3) float, uv (H,W,2), coverage (H,W)."""
        a = self.a
        eye, at, fov = view
        ext = ".exr"
        cmd = [a.relief, "render", scene, "--look-from", ",".join(f"{v:.6f}" for v in eye),
               "--look-at", ",".join(f"{v:.6f}" for v in at), "--fov", str(fov), "--width", str(a.width),
               "--height", str(a.height), "--spp", str(a.spp), "--aov", "normal,uv,albedo", "-o", out_stem + ext,
               "-q", "--env", "1,1,1", "--threads", str(a.threads), "--max-depth", "1", *extra]
        dt, _, _, _ = run(cmd, self.log)
        key = os.path.basename(out_stem).rsplit("_v", 1)[0]
        self.seconds[key] = self.seconds.get(key, 0.0) + dt
        layers = self.mod.read_exr(out_stem + ext)
        n = np.asarray(layers["normal"], np.float64)
        uv = np.asarray(layers["uv"], np.float64)
        alb = np.asarray(layers["albedo"], np.float64)
        cov = np.clip(alb[..., 0] / BASE_COLOUR, 0.0, 1.0)
        return {"normal": n, "uv": uv, "coverage": cov}


# ---------------------------------------------------------------------------------------------
# Views


def views(count, aspect):
    """Fixed look-from points on a sphere around the panel's centre, elevations 40-70 degrees,
    azimuths 22.5 + k 360/count (no view along an axis), the whole panel in frame at fov 40."""
    elev = [40, 55, 65, 45, 70, 50, 60, 45]
    centre = np.array([0.0, 0.1, 0.0])
    fov = 40.0
    out = []
    for k in range(count):
        e = math.radians(elev[k % len(elev)])
        az = math.radians(22.5 + k * 360.0 / count)
        dirn = np.array([math.cos(e) * math.sin(az), math.sin(e), math.cos(e) * math.cos(az)])
        dist = fit_distance(centre, dirn, fov, aspect)
        out.append((centre + dist * dirn, centre, fov, elev[k % len(elev)], math.degrees(az)))
    return out


def fit_distance(centre, dirn, fov, aspect, fill=0.92):
    """Closest camera distance along dirn at which the panel's bounding box spans at most
    `fill` of the frame (either direction)."""
    c = np.array([[x, y, z] for x in (-bake_pair.W, bake_pair.W) for y in (0.0, 0.22) for z in (-bake_pair.D, bake_pair.D)])
    f = -dirn
    right = np.cross(f, [0.0, 1.0, 0.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, f)
    tv = math.tan(math.radians(fov) / 2) * fill
    lo, hi = 0.5, 50.0
    for _ in range(60):
        dist = 0.5 * (lo + hi)
        q = c - (centre + dist * dirn)
        z = q @ f
        ok = np.all(z > 0) and np.all(np.abs(q @ right / z) <= tv * aspect) and np.all(np.abs(q @ up / z) <= tv)
        lo, hi = (lo, dist) if ok else (dist, hi)
    return hi


# ---------------------------------------------------------------------------------------------
# Metrics


def angle_deg(n1, n2):
    """Angle between (unnormalised) vectors, accurate at small angles."""
    c = np.linalg.norm(np.cross(n1, n2), axis=-1)
    d = np.einsum("...i,...i->...", n1, n2)
    return np.degrees(np.arctan2(c, d))


def hit_mask(n):
    return np.linalg.norm(n, axis=-1) > 1e-6


def dilate(mask, r):
    out = mask.copy()
    h, w = mask.shape
    for dy in range(-r, r + 1):
        for dx in range(-r, r + 1):
            if dx * dx + dy * dy > r * r or (dx == 0 and dy == 0):
                continue
            ys = slice(max(0, dy), h + min(0, dy))
            yd = slice(max(0, -dy), h + min(0, -dy))
            xs = slice(max(0, dx), w + min(0, dx))
            xd = slice(max(0, -dx), w + min(0, -dx))
            out[yd, xd] |= mask[ys, xs]
    return out


def in_polygon(u, v, poly, inset=0.0):
    """Inside a convex UV polygon by more than `inset` (either winding)."""
    k = len(poly)
    area = sum(poly[i][0] * poly[(i + 1) % k][1] - poly[(i + 1) % k][0] * poly[i][1] for i in range(k))
    sgn = 1.0 if area > 0 else -1.0
    inside = np.ones(u.shape, bool)
    for i in range(k):
        (x0, y0), (x1, y1) = poly[i], poly[(i + 1) % k]
        ex, ey = x1 - x0, y1 - y0
        inside &= sgn * (ex * (v - y0) - ey * (u - x0)) / math.hypot(ex, ey) > inset
    return inside


def island_ids(u, v):
    """Index of LOW's UV island each (u, v) lies in, -1 in none (a pixel straddling two islands
    averages their UVs, which usually lands in the gap between them)."""
    names = []
    ids = np.full(u.shape, -1, np.int32)
    for isl in bake_pair.islands():
        if isl["island"] not in names:
            names.append(isl["island"])
        ids[in_polygon(u, v, isl["uv"], -1e-4) & (ids < 0)] = names.index(isl["island"])
    return ids


def seam_pixels(r, jump=0.02):
    """Pixels on a UV seam of LOW: where a 4-neighbour (both hit, at least one fully) lies in another
    UV island (from LOW's true uv, uv / coverage, and bake_pair's layout), or where the true uv
    jumps by > `jump` between fully hit 4-neighbours (the layout-free test; it alone misses seams
    between islands laid out side by side, like the top and the +z strip here)."""
    cov = r["coverage"]
    hit = cov > 0.01
    full = cov > 0.99
    uv = r["uv"] / np.maximum(cov, 1e-6)[..., None]
    ids = island_ids(uv[..., 0], uv[..., 1])
    seam = np.zeros(cov.shape, bool)
    for axis in (0, 1):
        d = np.linalg.norm(np.diff(uv, axis=axis), axis=-1)
        if axis == 0:
            f0, f1, h0, h1, i0, i1 = full[:-1, :], full[1:, :], hit[:-1, :], hit[1:, :], ids[:-1, :], ids[1:, :]
        else:
            f0, f1, h0, h1, i0, i1 = full[:, :-1], full[:, 1:], hit[:, :-1], hit[:, 1:], ids[:, :-1], ids[:, 1:]
        j = ((d > jump) & f0 & f1) | ((i0 != i1) & h0 & h1 & (f0 | f1))
        if axis == 0:
            seam[:-1, :] |= j
            seam[1:, :] |= j
        else:
            seam[:, :-1] |= j
            seam[:, 1:] |= j
    return seam


def ideal_normals(r, seam_core, hi=None):
    """HIGH's exact normal at the LOW point each fully covered, non-seam LOW pixel shows (from its
    uv: the analytic height field on the top, the strip's cross-section ray cast along LOW's
    interpolated normal on the strips), and the mask of pixels where that is defined."""
    cov, uv = r["coverage"], r["uv"]
    # fully covered, off seams, and not straddling a crease (where the pixel's samples disagree,
    # their average normal is short and no point value stands for it)
    ok = (cov > 0.999) & ~dilate(seam_core, 1) & (np.linalg.norm(r["normal"], axis=-1) > 0.995 * cov)
    if hi is not None:
        ok &= np.linalg.norm(hi["normal"], axis=-1) > 0.995 * hi["coverage"]
    u, v = uv[..., 0], uv[..., 1]
    n = np.zeros(uv.shape[:2] + (3,))
    found = np.zeros(uv.shape[:2], bool)
    for name, *_ in bake_pair._sides():
        inside, _, H3, _ = strip_normals(name, u, v, 0.5 / 1024, 0.5 / 1024)
        take = (ok & ~found)[inside]
        mask = inside & ok & ~found
        n[mask] = H3[take]
        found |= mask
    for isl in bake_pair.islands():
        if isl["kind"] == "flat":
            continue  # the strips are done above, the bottom is never seen
        inside = ok & ~found & in_polygon(u, v, isl["uv"], 0.5 / 1024)
        if not inside.any():
            continue
        x, z = bake_pair.uv_to_top_xz(u[inside], v[inside], isl["kind"] == "top_right")
        n[inside] = bake_pair.high_normal(x, z)
        found |= inside
    return n, found


def pixel_regions(hi, lo, seam_band):
    """Where a pixel is, for the breakdown of the errors: 'silhouette' (HIGH or LOW covers it only
    partly), 'seam band' (the seam pixels, dilated 3 px), else the LOW face island it shows."""
    part = (hi["coverage"] < 0.99) | (lo["coverage"] < 0.99)
    cov = lo["coverage"]
    uv = lo["uv"] / np.maximum(cov, 1e-6)[..., None]
    ids = island_ids(uv[..., 0], uv[..., 1])
    names = []
    for isl in bake_pair.islands():
        if isl["island"] not in names:
            names.append(isl["island"])
    out = {"silhouette": part, "seam band": seam_band & ~part}
    rest = ~part & ~seam_band
    out["top"] = rest & ((ids == names.index("top_left")) | (ids == names.index("top_right")))
    out["sides + bevels"] = rest & np.isin(ids, [i for i, n in enumerate(names) if n.startswith("side")])
    return out


def glb_with_light(src, dst, direction, intensity=4.0):
    """Copy of a .glb with a KHR_lights_punctual directional light shining along `direction`
    added (for the preview renders only: a grazing light shows the relief, a sky hardly does)."""
    with open(src, "rb") as f:
        data = f.read()
    magic, version, _ = struct.unpack("<4sII", data[:12])
    jlen, jkind = struct.unpack("<I4s", data[12:20])
    if magic != b"glTF" or jkind != b"JSON":
        raise ValueError(f"{src}: not a binary glTF")
    doc = json.loads(data[20:20 + jlen])
    rest = data[20 + jlen:]
    a = np.array([0.0, 0.0, -1.0])
    b = np.asarray(direction, np.float64) / np.linalg.norm(direction)
    q = np.append(np.cross(a, b), 1.0 + a @ b)
    q /= np.linalg.norm(q)
    doc.setdefault("extensionsUsed", []).append("KHR_lights_punctual")
    lights = doc.setdefault("extensions", {}).setdefault("KHR_lights_punctual", {}).setdefault("lights", [])
    lights.append({"type": "directional", "color": [1.0, 1.0, 1.0], "intensity": intensity})
    doc["nodes"].append({"name": "preview_light", "rotation": [float(c) for c in q],
                         "extensions": {"KHR_lights_punctual": {"light": len(lights) - 1}}})
    doc["scenes"][doc.get("scene", 0)]["nodes"].append(len(doc["nodes"]) - 1)
    js = json.dumps(doc, separators=(",", ":")).encode()
    js += b" " * ((-len(js)) % 4)
    with open(dst, "wb") as f:
        f.write(struct.pack("<4sII", b"glTF", version, 12 + 8 + len(js) + len(rest)))
        f.write(struct.pack("<I4s", len(js), b"JSON") + js + rest)


def stats(values):
    if values.size == 0:
        return float("nan"), float("nan")
    return float(np.median(values)), float(np.percentile(values, 99))


def error_image(path, ang, both, only_one):
    img = np.zeros(ang.shape + (3,), np.uint8)
    g = np.clip(ang / 10.0 * 255.0, 0, 255).astype(np.uint8)
    img[both] = np.stack([g, g, g], -1)[both]
    img[only_one] = (255, 0, 0)
    write_png(path, img)


# ---------------------------------------------------------------------------------------------
# The baked map itself, against the analytic normals (top halves only)


def cast_section(q, y, nl, sec, reach=0.02):
    """2D rays from LOW's points (q, y) along its normals nl (k x 2, in (outward, up)) against
    HIGH's cross-section `sec` (bake_pair.strip_section(ho, True)) and the flat top beside it: the
    nearer hit within +-reach wins (ties: outward); returns HIGH's interpolated normal there."""
    top = [(sec[0][0] - 1.0, sec[0][1], np.array([0.0, 1.0])), (sec[0][0], sec[0][1], np.array([0.0, 1.0]))]
    rows = top + list(sec)
    best_t = np.full(q.shape, np.inf)
    best_n = np.zeros((q.size, 2))
    for (q0, y0, n0), (q1, y1, n1) in zip(rows[:-1], rows[1:]):
        dx, dy = q1 - q0, y1 - y0
        if dx == 0 and dy == 0:
            continue  # a hard edge's repeated row
        rx, ry = q0 - q, y0 - y
        nx, ny = nl[:, 0], nl[:, 1]
        det = -nx * dy + dx * ny
        with np.errstate(divide="ignore", invalid="ignore"):
            tt = (-rx * dy + dx * ry) / det
            ss = (nx * ry - ny * rx) / det
        ok = (np.abs(det) > 1e-12) & (ss >= -1e-9) & (ss <= 1 + 1e-9) & (np.abs(tt) <= reach)
        ok &= (np.abs(tt) < np.abs(best_t) - 1e-12) | ((np.abs(tt) <= np.abs(best_t) + 1e-12) & (tt > best_t))
        if not ok.any():
            continue
        sc = np.clip(ss[ok], 0, 1)[:, None]
        nn = (1 - sc) * n0 + sc * n1
        best_n[ok] = nn / np.linalg.norm(nn, axis=1, keepdims=True)
        best_t[ok] = tt[ok]
    return best_n


def strip_normals(name, U, V, margin_v, margin_u):
    """LOW's side/bevel strip `name` ('+z', ...) at UVs (U, V): the mask of those inside it (by
    the margins, in UV units), LOW's interpolated normal there and HIGH's normal where the ray
    along it meets HIGH's cross-section, both in world space, and the strip's e (= T)."""
    lay = bake_pair.layout()
    up = np.array([0.0, 1.0, 0.0])
    for nm, o, e, half in bake_pair._sides():
        if nm == name:
            break
    u0, v0, s, w, h = lay["side" + name]
    ho = bake_pair.half_other(name)
    sec = bake_pair.strip_section(ho, False)
    # the segments of LOW's section with a length (a hard edge's repeated row has none)
    segs = [(r0, r1) for r0, r1 in zip(sec[:-1], sec[1:]) if (r0[0], r0[1]) != (r1[0], r1[1])]
    vr = bake_pair.section_v([r0 for r0, _ in segs] + [segs[-1][1]])
    vv = (V - v0) / s  # unfolded distance from the bevel's top edge
    along = (U - u0) / s - half
    k = np.clip(np.searchsorted(vr, vv, side="right") - 1, 0, len(segs) - 1)
    v_lo, v_hi = np.take(vr, k), np.take(vr, k + 1)
    f = np.clip((vv - v_lo) / (v_hi - v_lo), 0, 1)
    P0 = np.array([[a[0], a[1]] for a, _ in segs])
    P1 = np.array([[b[0], b[1]] for _, b in segs])
    N0 = np.array([a[2] for a, _ in segs])
    N1 = np.array([b[2] for _, b in segs])
    q = P0[k, 0] * (1 - f) + P1[k, 0] * f
    y = P0[k, 1] * (1 - f) + P1[k, 1] * f
    halflen = half + (q - ho)
    inside = (vv > margin_v / s) & (vv < vr[-1] - margin_v / s) & (np.abs(along) < halflen - margin_u / s)
    k, f, q, y = k[inside], f[inside][:, None], q[inside], y[inside]
    nl = N0[k] * (1 - f) + N1[k] * f
    nl /= np.linalg.norm(nl, axis=1, keepdims=True)
    nh = cast_section(q, y, nl, bake_pair.strip_section(ho, True))
    return inside, nl[:, :1] * o + nl[:, 1:] * up, nh[:, :1] * o + nh[:, 1:] * up, e


def check_sides(t, U, V, lay):
    """The side/bevel strips: the expected texel is HIGH's normal (its cross-section, ray
    cast along LOW's interpolated normal) in LOW's frame there: T = e (exact on this layout),
    N = LOW's normal interpolated linearly across each row of triangles, B = cross(N, T)."""
    n = t.shape[0]
    out = {}
    for name, o, e, half in bake_pair._sides():
        inside, N3, H3, e = strip_normals(name, U, V, 2.0 / n, 4.0 / n)
        B3 = np.cross(N3, e)
        exp = np.stack([H3 @ e, np.einsum("ij,ij->i", H3, B3), np.einsum("ij,ij->i", H3, N3)], -1)
        err = angle_deg(t[inside], exp)
        out["side" + name] = {"median": float(np.median(err)), "p99": float(np.percentile(err, 99)),
                              "max": float(err.max()), "texels": int(inside.sum())}
    return out


def check_map(path, size, convention, height_path=None, height_encoding=None, low_offset=0.0):
    img = read_png(path)
    maxv = 65535.0 if img.dtype == np.uint16 else 255.0
    t = img[..., :3].astype(np.float64) / maxv * 2 - 1
    if convention == "directx":
        t[..., 1] = -t[..., 1]
    n = img.shape[0]
    c = (np.arange(n) + 0.5) / n
    U, V = np.meshgrid(c, c, indexing="xy")
    lay = bake_pair.layout()
    res = {}
    for name in ("top_left", "top_right"):
        u0, v0, s, w, h = lay[name]
        m = 2.0 / n  # two texels inside the island's border
        inside = (U > u0 + m) & (U < u0 + w - m) & (V > v0 + m) & (V < v0 + h - m)
        x, z = bake_pair.uv_to_top_xz(U[inside], V[inside], name == "top_right")
        nw = bake_pair.high_normal(x, z)
        tx = -nw[:, 0] if name == "top_right" else nw[:, 0]
        exp = np.stack([tx, -nw[:, 2], nw[:, 1]], -1)
        got = t[inside]
        err = angle_deg(got, exp)
        flipped = angle_deg(got * np.array([-1, 1, 1]), exp)
        detail = np.linalg.norm(exp[:, :2], axis=-1) > math.sin(math.radians(2))
        res[name] = {"median": float(np.median(err)), "p99": float(np.percentile(err, 99)), "max": float(err.max()),
                     "detail_median": float(np.median(err[detail])) if detail.any() else float("nan"),
                     "detail_median_if_x_flipped": float(np.median(flipped[detail])) if detail.any() else float("nan"),
                     "texels": int(inside.sum())}
    # the height map (bake prints its encoding: distance = (texel - midlevel) * scale)
    if height_path and height_encoding and os.path.exists(height_path):
        scale, mid = height_encoding
        him = read_png(height_path)
        hv = him[..., 0].astype(np.float64) / (65535.0 if him.dtype == np.uint16 else 255.0)
        dist = (hv - mid) * scale
        for name in ("top_left", "top_right"):
            u0, v0, s, w, h = lay[name]
            m = 2.0 / n
            inside = (U > u0 + m) & (U < u0 + w - m) & (V > v0 + m) & (V < v0 + h - m)
            x, z = bake_pair.uv_to_top_xz(U[inside], V[inside], name == "top_right")
            err = np.abs(dist[inside] - (bake_pair.height(x, z) + low_offset))
            res[name]["height_abs_err_median"] = float(np.median(err))
            res[name]["height_abs_err_p99"] = float(np.percentile(err, 99))
    for name, side in check_sides(t, U, V, lay).items():
        res[name] = side
    # padding: texels in the gaps between islands (outside every island's box) that differ from
    # the flat (0,0,1) value, within 1..20 texels of an island box
    flat = np.linalg.norm(t - np.array([0, 0, 1.0]), axis=-1) < 0.02
    in_box = np.zeros((n, n), bool)
    for (u0, v0, s, w, h) in lay.values():
        in_box |= (U >= u0) & (U <= u0 + w) & (V >= v0) & (V <= v0 + h)
    res["gap_texels_not_flat"] = int((~in_box & ~flat).sum())
    res["gap_texels"] = int((~in_box).sum())
    return res


# ---------------------------------------------------------------------------------------------


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("--relief", required=True, help="the relief binary (with a bake subcommand for (b), (d))")
    ap.add_argument("--size", type=int, default=1024)
    ap.add_argument("--views", type=int, default=8)
    ap.add_argument("--width", type=int, default=320)
    ap.add_argument("--height", type=int, default=240)
    ap.add_argument("--spp", type=int, default=4)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--workdir", default=os.path.join(tempfile.gettempdir(), "relief_bake_roundtrip"))
    ap.add_argument("--high-triangles", type=int, default=1_000_000)
    ap.add_argument("--regen", action="store_true", help="rebuild the pair even when DIR has it")
    ap.add_argument("--low-offset", type=float, default=0.0, help="bake_pair.py --low-offset (a new pair when it differs)")
    ap.add_argument("--smooth-sides", action="store_true", help="bake_pair.py --smooth-sides (a new pair when it differs)")
    ap.add_argument("--bake-4k", dest="bake_4k", action="store_true", default=True)
    ap.add_argument("--no-bake-4k", dest="bake_4k", action="store_false")
    ap.add_argument("--compare-4k", action="store_true", help="also render and compare the 4096^2 bake")
    ap.add_argument("--no-previews", dest="previews", action="store_false", default=True)
    ap.add_argument("--bake-args", default="", help="extra arguments for relief bake (one string)")
    a = ap.parse_args(argv)
    d = a.workdir
    os.makedirs(d, exist_ok=True)
    log = open(os.path.join(d, "commands.log"), "w")
    try:
        return roundtrip(a, d, log)
    except CommandFailed as e:
        print(str(e), file=sys.stderr)
        print(f"(all commands and their output: {log.name})", file=sys.stderr)
        return 1


def roundtrip(a, d, log):
    high, low = os.path.join(d, "high.glb"), os.path.join(d, "low.glb")
    pj = os.path.join(d, "pair.json")
    stale = True
    if os.path.exists(high) and os.path.exists(low) and os.path.exists(pj):
        old = json.load(open(pj))
        stale = old.get("low_offset", 0.0) != a.low_offset or old.get("smooth_sides", False) != a.smooth_sides
    if a.regen or stale:
        _, out, _, _ = run([sys.executable, os.path.join(HERE, "bake_pair.py"), d, "--high-triangles", str(a.high_triangles),
                            "--low-offset", str(a.low_offset)] + (["--smooth-sides"] if a.smooth_sides else []), log)
        print(out.rstrip())
    else:
        print(f"reusing {high}, {low}")
    pair = json.load(open(pj))
    bake_pair.SMOOTH_SIDES = bool(pair.get("smooth_sides", False))
    print(f"HIGH {pair['high_triangles']} triangles, LOW {pair['low_triangles']} triangles; "
          f"--max-front {pair['max_front']} --max-back {pair['max_back']}")

    # --- bake
    _, out, err, rc = run([a.relief, "--help"], log, check=False)
    has_bake = rc == 0 and any(l.split()[:1] == ["bake"] for l in (out + err).splitlines())
    bake_times = {}
    bakes = {}
    height_enc = {}
    if not has_bake:
        print(f"\n{a.relief} has no `bake` subcommand: only (a), (c) and the ideal-map rows are measured.")
    else:
        sizes = [a.size] + ([4096] if a.bake_4k and a.size != 4096 else [])
        for size in sizes:
            tag = "" if size == a.size else "4k"
            out_png = os.path.join(d, f"baked{tag}.png")
            asset = os.path.join(d, f"low_baked{tag}.glb")
            cmd = [a.relief, "bake", high, low, "-o", out_png, "--maps", "normal,height", "--size", str(size),
                   "--max-front", str(pair["max_front"]), "--max-back", str(pair["max_back"]),
                   "--output-asset", asset, "--threads", str(a.threads), *shlex.split(a.bake_args)]
            dt, out, err, _ = run(cmd, log)
            bake_times[size] = dt
            mt = re.search(r"scale ([0-9.eE+-]+), midlevel ([0-9.eE+-]+)", out + err)
            if mt:
                height_enc[size] = (float(mt.group(1)), float(mt.group(2)))
            bakes[size] = (out_png, asset)
            print(f"\nbake {size}^2: {dt:.2f} s wall  ({shlex.join(cmd)})")
            for line in (out + err).strip().splitlines()[-12:]:
                print("   | " + line)

    r = Renderer(a, log)
    if r.mod:
        print(f"\nreading EXRs with {r.mod_path}")
    else:
        print("\nno relief Python module found: reading 8-bit PNG AOVs (~0.2 degree quantisation)")

    # --- the map alone
    map_checks = {}
    for size, (out_png, _) in bakes.items():
        nm = os.path.splitext(out_png)[0] + ".normal.png"
        if os.path.exists(nm):
            t0 = time.perf_counter()
            hp = os.path.splitext(out_png)[0] + ".height.png"
            map_checks[size] = check_map(nm, size, "opengl", hp, height_enc.get(size), a.low_offset)
    if map_checks:
        print("\nthe baked maps themselves, against HIGH's analytic normal in LOW's frame (top halves: the height "
              "field; strips: HIGH's cross-section ray cast along LOW's interpolated normal; 2-4 texels in from "
              "the borders) and its height h(x, z) (degrees; world units; 8-bit maps carry 0.32 degrees where flat):\n")
        print("| map | half | texels | median | 99th pct | max | median where tilted > 2° | same, x flipped | "
              "height: median abs error | 99th pct |")
        print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
        for size, mc in map_checks.items():
            for half in ("top_left", "top_right"):
                r_ = mc[half]
                print(f"| {size}² | {half}{' (mirrored)' if half == 'top_right' else ''} | {r_['texels']} | "
                      f"{r_['median']:.2f} | {r_['p99']:.2f} | {r_['max']:.2f} | {r_['detail_median']:.2f} | "
                      f"{r_['detail_median_if_x_flipped']:.2f} | {r_.get('height_abs_err_median', float('nan')):.2g} | "
                      f"{r_.get('height_abs_err_p99', float('nan')):.2g} |")
            for side in ("side+z", "side-z", "side+x", "side-x"):
                if side in mc:
                    r_ = mc[side]
                    print(f"| {size}² | {side} strip (bevel, side) | {r_['texels']} | {r_['median']:.2f} | {r_['p99']:.2f} | "
                          f"{r_['max']:.2f} | | | | |")
            print(f"| {size}² | gaps | {mc['gap_texels']} texels outside every island's box, "
                  f"{mc['gap_texels_not_flat']} of them not flat (padding that carries a tilted island edge) | | | | | | | |")

    # --- renders
    variants = [("c", "low", "(c) low.glb, no map", [], None),
                ("b", "low_baked", "(b) low_baked.glb (MikkTSpace, the file's tangents)", [], a.size),
                ("d", "low_baked_uvd", "(d) low_baked.glb, --tangents uv-derivative", ["--tangents", "uv-derivative"], a.size)]
    if a.compare_4k and 4096 in bakes and a.size != 4096:
        variants.append(("b4k", "low_baked4k", "(b) at 4096^2", [], 4096))
    vs = views(a.views, a.width / a.height)
    acc = {}  # key -> lists of (angles, seam angles)

    def add(key, view_idx, ang, seam, detail, region=None):
        e = acc.setdefault(key, {"all": [], "seam": [], "detail": [], "views": {}, "regions": {}})
        e["all"].append(ang)
        e["seam"].append(seam)
        e["detail"].append(detail)
        e["views"][view_idx] = stats(ang)
        if region is not None:
            for name, m in region.items():
                e["regions"].setdefault(name, []).append(m)

    for k, (eye, at, fov, elev, az) in enumerate(vs):
        hi = r.render(high, (eye, at, fov), os.path.join(d, f"high_v{k}"))
        hh = hit_mask(hi["normal"])
        lo_ref = None
        for key, stem, _, extra, size in variants:
            if key != "c" and size not in bakes:
                continue
            scene = low if key == "c" else bakes[size][1]
            lo = r.render(scene, (eye, at, fov), os.path.join(d, f"{stem}_v{k}"), extra)
            lh = hit_mask(lo["normal"])
            both = hh & lh
            seam = dilate(seam_pixels(lo), 3) & both
            ang = angle_deg(hi["normal"], lo["normal"])
            if key == "c":
                detail = both & (ang > 1.0)  # where HIGH differs from LOW's own normals by > 1 degree
                regions = pixel_regions(hi, lo, seam)
            add(key, k, ang[both], ang[seam], ang[detail & both], {n: ang[both & m] for n, m in regions.items()})
            error_image(os.path.join(d, f"err_{stem}_v{k}.png"), np.where(both, ang, 0), both, hh ^ lh)
            if key == "b":
                lo_b = lo
            if key == "c":
                lo_ref = lo
        # ideal map rows (from LOW's uv, which is the same in every LOW variant)
        core = seam_pixels(lo_ref)
        ideal, defined = ideal_normals(lo_ref, core, hi)
        m = defined & hh
        seam = dilate(core, 3) & m
        ang = angle_deg(hi["normal"], ideal)
        add("ideal", k, ang[m], ang[seam], ang[m & detail], {n: ang[m & r] for n, r in regions.items()})
        error_image(os.path.join(d, f"err_ideal_v{k}.png"), np.where(m, ang, 0), m, np.zeros_like(m))
        if "b" in acc and k in acc["b"]["views"]:
            mb = defined & hit_mask(lo_b["normal"])
            ang = angle_deg(lo_b["normal"], ideal)
            add("b_vs_ideal", k, ang[mb], ang[dilate(core, 3) & mb], ang[mb & detail], {n: ang[mb & r] for n, r in regions.items()})
            error_image(os.path.join(d, f"err_baked_vs_ideal_v{k}.png"), np.where(mb, ang, 0), mb, np.zeros_like(mb))
        print(f"view {k}: elevation {elev}, azimuth {az:.1f}, eye ({eye[0]:.2f}, {eye[1]:.2f}, {eye[2]:.2f}): "
              f"{int(hh.sum())} HIGH pixels, {int(dilate(core, 3).sum())} seam-band pixels")

    # --- report
    def fmt(x, goal=None):
        if x != x:
            return "-"
        s = f"{x:.2f}"
        if goal is not None:
            s += " ✓" if x <= goal else " ✗"
        return s

    rows = [(key, label) for key, _, label, _, size in variants if key in acc]
    rows += [("ideal", "ideal map (HIGH's exact normal at LOW's point): the parallax + filtering floor"),
             ("b_vs_ideal", "(b) against the ideal map instead of HIGH (parallax removed)")]
    print(f"\n## relief bake round trip: {a.views} views, {a.width}x{a.height}, {a.spp} spp, map {a.size}^2\n")
    print("| LOW variant vs HIGH: angle between shading normals, degrees | pixels | median (goal ≤ 0.5) | "
          "99th pct (goal ≤ 3) | seam pixels | seam 99th pct (goal ≤ 3) | detail pixels | detail median | detail 99th pct |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    summary = {}
    for key, label in rows:
        if key not in acc:
            continue
        allv = np.concatenate(acc[key]["all"])
        seamv = np.concatenate(acc[key]["seam"])
        detv = np.concatenate(acc[key]["detail"])
        med, p99 = stats(allv)
        _, sp99 = stats(seamv)
        dmed, dp99 = stats(detv)
        goal = key in ("b", "b4k")
        summary[key] = {"pixels": int(allv.size), "median": med, "p99": p99, "seam_pixels": int(seamv.size), "seam_p99": sp99,
                        "detail_pixels": int(detv.size), "detail_median": dmed, "detail_p99": dp99,
                        "per_view": acc[key]["views"]}
        print(f"| {label} | {allv.size} | {fmt(med, 0.5 if goal else None)} | {fmt(p99, 3 if goal else None)} | "
              f"{seamv.size} | {fmt(sp99, 3 if goal else None)} | {detv.size} | {fmt(dmed)} | {fmt(dp99)} |")
    if "b" in acc and "d" in acc and all(np.array_equal(x, y) for x, y in zip(acc["b"]["all"], acc["d"]["all"])):
        print("\n(d) equals (b) pixel for pixel: every LOW tangent here is an exact axis direction (flat faces, "
              "affine islands), which MikkTSpace and per-triangle UV derivatives give alike, so this pair cannot "
              "tell the two bases apart.")
    print("\n'detail' pixels: where HIGH's normal and LOW's own (c) differ by more than 1 degree, i.e. where the map "
          "has work to do; the ideal rows cover fully covered pixels away from seams and creases.")
    print("\nwhere the errors are (pixels, 99th pct):\n")
    rnames = ["top", "sides + bevels", "seam band", "silhouette"]
    print("| variant | " + " | ".join(rnames) + " |")
    print("| --- |" + " --- |" * len(rnames))
    for key, label in rows:
        if key in acc and acc[key]["regions"]:
            cells = []
            for rn in rnames:
                v = np.concatenate(acc[key]["regions"].get(rn, [np.zeros(0)]))
                cells.append(f"{v.size}: {fmt(stats(v)[1])}")
                summary[key].setdefault("regions", {})[rn] = {"pixels": int(v.size), "p99": stats(v)[1]}
            print(f"| {key} | " + " | ".join(cells) + " |")
    print("\nper view (median / 99th pct):\n")
    print("| view | elevation | " + " | ".join(k for k, _ in rows if k in acc) + " |")
    print("| --- | --- |" + " --- |" * len([k for k, _ in rows if k in acc]))
    for k, v in enumerate(vs):
        cells = []
        for key, _ in rows:
            if key in acc:
                med, p99 = acc[key]["views"].get(k, (float("nan"), float("nan")))
                cells.append(f"{fmt(med)} / {fmt(p99)}")
        print(f"| {k} | {v[3]} | " + " | ".join(cells) + " |")
    if bake_times:
        print("\n| bake (--threads %d) | wall s | goal |" % a.threads)
        print("| --- | --- | --- |")
        for size, t in bake_times.items():
            goal = f"≤ {GOALS['bake_1024_s']:.0f} s " + ("✓" if t <= GOALS["bake_1024_s"] else "✗") if size == 1024 else ""
            print(f"| {size}² | {t:.2f} | {goal} |")
    print("\nrender seconds (all views): " + ", ".join(f"{k} {v:.1f}" for k, v in r.seconds.items()))

    # --- previews: a grazing directional light (20 degrees up, from the view's left) and a dim sky
    if a.previews:
        eye, at, fov, _, az = vs[0]
        azl = math.radians(az + 70.0)
        el = math.radians(20.0)
        light_dir = -np.array([math.cos(el) * math.sin(azl), math.sin(el), math.cos(el) * math.cos(azl)])
        pv = [("high", high, [])] + ([("low_baked", bakes[a.size][1], []),
                                      ("low_baked_flip", bakes[a.size][1], ["--shading-normals", "flip"])]
                                     if a.size in bakes else []) + [("low", low, [])]
        for name, scene, extra in pv:
            lit = os.path.join(d, f"preview_{name}_scene.glb")
            glb_with_light(scene, lit, light_dir)
            cmd = [a.relief, "render", lit, "--look-from", ",".join(f"{v:.6f}" for v in eye), "--look-at",
                   ",".join(f"{v:.6f}" for v in at), "--fov", str(fov), "--width", "640", "--height", "480",
                   "--spp", "16", "--aov", "normal", "-o", os.path.join(d, f"preview_{name}.png"), "-q",
                   "--env", "0.15,0.17,0.2", "--threads", str(a.threads), *extra]
            run(cmd, log)
        print(f"previews: {d}/preview_*.png (+ .normal.png); error images: {d}/err_*.png")
    with open(os.path.join(d, "roundtrip.json"), "w") as f:
        json.dump({"summary": summary, "bake_seconds": {str(k): v for k, v in bake_times.items()}, "map_checks": map_checks,
                   "settings": vars(a)}, f, indent=1, default=str)
    return 0


if __name__ == "__main__":
    sys.exit(main())
