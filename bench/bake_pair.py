#!/usr/bin/python3
"""The benchmark pair for `relief bake`: a sculpted HIGH panel and its LOW stand-in.

    /usr/bin/python3 bench/bake_pair.py OUTDIR [--high-triangles 1000000] [--smooth-sides]
        [--low-offset 0]

writes OUTDIR/high.glb and OUTDIR/low.glb (glTF 2.0, one mesh, one material, identity node, Y up),
OUTDIR/pair.json, and prints the triangle counts and the suggested --max-front/--max-back.

The object is a bevelled panel: a slab 2.0 x 1.4 (x by z), 0.2 thick (y from 0 to 0.2), whose top
edges carry a 45-degree chamfer of 0.04. Both meshes have exactly that outline (the same planes).

HIGH (about --high-triangles triangles, nearly all on the top face): the top is a height field
y = T + h(x, z) carrying 11 dome bolts (one straddling the mirror seam at x = 0), four hexagonal
bolt heads on a raised plate with a smoothstep rim, a straight groove across the seam, a diagonal
one and a ring groove, all with C1 profiles (cosine / smoothstep). h is zero within 0.06 of the
top face's rim, so the top meets the bevels flat. Vertex normals come from h's gradient (central
differences of the analytic function, step 1e-6). Bevels, sides and bottom are flat, all edges
sharp (hard).

The detail is deliberately gentle (tilts of at most 7.2 degrees, h from -0.002 to +0.0055): the
round trip compares normals rendered at the same pixel on LOW (flat + map) and on HIGH (real
relief), and the two surfaces differ by the height h, so a view at elevation e sees HIGH's point
displaced by h / tan(e) from LOW's. For a cosine bump of height H and radius r that parallax alone
costs about (H/r)^2 * pi^2 / (2 tan e) radians at its peak: ~16 degrees for H/r = 0.2 at e = 35
degrees, ~2 degrees for the H/r = 0.08 used here at e = 40. bake_roundtrip.py measures this floor
(its "ideal map" row).

LOW (3818 triangles): the same slab without the detail, top at y = T, so that it lies on HIGH
everywhere but under the detail (coincident surfaces: rays start on HIGH there). UV islands, laid
out without overlap in [0,1]^2 with gaps of >= 16 texels at 1024^2:
  - the top face split at x = 0 into two halves; the right half's UVs are the left's mirrored in u
    (u decreases with x there), placed in their own region, so MikkTSpace's sign is -1 there
    (+1 everywhere else);
  - one island per side: the side rectangle unfolded together with its bevel trapezoid (mitred
    ends), hard-shaded along the bevel/side edge (split normals, shared UVs);
  - the bottom, at a lower texel density.
The top/bevel edges and the vertical corners are hard too, and UV seams. --smooth-sides shades
LOW's bevel/side edges smooth instead (HIGH's stay sharp): the map then has to correct up to 22.5
degrees there and steps by 45 degrees at the edge, a step no filtered texture lookup reproduces at
pixel scale, so the round trip's figures on the strips then measure texture filtering more than
the bake. --low-offset D moves every LOW face D inward (no coincident surfaces; but the creases
move by a fraction of a pixel, which the round trip sees at every crease pixel).

Every island maps affinely and every LOW tangent is an exact axis direction, so MikkTSpace and
per-triangle UV-derivative tangents coincide on this pair.

The module is also imported by bake_roundtrip.py: `islands()` gives each LOW face's UV polygon,
`uv_to_top_xz` maps the top halves' UVs back to the panel, `strip_section` the strips' profiles,
`high_normal(x, z)` and `height(x, z)` HIGH's analytic top.
"""
import argparse
import json
import math
import os
import struct
import sys

import numpy as np

# ---------------------------------------------------------------------------------------------
# Dimensions
W, D = 1.0, 0.7  # half extents in x and z
T = 0.2  # thickness: y in [0, T]
B = 0.04  # chamfer (45 degrees) on the top edges
TW, TD = W - B, D - B  # half extents of the top face
ATLAS_GAP_TEXELS_AT_1024 = 16
SMOOTH_SIDES = False  # --smooth-sides: LOW shades its bevel/side edges smooth (HIGH's stay sharp)

# ---------------------------------------------------------------------------------------------
# The height field of HIGH's top face (world units; x, z float64 arrays)


def smoothstep(e0, e1, x):
    t = np.clip((x - e0) / (e1 - e0), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def cos_bump(d, a):
    """1 at d = 0, 0 at d >= a, cosine in between (C1)."""
    t = np.clip(d / a, 0.0, 1.0)
    return 0.5 * (1.0 + np.cos(np.pi * t))


# Feature list. Heights are kept at <= 0.1 of the feature's half-width (see the module docstring).
DOME_R, DOME_H = 0.06, 0.0048
HEX_R, HEX_H = 0.05, 0.003  # inradius; flat top inside 0.25 r, smoothstep down to 0 at r
HEX_FLAT = 0.25
PLATE = dict(cx=0.0, cz=0.0, hx=0.42, hz=0.26, rc=0.10, ramp=0.08, h=0.0025)
GROOVE_A, GROOVE_D = 0.03, 0.002  # half-width, depth
DOMES = [(x, z) for z in (-0.50, 0.50) for x in (-0.75, -0.375, 0.0, 0.375, 0.75)] + [(0.68, -0.05)]
HEXES = [(-0.28, -0.13, 0.0), (0.28, -0.13, 10.0), (-0.28, 0.13, 20.0), (0.28, 0.13, 30.0)]  # on the plate
GROOVES = [((-0.85, 0.36), (0.85, 0.36)),  # crosses the mirror seam at x = 0
           ((-0.80, -0.25), (-0.55, 0.25))]  # diagonal
RINGS = [(0.68, -0.05, 0.12)]  # centre, radius (groove half-width GROOVE_A * 0.85)


def height(x, z):
    x = np.asarray(x, np.float64)
    z = np.asarray(z, np.float64)
    h = np.zeros(np.broadcast(x, z).shape)
    # raised plate: rounded rectangle, full height where its SDF < -ramp, 0 at the outline
    p = PLATE
    qx = np.abs(x - p["cx"]) - (p["hx"] - p["rc"])
    qz = np.abs(z - p["cz"]) - (p["hz"] - p["rc"])
    sd = np.hypot(np.maximum(qx, 0), np.maximum(qz, 0)) + np.minimum(np.maximum(qx, qz), 0) - p["rc"]
    h += p["h"] * (1.0 - smoothstep(-p["ramp"], 0.0, sd))
    for cx, cz in DOMES:
        h += DOME_H * cos_bump(np.hypot(x - cx, z - cz), DOME_R)
    for cx, cz, ang in HEXES:
        dx, dz = x - cx, z - cz
        dh = np.zeros_like(h)
        for k in range(3):
            a = math.radians(ang + 60.0 * k)
            dh = np.maximum(dh, np.abs(dx * math.cos(a) + dz * math.sin(a)))
        h += HEX_H * (1.0 - smoothstep(HEX_FLAT * HEX_R, HEX_R, dh))
    for (ax, az), (bx, bz) in GROOVES:
        ex, ez = bx - ax, bz - az
        t = np.clip(((x - ax) * ex + (z - az) * ez) / (ex * ex + ez * ez), 0.0, 1.0)
        d = np.hypot(x - (ax + t * ex), z - (az + t * ez))
        h -= GROOVE_D * cos_bump(d, GROOVE_A)
    for cx, cz, r in RINGS:
        d = np.abs(np.hypot(x - cx, z - cz) - r)
        h -= GROOVE_D * cos_bump(d, 0.85 * GROOVE_A)
    return h


def high_normal(x, z, eps=1e-6):
    """Unit normal of HIGH's top (y = T + h) at world (x, z): (-dh/dx, 1, -dh/dz) normalised."""
    x = np.asarray(x, np.float64)
    z = np.asarray(z, np.float64)
    hx = (height(x + eps, z) - height(x - eps, z)) / (2 * eps)
    hz = (height(x, z + eps) - height(x, z - eps)) / (2 * eps)
    n = np.stack([-hx, np.ones_like(hx), -hz], axis=-1)
    return n / np.linalg.norm(n, axis=-1, keepdims=True)


# ---------------------------------------------------------------------------------------------
# UV layout of LOW (HIGH reuses it; nothing reads HIGH's UVs)

SQ2 = math.sqrt(2.0)


def strip_section(ho, high):
    """A side/bevel strip in cross-section, from the bevel's top edge down to the bottom edge:
    rows (q = outward coordinate, y, normal as (outward, up)); a row repeated with another normal
    is a hard edge. Both meshes have the same sharp profile; LOW with SMOOTH_SIDES shades the
    bevel/side edge smooth (one averaged normal there), otherwise hard like HIGH."""
    nb = np.array([1.0, 1.0]) / SQ2
    o2 = np.array([1.0, 0.0])
    top, edge, bot = (ho - B, T), (ho, T - B), (ho, 0.0)
    if high or not SMOOTH_SIDES:
        return [(*top, nb), (*edge, nb), (*edge, o2), (*bot, o2)]
    nmid = (nb + o2) / np.linalg.norm(nb + o2)
    return [(*top, nb), (*edge, nmid), (*bot, o2)]


def section_v(sec):
    """Unfolded distance of each row from the first."""
    v = [0.0]
    for r0, r1 in zip(sec[:-1], sec[1:]):
        v.append(v[-1] + math.hypot(r1[0] - r0[0], r1[1] - r0[1]))
    return v


STRIP_H = (T - B) + B * SQ2  # unfolded height of bevel + side


def _sides():
    """The four side/bevel strips: outward normal o, along-edge unit e (so that the strip's UV
    frame has the same orientation as the top's), and half-length of the side's bottom edge."""
    out = []
    for name, o, half in (("+z", (0, 0, 1), W), ("-z", (0, 0, -1), W), ("+x", (1, 0, 0), D), ("-x", (-1, 0, 0), D)):
        o = np.array(o, np.float64)
        e = np.cross(np.array([0.0, 1.0, 0.0]), o)  # cross(e, up) = o
        out.append((name, o, e, half))
    return out


def layout():
    """Island origins and scales in [0,1]^2: dict name -> (u0, v0, scale, width_uv, height_uv)."""
    g = ATLAS_GAP_TEXELS_AT_1024 / 1024.0
    s_top, s_side, s_bot = 0.42, 0.38, 0.11
    th, tw = 2 * TD * s_top, TW * s_top  # each top half is TW wide, 2 TD deep
    sh = STRIP_H * s_side
    lay = {}
    # top halves side by side at v in [g, g + th]
    lay["top_left"] = (g, g, s_top, tw, th)
    lay["top_right"] = (2 * g + tw, g, s_top, tw, th)
    v = 2 * g + th
    lay["side+z"] = (g, v, s_side, 2 * W * s_side, sh)
    v += g + sh
    lay["side-z"] = (g, v, s_side, 2 * W * s_side, sh)
    v += g + sh
    lay["side+x"] = (g, v, s_side, 2 * D * s_side, sh)
    lay["bottom"] = (2 * g + 2 * D * s_side, v, s_bot, 2 * W * s_bot, 2 * D * s_bot)
    v += g + sh
    lay["side-x"] = (g, v, s_side, 2 * D * s_side, sh)
    v += sh
    # checks: inside [0,1]^2 with the gap to the border, no overlaps (pairwise boxes with gap)
    boxes = list(lay.items())
    for n, (u0, v0, s, w, h) in boxes:
        assert u0 >= g - 1e-9 and v0 >= g - 1e-9 and u0 + w <= 1 - g + 1e-9 and v0 + h <= 1 - g + 1e-9, (n, u0, v0, w, h)
    for i in range(len(boxes)):
        for j in range(i + 1, len(boxes)):
            (_, (a0, b0, _, aw, ah)), (_, (c0, d0, _, cw, ch)) = boxes[i], boxes[j]
            sep = a0 + aw + g <= c0 + 1e-9 or c0 + cw + g <= a0 + 1e-9 or b0 + ah + g <= d0 + 1e-9 or d0 + ch + g <= b0 + 1e-9
            assert sep, (boxes[i][0], boxes[j][0])
    return lay


def top_uv(x, z, right):
    """LOW's UV on the top face; the right half (x >= 0) mirrors the left in u."""
    lay = layout()
    u0, v0, s, _, _ = lay["top_right" if right else "top_left"]
    xx = (TW - x) if right else (x + TW)
    return u0 + xx * s, v0 + (z + TD) * s


def islands():
    """Every LOW face as a convex UV polygon with what HIGH's normal is there, for the round
    trip's 'ideal map' reference and seam finding: list of dicts {name, island (the UV island the
    face belongs to), uv: (k,2) array, kind: 'top_left' |
    'top_right' | 'flat', normal (flat faces)}."""
    lay = layout()
    out = []
    for name in ("top_left", "top_right"):
        u0, v0, _, w, h = lay[name]
        out.append(dict(name=name, island=name, kind=name, uv=np.array([[u0, v0], [u0 + w, v0], [u0 + w, v0 + h], [u0, v0 + h]])))
    for name, o, e, half in _sides():
        u0, v0, s, w, h = lay["side" + name]
        # v grows from the bevel's top edge (v0) to the side's bottom edge (v0 + h); each row's
        # half-length follows the mitre with the neighbouring strip
        ho = half_other(name)
        rows = [(ho - B, T), (ho, T - B), (ho, 0.0)]  # bevel top edge, bevel/side edge, bottom edge
        vr = [v0 + x * s for x in section_v(rows)]
        hl = [half + (q - ho) for q, _ in rows]
        normals = [(o + np.array([0, 1.0, 0])) / SQ2, o]
        for k, face in enumerate(("bevel", "side")):
            out.append(dict(name=face + name, island="side" + name, kind="flat", normal=normals[k],
                            uv=np.array([[u0 + (half - hl[k]) * s, vr[k]], [u0 + (half + hl[k]) * s, vr[k]],
                                         [u0 + (half + hl[k + 1]) * s, vr[k + 1]], [u0 + (half - hl[k + 1]) * s, vr[k + 1]]])))
    u0, v0, _, w, h = lay["bottom"]
    out.append(dict(name="bottom", island="bottom", kind="flat", normal=np.array([0, -1.0, 0]),
                    uv=np.array([[u0, v0], [u0 + w, v0], [u0 + w, v0 + h], [u0, v0 + h]])))
    return out


def uv_to_top_xz(u, v, right):
    u0, v0, s, _, _ = layout()["top_right" if right else "top_left"]
    xx = (u - u0) / s
    x = (TW - xx) if right else (xx - TW)
    return x, (v - v0) / s - TD


# ---------------------------------------------------------------------------------------------
# Mesh building


class Mesh:
    def __init__(self):
        self.p, self.n, self.uv, self.tri = [], [], [], []
        self.count = 0

    def add(self, p, n, uv, tri):
        self.p.append(np.asarray(p, np.float64).reshape(-1, 3))
        self.n.append(np.asarray(n, np.float64).reshape(-1, 3))
        self.uv.append(np.asarray(uv, np.float64).reshape(-1, 2))
        self.tri.append(np.asarray(tri, np.int64).reshape(-1, 3) + self.count)
        self.count += self.p[-1].shape[0]

    def arrays(self):
        p = np.concatenate(self.p)
        n = np.concatenate(self.n)
        n /= np.linalg.norm(n, axis=1, keepdims=True)
        uv = np.concatenate(self.uv)
        tri = np.concatenate(self.tri)
        # counter-clockwise seen from outside: orient each triangle by its vertices' normals
        a, b, c = p[tri[:, 0]], p[tri[:, 1]], p[tri[:, 2]]
        fn = np.cross(b - a, c - a)
        flip = np.einsum("ij,ij->i", fn, n[tri].sum(axis=1)) < 0
        tri[flip] = tri[flip][:, [0, 2, 1]]
        return p.astype(np.float32), n.astype(np.float32), uv.astype(np.float32), tri.astype(np.uint32)


def grid_tris(nu, nv):
    """Triangles of an (nu+1) x (nv+1) vertex grid, index = j * (nu+1) + i."""
    i, j = np.meshgrid(np.arange(nu), np.arange(nv), indexing="xy")
    a = (j * (nu + 1) + i).ravel()
    b, c, d = a + 1, a + nu + 1, a + nu + 2
    return np.concatenate([np.stack([a, b, d], 1), np.stack([a, d, c], 1)])


def build(high, nxh, nz):
    """The panel with nxh cells across each top half and nz cells in depth; high adds the
    relief."""
    m = Mesh()
    up = np.array([0.0, 1.0, 0.0])
    # --- top, two halves (HIGH's seam vertices get identical analytic normals)
    for right in (False, True):
        xs = np.linspace(0.0, TW, nxh + 1) if right else np.linspace(-TW, 0.0, nxh + 1)
        zs = np.linspace(-TD, TD, nz + 1)
        X, Z = np.meshgrid(xs, zs, indexing="xy")
        X, Z = X.ravel(), Z.ravel()
        if high:
            Y = T + height(X, Z)
            N = high_normal(X, Z)
        else:
            Y = np.full_like(X, T)
            N = np.tile(up, (X.size, 1))
        U, V = top_uv(X, Z, right)
        m.add(np.stack([X, Y, Z], 1), N, np.stack([U, V], 1), grid_tris(nxh, nz))
    # --- sides with their bevels: one strip each (bevel top edge, bevel/side edge, bottom edge;
    #     the bevel/side edge's row twice where it is hard)
    lay = layout()
    for name, o, e, half in _sides():
        nseg = 2 * nxh if name in ("+z", "-z") else nz
        t = np.linspace(-1.0, 1.0, nseg + 1)
        ho = half_other(name)
        u0, v0, s, w, h = lay["side" + name]
        sec = strip_section(ho, high)
        vr = section_v(sec)
        piece = []
        for k, ((q, y, n2), vk) in enumerate(zip(sec, vr)):
            hl = half + (q - ho)  # the mitre with the neighbouring strip
            piece.append((o * q + up * y + np.outer(t * hl, e), np.tile(n2[0] * o + n2[1] * up, (nseg + 1, 1)),
                          np.stack([u0 + (t * hl + half) * s, np.full_like(t, v0 + vk * s)], 1)))
            hard = k + 1 < len(sec) and sec[k + 1][:2] == (q, y)
            if hard or k + 1 == len(sec):  # close the piece: a hard edge gets its own vertices
                m.add(np.concatenate([p for p, _, _ in piece]), np.concatenate([n for _, n, _ in piece]),
                      np.concatenate([uv for _, _, uv in piece]), grid_tris(nseg, len(piece) - 1))
                piece = []
    # --- bottom: one quad
    u0, v0, s, w, h = lay["bottom"]
    p = np.array([[-W, 0, -D], [W, 0, -D], [-W, 0, D], [W, 0, D]], np.float64)
    # u decreases with x: seen from below that keeps the top's orientation (MikkTSpace sign +1)
    uv = np.array([[u0 + w, v0], [u0, v0], [u0 + w, v0 + h], [u0, v0 + h]])
    m.add(p, np.tile(-up, (4, 1)), uv, grid_tris(1, 1))
    return m.arrays()


def shrink(p, tri, d):
    """Moves LOW's vertices inward so that every face moves by d along its normal: per vertex
    position, the least-norm move that shifts each distinct plane of the triangles around it by
    -d (faces stay parallel; edges and corners follow)."""
    if d == 0:
        return p
    a, b, c = p[tri[:, 0]], p[tri[:, 1]], p[tri[:, 2]]
    fn = np.cross(b - a, c - a)
    fn /= np.linalg.norm(fn, axis=1, keepdims=True)
    key = [tuple(k) for k in np.round(p, 6)]
    planes = {}
    for f in range(tri.shape[0]):
        for v in tri[f]:
            planes.setdefault(key[v], set()).add(tuple(np.round(fn[f], 5)))
    out = p.copy()
    for i in range(p.shape[0]):
        A = np.array(sorted(planes[key[i]]))
        out[i] = p[i] + np.linalg.lstsq(A, np.full(len(A), -d), rcond=None)[0]
    return out


def half_other(name):
    """Distance from the centre to the side's plane."""
    return W if name in ("+x", "-x") else D


# ---------------------------------------------------------------------------------------------
# glTF 2.0 binary writer


def write_glb(path, pos, nrm, uv, tri, name):
    blobs, views, accessors = [], [], []
    offset = 0

    def add(arr, target, comp, typ, minmax=False):
        nonlocal offset
        data = np.ascontiguousarray(arr).tobytes()
        pad = (-len(data)) % 4
        views.append({"buffer": 0, "byteOffset": offset, "byteLength": len(data), "target": target})
        blobs.append(data + b"\0" * pad)
        offset += len(data) + pad
        acc = {"bufferView": len(views) - 1, "componentType": comp, "count": int(arr.shape[0]), "type": typ}
        if minmax:
            acc["min"] = [float(v) for v in arr.min(axis=0)]
            acc["max"] = [float(v) for v in arr.max(axis=0)]
        accessors.append(acc)
        return len(accessors) - 1

    ip = add(pos, 34962, 5126, "VEC3", True)
    inn = add(nrm, 34962, 5126, "VEC3")
    iuv = add(uv, 34962, 5126, "VEC2")
    iix = add(tri.reshape(-1), 34963, 5125, "SCALAR")
    doc = {
        "asset": {"version": "2.0", "generator": "relief bench/bake_pair.py"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0, "name": name}],
        "meshes": [{"name": name, "primitives": [{"attributes": {"POSITION": ip, "NORMAL": inn, "TEXCOORD_0": iuv},
                                                   "indices": iix, "material": 0, "mode": 4}]}],
        "materials": [{"name": "panel", "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.8, 0.8, 1.0],
                                                                  "metallicFactor": 0.0, "roughnessFactor": 0.35}}],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": offset}],
    }
    js = json.dumps(doc, separators=(",", ":")).encode()
    js += b" " * ((-len(js)) % 4)
    binary = b"".join(blobs)
    total = 12 + 8 + len(js) + 8 + len(binary)
    tmp = path + ".tmp"
    with open(tmp, "wb") as f:
        f.write(struct.pack("<4sII", b"glTF", 2, total))
        f.write(struct.pack("<I4s", len(js), b"JSON") + js)
        f.write(struct.pack("<I4s", len(binary), b"BIN\0") + binary)
    os.replace(tmp, path)


# ---------------------------------------------------------------------------------------------


def suggested_distances(low_offset=0.0):
    """max-front / max-back: twice the relief's highest point above LOW and deepest below, at
    least 0.005 (rays run along LOW's normal; with no offset HIGH and LOW coincide on the flat parts,
    with an offset HIGH's flat parts are low_offset in front of LOW)."""
    xs = np.linspace(-TW, TW, 1921)
    zs = np.linspace(-TD, TD, 1321)
    X, Z = np.meshgrid(xs, zs)
    h = height(X, Z) + low_offset
    hmax, hmin = float(h.max()), float(h.min())
    return max(0.005, round(2 * hmax, 4)), max(0.005, round(-2 * hmin, 4)), hmax, hmin


def grid_for(n_tris):
    """nxh, nz for about n_tris HIGH triangles, cells roughly square."""
    aspect = TW / (2 * TD)  # nxh / nz for square cells
    rows = 2  # rows of triangles of each side strip
    nz = max(2, int(math.sqrt(max(n_tris, 100) / (4 * aspect))))
    for _ in range(20):  # top: 2 (2 nxh) nz; strips: 2 rows (2 (2 nxh) + 2 nz); bottom: 2
        nxh = max(1, int(round(aspect * nz)))
        total = 4 * nxh * nz + 2 * rows * (4 * nxh + 2 * nz) + 2
        nz = max(2, int(nz * math.sqrt(n_tris / total)))
    return max(1, int(round(aspect * nz))), nz


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("outdir")
    ap.add_argument("--high-triangles", type=int, default=1_000_000)
    ap.add_argument("--low-cells", type=int, default=24, help="LOW's cells across each top half (default 24)")
    ap.add_argument("--smooth-sides", action="store_true",
                    help="LOW shades the bevel/side edges smooth (HIGH's are sharp): the map then steps by 45 degrees "
                         "there, which no filtered lookup reproduces at pixel scale")
    ap.add_argument("--low-offset", type=float, default=0.0,
                    help="move LOW's faces this far inside HIGH's (default 0: LOW lies on HIGH's flat parts, "
                         "coincident surfaces, the hard case for a ray caster)")
    a = ap.parse_args(argv)
    global SMOOTH_SIDES
    SMOOTH_SIDES = a.smooth_sides
    os.makedirs(a.outdir, exist_ok=True)
    nxh, nz = grid_for(a.high_triangles)
    hp, hn, huv, ht = build(True, nxh, nz)
    write_glb(os.path.join(a.outdir, "high.glb"), hp, hn, huv, ht, "panel_high")
    lnz = max(2, int(round(a.low_cells * 2 * TD / TW)))
    lp, ln, luv, lt = build(False, a.low_cells, lnz)
    lp = shrink(lp.astype(np.float64), lt, a.low_offset).astype(np.float32)
    write_glb(os.path.join(a.outdir, "low.glb"), lp, ln, luv, lt, "panel_low")
    front, back, hmax, hmin = suggested_distances(a.low_offset)
    cell = TW / nxh
    print(f"high.glb: {ht.shape[0]} triangles, {hp.shape[0]} vertices (top grid {2 * nxh} x {nz}, cell {cell:.5f})")
    print(f"low.glb: {lt.shape[0]} triangles, {lp.shape[0]} vertices, {len(islands())} faces in 6 UV islands + "
          f"the mirrored top half")
    print(f"relief above LOW: {hmax:.4f}, below: {-hmin:.4f} (world units)")
    print(f"suggested: --max-front {front} --max-back {back}")
    with open(os.path.join(a.outdir, "pair.json"), "w") as f:
        json.dump({"high_triangles": int(ht.shape[0]), "low_triangles": int(lt.shape[0]), "max_front": front,
                   "max_back": back, "high_grid": [2 * nxh, nz], "low_cells": a.low_cells,
                   "low_offset": a.low_offset, "smooth_sides": a.smooth_sides}, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
