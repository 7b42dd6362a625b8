#!/usr/bin/env python3
"""relief bake on a curved pair, where the tangent basis matters.

bake_roundtrip.py's panel has flat, axis-aligned faces, on which MikkTSpace and per-triangle UV
derivatives give the same tangents, so its "(d) another tangent basis" row cannot differ from the
bake. Here LOW is a coarse UV sphere (32 x 16) and HIGH a finely tessellated bumpy sphere (768 x 384,
radius 1 + 0.006 sin(8 phi) sin^2(6 theta)): LOW's MikkTSpace tangents are smooth across faces and
the UV-derivative ones are faceted, so a map baked in one basis and rendered in the other is off.

usage: bake_curved_pair.py --relief build/relief [--workdir DIR] [--size 1024] [--views 4]
Prints the angle between HIGH's and LOW's shading normals (median, 99th percentile) for: the baked
asset, the same asset rendered with --tangents uv-derivative, and LOW without a map.
"""
import argparse
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bake_roundtrip import angle_deg, find_relief_module, hit_mask, run, stats  # noqa: E402


def write_sphere(path, nu, nv, bump):
    def point(th, ph):
        r = 1 + bump * math.sin(8 * ph) * math.sin(6 * th) ** 2
        return np.array([r * math.sin(th) * math.cos(ph), r * math.cos(th), r * math.sin(th) * math.sin(ph)])

    with open(path, "w") as o:
        for j in range(nv + 1):
            for i in range(nu + 1):
                o.write("v %.9g %.9g %.9g\n" % tuple(point(math.pi * j / nv, 2 * math.pi * i / nu)))
        for j in range(nv + 1):
            for i in range(nu + 1):
                o.write("vt %.9g %.9g\n" % (i / nu, 1 - j / nv))
        for j in range(nv + 1):
            for i in range(nu + 1):
                th, ph, e = math.pi * j / nv, 2 * math.pi * i / nu, 1e-4
                if j in (0, nv):
                    n = np.array([0.0, 1.0 if j == 0 else -1.0, 0.0])
                else:
                    n = np.cross(point(th + e, ph) - point(th - e, ph), point(th, ph + e) - point(th, ph - e))
                    n /= np.linalg.norm(n)
                    if n @ point(th, ph) < 0:
                        n = -n
                o.write("vn %.9g %.9g %.9g\n" % tuple(n))
        idx = lambda i, j: j * (nu + 1) + i + 1  # noqa: E731
        for j in range(nv):
            for i in range(nu):
                a, b, c, d = idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1)
                tris = ([(a, d, c)] if j < nv else []) + ([(a, c, b)] if j < nv - 1 else [])
                for t in tris:  # the pole rows keep only their non-degenerate triangle
                    o.write("f " + " ".join("%d/%d/%d" % (k, k, k) for k in t) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--relief", required=True)
    ap.add_argument("--workdir", default="bake_curved")
    ap.add_argument("--size", type=int, default=1024)
    ap.add_argument("--views", type=int, default=4)
    a = ap.parse_args()
    mod, _ = find_relief_module(a.relief)
    if mod is None:
        sys.exit("bake_curved_pair.py: needs relief's Python module (relief.read_exr) beside the binary")
    os.makedirs(a.workdir, exist_ok=True)
    high, low = os.path.join(a.workdir, "high.obj"), os.path.join(a.workdir, "low.obj")
    write_sphere(high, 768, 384, 0.006)
    write_sphere(low, 32, 16, 0.0)
    baked = os.path.join(a.workdir, "low_baked.glb")
    dt, _, err, _ = run([a.relief, "bake", high, low, "-o", os.path.join(a.workdir, "b.png"), "--size", str(a.size),
                         "--bits", "16", "--max-front", "0.03", "--max-back", "0.03", "--threads", "2",
                         "--output-asset", baked])
    print(err.strip())
    variants = {"baked asset": (baked, []), "baked asset, --tangents uv-derivative": (baked, ["--tangents", "uv-derivative"]),
                "LOW without a map": (low, [])}
    angles = {k: [] for k in variants}
    for v in range(a.views):
        az, el = 2 * math.pi * (v + 0.5) / a.views, math.radians(20 + 40 * (v % 2))
        eye = "%.4f,%.4f,%.4f" % (3 * math.cos(el) * math.cos(az), 3 * math.sin(el), 3 * math.cos(el) * math.sin(az))
        common = ["--look-from", eye, "--look-at", "0,0,0", "--fov", "42", "--width", "240", "--height", "240",
                  "--spp", "1", "--aov", "normal", "--env", "1,1,1", "-q", "--threads", "2"]
        ref = os.path.join(a.workdir, f"high_{v}.exr")
        run([a.relief, "render", high, "-o", ref] + common)
        nh = mod.read_exr(ref)["normal"]
        for name, (scene, extra) in variants.items():
            out = os.path.join(a.workdir, f"v{v}_{abs(hash(name)) % 1000}.exr")
            run([a.relief, "render", scene, "-o", out] + common + extra)
            nl = mod.read_exr(out)["normal"]
            both = hit_mask(nh) & hit_mask(nl)
            angles[name].append(angle_deg(nh[both], nl[both]))
    print(f"\nbake {a.size}^2 in {dt:.2f} s wall; {a.views} views, 240x240\n")
    print("| LOW variant vs HIGH (degrees) | median | 99th pct |\n| --- | --- | --- |")
    for name, parts in angles.items():
        med, p99 = stats(np.concatenate(parts))
        print(f"| {name} | {med:.2f} | {p99:.2f} |")


if __name__ == "__main__":
    main()
