#!/usr/bin/env python3
"""relief next to Blender Cycles at equal time (issue 8, "Equal-quality speed").

  python3 bench/compare_cycles.py [--relief build-bench/relief] [--blender blender]
      [--size 256] [--ref-spp 1024] [--spp 64] [--depth 5] [--threads 2]
      [--scenes lambert,nmsphere,emitters,bumps,textured] [--reps 3] [--cache bench/.cache/cycles]
      [--refresh] [--adaptive off|on|both] [--noise-threshold 0.01] [--min-spp 16]
      [--shading-normals MODE] [--baseline-relief OTHER/relief] [--relief-bench build-bench/relief_bench]

For each scene it writes a glTF file (plain JSON + a binary buffer, made here: the same file goes
to both renderers), renders a converged reference with each renderer (--ref-spp, cached), renders
with Cycles at --spp measuring its render time, renders relief with the power-of-two sample count
whose time is nearest (--matched-spp pow2, the default: relief's Sobol' points are balanced at
powers of two, as Cycles' are at its 64; --matched-spp exact takes the count that matches the time),
and prints

  scene | relief samples/s / Cycles' | RMSE at Cycles' 64-spp time: relief | Cycles

Each renderer's RMSE is against its OWN reference (their materials differ: Cycles' Principled v1
diffuse is Burley's, relief's is Lambert's), so the table compares convergence, not looks.
Times are CPU seconds (all threads; a shared machine's other load inflates them far less than wall
time): Cycles' is the bpy render call (sync + BVH + sampling, not Blender's start-up or the glTF
import), relief's is the whole `relief render` process (its glTF load and tangent generation
included, so the comparison leans slightly against relief). When relief's measured time misses
Cycles' by more than 3%, its RMSE is moved to Cycles' time with RMSE ∝ time^-1/2 (the table says
so).

Scenes:
  lambert   a Lambert sphere on a Lambert floor under one small quad light (emissive triangles), no
            environment
  nmsphere  a glossy sphere with a wave normal map (the bench's normal-mapped sphere) under a
            constant white environment
  emitters  a floor and two spheres under a 24x24 grid of small emissive quads (1152 triangles), no
            environment
  bumps     a Lambert 0.8 sphere with a steep normal map of 8x8 hemispherical bumps (the normal tilts
            to 90 degrees at each bump's rim) under one small quad light, no environment
  textured  the render bench's five-texture asset (`relief_bench --part texture --tex-write-gltf`:
            base colour, metallic-roughness, normal, emissive and occlusion textures on a sphere),
            a camera added, under a white sky (constant environment 1,1,1)

Adaptive sampling (--adaptive): `off` (the default) renders every measured image with a fixed
sample count; `on` lets both renderers stop converged pixels: Cycles with use_adaptive_sampling,
adaptive_threshold = --noise-threshold (Cycles' default 0.01) and adaptive_min_samples = --min-spp,
relief with `--noise-threshold` and `--min-spp`, --spp then being the cap; `both` runs every scene
both ways. References are always rendered without adaptivity. relief's cap is matched to Cycles'
time as its sample count is without adaptivity (calibrated, then corrected from the measured
median); where a converged relief cannot use Cycles' time, the t^-1/2 correction is only an
approximation, and the table says "adjusted". A relief without --noise-threshold is refused with a
message in the `on` modes.

--shading-normals MODE is passed to relief on every scene when given (else relief's default
mode); Cycles has one behaviour. --baseline-relief times a second relief binary with the same
sample count in the same alternation (an earlier build: before/after ratios from one run).
"""
import argparse
import base64
import json
import math
import os
import re
import resource
import struct
import subprocess
import sys
import time
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


# --- glTF writing -------------------------------------------------------------------------------

class Gltf:
    def __init__(self):
        self.doc = {"asset": {"version": "2.0", "generator": "relief bench/compare_cycles.py"},
                    "scene": 0, "scenes": [{"nodes": []}], "nodes": [], "meshes": [], "materials": [],
                    "accessors": [], "bufferViews": [], "buffers": [],
                    "extensionsUsed": ["KHR_materials_emissive_strength", "KHR_materials_specular"]}
        self.bin = bytearray()

    def _view(self, data, target):
        while len(self.bin) % 4:
            self.bin.append(0)
        self.doc["bufferViews"].append({"buffer": 0, "byteOffset": len(self.bin), "byteLength": len(data),
                                        "target": target})
        self.bin += data
        return len(self.doc["bufferViews"]) - 1

    def _accessor(self, values, kind, ncomp):
        if kind == "index":
            data = struct.pack("<%dI" % len(values), *values)
            view = self._view(data, 34963)
            acc = {"bufferView": view, "componentType": 5125, "count": len(values), "type": "SCALAR"}
        else:
            flat = [c for v in values for c in v]
            data = struct.pack("<%df" % len(flat), *flat)
            view = self._view(data, 34962)
            acc = {"bufferView": view, "componentType": 5126, "count": len(values),
                   "type": {2: "VEC2", 3: "VEC3"}[ncomp]}
            if kind == "position":
                acc["min"] = [min(v[i] for v in values) for i in range(3)]
                acc["max"] = [max(v[i] for v in values) for i in range(3)]
        self.doc["accessors"].append(acc)
        return len(self.doc["accessors"]) - 1

    def material(self, name, base=(0.8, 0.8, 0.8), metallic=0.0, roughness=1.0, emissive=None, specular=None,
                 normal_texture=None):
        m = {"name": name, "pbrMetallicRoughness": {"baseColorFactor": list(base) + [1.0], "metallicFactor": metallic,
                                                    "roughnessFactor": roughness}}
        ext = {}
        if emissive is not None:
            peak = max(emissive)
            m["emissiveFactor"] = [c / peak for c in emissive]
            ext["KHR_materials_emissive_strength"] = {"emissiveStrength": peak}
        if specular is not None:
            ext["KHR_materials_specular"] = {"specularFactor": specular}
        if ext:
            m["extensions"] = ext
        if normal_texture is not None:
            m["normalTexture"] = {"index": normal_texture}
        self.doc["materials"].append(m)
        return len(self.doc["materials"]) - 1

    def texture(self, uri):
        self.doc.setdefault("images", []).append({"uri": uri})
        self.doc.setdefault("samplers", [{"magFilter": 9729, "minFilter": 9729, "wrapS": 10497, "wrapT": 10497}])
        self.doc.setdefault("textures", []).append({"source": len(self.doc["images"]) - 1, "sampler": 0})
        return len(self.doc["textures"]) - 1

    def mesh(self, name, mesh, material):
        pos, nrm, uv, idx = mesh
        prim = {"attributes": {"POSITION": self._accessor(pos, "position", 3),
                               "NORMAL": self._accessor(nrm, "normal", 3),
                               "TEXCOORD_0": self._accessor(uv, "uv", 2)},
                "indices": self._accessor(idx, "index", 1), "material": material}
        self.doc["meshes"].append({"name": name, "primitives": [prim]})
        self.doc["nodes"].append({"name": name, "mesh": len(self.doc["meshes"]) - 1})
        self.doc["scenes"][0]["nodes"].append(len(self.doc["nodes"]) - 1)

    def camera(self, eye, target, yfov_deg, aspect):
        f = normalize(sub(target, eye))  # camera looks down its -Z
        z = [-c for c in f]
        x = normalize(cross((0.0, 1.0, 0.0), z))
        y = cross(z, x)
        self.doc["cameras"] = [{"type": "perspective", "perspective": {
            "yfov": math.radians(yfov_deg), "aspectRatio": aspect, "znear": 0.01, "zfar": 1000.0}}]
        # Column-major 4x4 camera-to-world matrix.
        matrix = list(x) + [0.0] + list(y) + [0.0] + list(z) + [0.0] + list(eye) + [1.0]
        self.doc["nodes"].append({"name": "camera", "camera": 0, "matrix": matrix})
        self.doc["scenes"][0]["nodes"].append(len(self.doc["nodes"]) - 1)

    def write(self, path):
        bin_name = os.path.splitext(os.path.basename(path))[0] + ".bin"
        self.doc["buffers"] = [{"uri": bin_name, "byteLength": len(self.bin)}]
        with open(os.path.join(os.path.dirname(path), bin_name), "wb") as f:
            f.write(self.bin)
        with open(path, "w") as f:
            json.dump(self.doc, f, indent=1)


def sub(a, b):
    return [a[i] - b[i] for i in range(3)]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def normalize(a):
    n = math.sqrt(sum(c * c for c in a))
    return [c / n for c in a]


def grid_mesh(fn, nu, nv, normal_fn):
    """(positions, normals, uvs, indices) of a parametric grid, triangles wound so that their
    normal agrees with normal_fn; degenerate triangles (poles) are dropped."""
    pos, nrm, uv = [], [], []
    for j in range(nv + 1):
        for i in range(nu + 1):
            u, v = i / nu, j / nv
            pos.append(fn(u, v))
            nrm.append(normal_fn(u, v))
            uv.append((u, v))
    idx = []
    for j in range(nv):
        for i in range(nu):
            a, b, c, d = j * (nu + 1) + i, j * (nu + 1) + i + 1, (j + 1) * (nu + 1) + i, (j + 1) * (nu + 1) + i + 1
            for t in ((a, c, b), (b, c, d)):
                e = cross(sub(pos[t[1]], pos[t[0]]), sub(pos[t[2]], pos[t[0]]))
                if sum(x * x for x in e) <= 1e-20:
                    continue
                navg = [nrm[t[0]][k] + nrm[t[1]][k] + nrm[t[2]][k] for k in range(3)]
                if sum(e[k] * navg[k] for k in range(3)) < 0:
                    t = (t[0], t[2], t[1])
                idx.extend(t)
    return pos, nrm, uv, idx


def sphere(center, radius, nu=96, nv=48):
    def dirn(u, v):
        phi, theta = 2 * math.pi * u, math.pi * v
        return (math.sin(theta) * math.cos(phi), math.cos(theta), -math.sin(theta) * math.sin(phi))
    return grid_mesh(lambda u, v: tuple(center[k] + radius * dirn(u, v)[k] for k in range(3)), nu, nv, dirn)


def plane(center, half, normal_down=False):
    """A square in the y = center.y plane, normal +Y (or -Y)."""
    cx, cy, cz = center
    if normal_down:
        fn = lambda u, v: (cx - half + 2 * half * u, cy, cz + half - 2 * half * v)
        nf = lambda u, v: (0.0, -1.0, 0.0)
    else:
        fn = lambda u, v: (cx - half + 2 * half * u, cy, cz - half + 2 * half * v)
        nf = lambda u, v: (0.0, 1.0, 0.0)
    return grid_mesh(fn, 1, 1, nf)


def merge(meshes):
    pos, nrm, uv, idx = [], [], [], []
    for p, n, t, i in meshes:
        base = len(pos)
        pos += p
        nrm += n
        uv += t
        idx += [base + k for k in i]
    return pos, nrm, uv, idx


def write_png_rgb(path, w, h, rows):
    raw = b"".join(b"\x00" + bytes(r) for r in rows)
    def chunk(tag, data):
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xffffffff)
    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")
    with open(path, "wb") as f:
        f.write(png)


def wave_normal_map(path, size=512):
    """relief's procedural 'waves' normal map (scene/demo_scene.cpp, height_waves, strength 1)."""
    def height(x, y):
        return 0.012 * (math.sin(2 * math.pi * (8 * x + 2 * math.sin(2 * math.pi * y))) + 0.5 * math.sin(2 * math.pi * 6 * y))
    d = 1.0 / size
    fract = lambda x: x - math.floor(x)
    rows = []
    for y in range(size):
        row = []
        for x in range(size):
            fx, fy = (x + 0.5) * d, (y + 0.5) * d
            dhdx = (height(fract(fx + d), fy) - height(fract(fx - d + 1), fy)) / (2 * d)
            dhdy = (height(fx, fract(fy + d)) - height(fx, fract(fy - d + 1))) / (2 * d)
            n = normalize((-dhdx, dhdy, 1.0))
            row += [max(0, min(255, int(round((c * 0.5 + 0.5) * 255)))) for c in n]
        rows.append(row)
    write_png_rgb(path, size, size, rows)


def hemisphere_bump_normal_map(path, size=512, cells=8):
    """cells x cells hemispherical bumps in tangent space: inside each cell's inscribed circle (local
    coordinates x, y in [-1, 1], r^2 = x^2 + y^2 < 1) the normal of the hemisphere h = sqrt(1 - r^2),
    (x, y, h), which tilts to 90 degrees at the rim; flat (0, 0, 1) between the bumps. The bumps are
    symmetric, so the map reads the same under either green-channel convention."""
    rows = []
    for py in range(size):
        row = []
        for px in range(size):
            x = ((px + 0.5) * cells / size) % 1.0 * 2 - 1
            y = ((py + 0.5) * cells / size) % 1.0 * 2 - 1
            r2 = x * x + y * y
            n = (x, y, math.sqrt(1 - r2)) if r2 < 1 else (0.0, 0.0, 1.0)
            row += [max(0, min(255, int(round((c * 0.5 + 0.5) * 255)))) for c in n]
        rows.append(row)
    write_png_rgb(path, size, size, rows)


def textured_asset(relief_bench, folder, aspect, tex_size):
    """The render bench's five-texture asset (written by relief_bench), with a camera added."""
    path = os.path.join(folder, "textured.gltf")
    if not os.path.exists(relief_bench):
        raise SystemExit("compare_cycles: the textured scene needs %s (build the relief_bench target, or pass "
                         "--relief-bench)" % relief_bench)
    run([relief_bench, "--part", "texture", "--tex-write-gltf", folder, "--tex-size", str(tex_size)])
    with open(os.path.join(folder, "h.gltf")) as f:
        doc = json.load(f)
    g = Gltf()  # only for its camera node
    g.doc = doc
    doc.setdefault("nodes", [])
    g.camera((0, 0.6, 3.4), (0, 0, 0), 40.0, aspect)
    doc["asset"]["generator"] = "relief_bench --part texture --tex-write-gltf, camera by bench/compare_cycles.py"
    with open(path, "w") as f:
        json.dump(doc, f, indent=1)
    return path


def make_scene(name, folder, aspect, a=None):
    """Writes folder/NAME.gltf (+ .bin, textures); returns (path, environment r,g,b for both renderers)."""
    g = Gltf()
    env = "0,0,0"
    if name == "lambert":
        g.mesh("floor", plane((0, 0, 0), 3.0), g.material("lambert floor", (0.6, 0.6, 0.6), specular=0.0))
        g.mesh("sphere", sphere((0, 0.8, 0), 0.8), g.material("lambert sphere", (0.75, 0.3, 0.2), specular=0.0))
        g.mesh("light", plane((0.6, 2.8, 0.4), 0.2, normal_down=True),
               g.material("light", (0, 0, 0), emissive=(40.0, 38.0, 34.0), specular=0.0))
        g.camera((0, 1.6, 4.6), (0, 0.7, 0), 40.0, aspect)
    elif name == "nmsphere":
        wave_normal_map(os.path.join(folder, "waves.png"))
        g.mesh("sphere", sphere((0, 0, 0), 1.0, 128, 64),
               g.material("wavy plastic", (0.8, 0.3, 0.2), 0.0, 0.4, normal_texture=g.texture("waves.png")))
        g.camera((0, 0, 3.5), (0, 0, 0), 40.0, aspect)
        env = "1,1,1"
    elif name == "emitters":
        g.mesh("floor", plane((0, 0, 0), 4.0), g.material("lambert floor", (0.5, 0.5, 0.5), specular=0.0))
        g.mesh("glossy sphere", sphere((-0.9, 0.7, 0), 0.7), g.material("glossy", (0.2, 0.4, 0.8), 0.0, 0.3))
        g.mesh("diffuse sphere", sphere((0.9, 0.6, 0.3), 0.6), g.material("diffuse", (0.8, 0.7, 0.3), specular=0.0))
        n = 24
        quads = [plane((-3 + 6 * (i + 0.5) / n, 3.0, -3 + 6 * (j + 0.5) / n), 0.06, normal_down=True)
                 for j in range(n) for i in range(n)]
        g.mesh("lamp grid", merge(quads), g.material("lamps", (0, 0, 0), emissive=(30.0, 28.0, 25.0), specular=0.0))
        g.camera((0, 1.8, 5.0), (0, 0.6, 0), 45.0, aspect)
    elif name == "bumps":
        hemisphere_bump_normal_map(os.path.join(folder, "bumps.png"))
        g.mesh("sphere", sphere((0, 0, 0), 1.0, 128, 64),
               g.material("lambert bumps", (0.8, 0.8, 0.8), specular=0.0, normal_texture=g.texture("bumps.png")))
        g.mesh("light", plane((0.8, 2.6, 1.4), 0.2, normal_down=True),
               g.material("light", (0, 0, 0), emissive=(40.0, 38.0, 34.0), specular=0.0))
        g.camera((0, 0, 3.5), (0, 0, 0), 40.0, aspect)
    elif name == "textured":
        return textured_asset(a.relief_bench, folder, aspect, a.tex_size), "1,1,1"
    else:
        raise SystemExit("compare_cycles: unknown scene %r" % name)
    path = os.path.join(folder, name + ".gltf")
    g.write(path)
    return path, env


# --- running the renderers ----------------------------------------------------------------------

def clean_env():
    """The environment for Blender: without pyenv (or virtualenv) folders on PATH, whose python3
    would make Blender's embedded Python look for its modules (numpy) in the wrong prefix."""
    env = dict(os.environ)
    env["PATH"] = os.pathsep.join(d for d in env.get("PATH", "").split(os.pathsep)
                                  if ".pyenv" not in d and "/venv" not in d and d != os.environ.get("VIRTUAL_ENV"))
    for k in ("PYTHONHOME", "PYTHONPATH", "PYENV_VERSION", "VIRTUAL_ENV"):
        env.pop(k, None)
    return env


def children_cpu():
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def run(cmd):
    """Runs cmd; returns its output and the CPU seconds (all threads) the child process used."""
    c0 = children_cpu()
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=clean_env())
    if p.returncode != 0:
        sys.stderr.write(p.stdout)
        raise SystemExit("compare_cycles: failed (%d): %s" % (p.returncode, " ".join(cmd)))
    return p.stdout, children_cpu() - c0


def blender_cmd(a, *args):
    return [a.blender, "-b", "--factory-startup", "--python-exit-code", "1", "--python", os.path.join(HERE, "cycles_compare.py"), "--"] + list(args)


def cycles_render(a, scene, env, out, spp, seed=0, adaptive=False):
    """(wall seconds, CPU seconds) of Cycles' render call."""
    extra = ["--noise-threshold", str(a.noise_threshold), "--min-spp", str(a.min_spp)] if adaptive else []
    text, _ = run(blender_cmd(a, "render", scene, out, "--width", str(a.size), "--height", str(a.size), "--spp", str(spp),
                              "--depth", str(a.depth), "--threads", str(a.threads), "--seed", str(seed), "--env", env,
                              *extra))
    return (float(re.search(r"cycles_render_seconds ([0-9.eE+-]+)", text).group(1)),
            float(re.search(r"cycles_render_cpu_seconds ([0-9.eE+-]+)", text).group(1)))


def relief_render(a, scene, env, out, spp, seed=0, adaptive=False, binary=None):
    """(wall seconds of the render loop as relief reports it, CPU seconds of the whole relief process,
    glTF load and tangent generation included)."""
    extra = ["--noise-threshold", str(a.noise_threshold), "--min-spp", str(a.min_spp)] if adaptive else []
    if a.shading_normals:
        extra += ["--shading-normals", a.shading_normals]
    text, cpu = run([binary or a.relief, "render", scene, "-o", out, "--width", str(a.size), "--height", str(a.size),
                     "--spp", str(spp), "--max-depth", str(a.depth), "--threads", str(a.threads), "--seed", str(seed),
                     "--env", env] + extra)
    # The wall seconds of the render loop: relief prints "relief: WxH, N spp in S s (...)".
    m = re.search(r"relief: \d+x\d+, \d+ spp in ([0-9.]+) s", text)
    return float(m.group(1)), cpu


def check_relief_flags(a, binary):
    """Refuses a relief without what the run needs (adaptive sampling's flags), with a message."""
    text, _ = run([binary, "render", "--help"])
    for flag in ("--noise-threshold", "--min-spp"):
        if flag not in text:
            raise SystemExit("compare_cycles: %s has no %s (no adaptive sampling): build a relief that has it, or run "
                             "with --adaptive off" % (binary, flag))


def relief_default_mode(binary):
    """The shading-normal mode a relief build uses when none is given (its --help default): the
    reference's cache name carries it, so a build with another default renders its own."""
    text, _ = run([binary, "render", "--help"])
    m = re.search(r"--shading-normals TEXT=(\w+)", text)
    return m.group(1) if m else "unknown"


def rmse(a, x, y):
    text, _ = run(blender_cmd(a, "rmse", x, y))
    return float(re.search(r"rmse ([0-9.eE+-]+)", text).group(1))


def median(values):
    v = sorted(values)
    n = len(v)
    return v[n // 2] if n % 2 else 0.5 * (v[n // 2 - 1] + v[n // 2])


def cached(path, refresh, make):
    if refresh or not os.path.exists(path):
        t0 = time.time()
        make(path)
        print("  rendered %s (%.0f s)" % (os.path.basename(path), time.time() - t0), flush=True)


def matched_spp(a, spp):
    """relief's sample count for a time that fits `spp` samples: that count (--matched-spp exact), or
    the power of two nearest to it in log scale (pow2, the default). relief's Owen-scrambled Sobol'
    points are balanced at powers of two (as Cycles' are at its 64): at 41 spp the bump scene's RMSE
    was 0.00101 against 0.00057 at 64, far more than the 1.25x that t^-1/2 gives, so a count between
    powers measures the sequence's imbalance rather than the renderer. The power's time then differs
    from Cycles' by at most sqrt(2) either way, and the RMSE is moved to Cycles' time by t^-1/2."""
    if a.matched_spp == "exact":
        return max(1, int(round(spp)))
    return 2 ** max(0, int(round(math.log2(max(spp, 1.0)))))


def measure(a, name, folder, scene, env, tag, ref_r, ref_c, adaptive):
    """One scene in one mode: Cycles at --spp timed, relief matched to its time. Returns the row."""
    mode = "adaptive" if adaptive else "fixed"
    # Cycles at --spp, timed.
    # Times are CPU seconds (all threads), which other load on a shared machine inflates far less
    # than wall time; wall seconds are printed alongside.
    # This machine is shared and its speed drifts by 10-20 % within a minute, so with --reps R
    # each renderer is timed R times, alternately (Cycles, relief, Cycles, relief, ...), and the
    # medians are compared. Every repetition renders the same image (same seed): RMSEs are
    # those of one repetition.
    out_c = os.path.join(folder, "cycles_%s_%s_%dspp.exr" % (tag, mode, a.spp))
    w_c, t_c = cycles_render(a, scene, env, out_c, a.spp, adaptive=adaptive)
    e_c = rmse(a, out_c, ref_c)
    # relief: calibrate its rate at 16 spp (with adaptivity: a cap of 16), then match Cycles' CPU time.
    out_r = os.path.join(folder, "relief_%s_%s_calibrate.exr" % (tag, mode))
    _, t16 = relief_render(a, scene, env, out_r, 16, adaptive=adaptive)
    spp_r = matched_spp(a, 16 * t_c / t16)
    out_r = os.path.join(folder, "relief_%s_%s_matched.exr" % (tag, mode))
    out_b = os.path.join(folder, "baseline_%s_%s_matched.exr" % (tag, mode))
    times_c, walls_c = [t_c], [w_c]
    # The 16-spp calibration includes the fixed costs once and sees one moment of the machine:
    # when the matched repetitions' median misses Cycles' by more than 3 %, relief's sample
    # count is corrected from that median (the same workload) and its repetitions are redone.
    for attempt in range(2):
        times_r, walls_r, times_b = [], [], []
        for k in range(a.reps):
            if attempt == 0 and k > 0 or attempt == 1:
                w, t = cycles_render(a, scene, env, out_c, a.spp, adaptive=adaptive)
                times_c.append(t), walls_c.append(w)
            w, t = relief_render(a, scene, env, out_r, spp_r, adaptive=adaptive)
            times_r.append(t), walls_r.append(w)
            if a.baseline_relief:
                times_b.append(relief_render(a, scene, env, out_b, spp_r, adaptive=adaptive, binary=a.baseline_relief)[1])
        t_c, t_r, w_c, w_r = median(times_c), median(times_r), median(walls_c), median(walls_r)
        if a.reps > 1:
            print("  CPU seconds per repetition: cycles %s, relief %s at %d spp%s (medians used)"
                  % (" ".join("%.2f" % t for t in times_c), " ".join("%.2f" % t for t in times_r), spp_r,
                     ", baseline relief %s" % " ".join("%.2f" % t for t in times_b) if times_b else ""), flush=True)
        if abs(t_r / t_c - 1) <= 0.03 or attempt == 1 or a.matched_spp == "pow2":
            break
        spp_r = matched_spp(a, spp_r * t_c / t_r)
    e_r_measured = rmse(a, out_r, ref_r)
    adjusted = abs(t_r / t_c - 1) > 0.03
    e_r = e_r_measured * math.sqrt(t_r / t_c) if adjusted else e_r_measured
    rate_r = a.size * a.size * spp_r / t_r
    rate_c = a.size * a.size * a.spp / t_c
    rate_b = a.size * a.size * spp_r / median(times_b) if times_b else None
    what = " (caps)" if adaptive else ""
    print("  %s: cycles %d spp%s %.2f cpu-s [%.2f s wall] (%.3f M samples/cpu-s) RMSE %.5f"
          % (mode, a.spp, what, t_c, w_c, rate_c * 1e-6, e_c))
    print("  %s: relief %d spp%s %.2f cpu-s [%.2f s wall] (%.3f M samples/cpu-s) RMSE %.5f%s"
          % (mode, spp_r, what, t_r, w_r, rate_r * 1e-6, e_r_measured,
             " -> %.5f at Cycles' CPU time" % e_r if adjusted else ""), flush=True)
    if rate_b:
        print("  %s: baseline relief %d spp %.2f cpu-s (%.3f M samples/cpu-s)" % (mode, spp_r, median(times_b), rate_b * 1e-6))
    return (name, mode, rate_r / rate_c, e_r, e_c, adjusted, rate_b / rate_c if rate_b else None)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--relief", default=os.path.join(ROOT, "build-bench", "relief"))
    p.add_argument("--relief-bench", default=None,
                   help="relief_bench, which writes the textured asset (default: beside --relief)")
    p.add_argument("--baseline-relief", default=None, help="a second relief timed alongside (before/after)")
    p.add_argument("--blender", default="blender")
    p.add_argument("--size", type=int, default=256, help="image width = height (default 256)")
    p.add_argument("--ref-spp", type=int, default=1024)
    p.add_argument("--spp", type=int, default=64, help="Cycles' measured sample count (default 64)")
    p.add_argument("--depth", type=int, default=5, help="relief --max-depth (Cycles: max_bounces = depth - 1)")
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--scenes", default="lambert,nmsphere,emitters,bumps,textured")
    p.add_argument("--reps", type=int, default=3, help="timed repetitions of each renderer, alternated (medians used)")
    p.add_argument("--cache", default=os.environ.get("RELIEF_BENCH_CACHE_CYCLES", os.path.join(HERE, ".cache", "cycles")))
    p.add_argument("--refresh", action="store_true", help="re-render the references")
    p.add_argument("--matched-spp", choices=["pow2", "exact"], default="pow2",
                   help="relief's count at Cycles' time: the nearest power of two, its RMSE moved to Cycles' time by "
                        "t^-1/2 (default), or the exact count that matches the time")
    p.add_argument("--adaptive", default="off", choices=["off", "on", "both"],
                   help="adaptive sampling in the measured renders: off, on, or both (each scene twice)")
    p.add_argument("--noise-threshold", type=float, default=0.01, help="adaptive threshold, both renderers (Cycles' default 0.01)")
    p.add_argument("--min-spp", type=int, default=16, help="adaptive sampling's minimum samples per pixel, both renderers")
    p.add_argument("--shading-normals", default=None, help="relief --shading-normals on every scene (default: relief's default)")
    p.add_argument("--tex-size", type=int, default=1024, help="texture size of the textured asset (default 1024)")
    a = p.parse_args()
    a.relief = os.path.abspath(a.relief)
    a.relief_bench = os.path.abspath(a.relief_bench or os.path.join(os.path.dirname(a.relief), "relief_bench"))
    if a.baseline_relief:
        a.baseline_relief = os.path.abspath(a.baseline_relief)
    modes = {"off": [False], "on": [True], "both": [False, True]}[a.adaptive]
    if True in modes:
        check_relief_flags(a, a.relief)
        if a.baseline_relief:
            check_relief_flags(a, a.baseline_relief)
    os.makedirs(a.cache, exist_ok=True)
    tag = "%dpx_d%d" % (a.size, a.depth)
    rows = []
    for name in a.scenes.split(","):
        folder = os.path.join(a.cache, name)
        os.makedirs(folder, exist_ok=True)
        scene, env = make_scene(name, folder, 1.0, a)
        print("%s: %s (env %s)" % (name, scene, env), flush=True)
        # References (never adaptive): a seed no measured render uses, so their noise is
        # independent of the renders'. relief's depends on its shading-normal mode.
        sn = "_" + (a.shading_normals or relief_default_mode(a.relief))
        ref_r = os.path.join(folder, "ref_relief_%s%s_%dspp.exr" % (tag, sn, a.ref_spp))
        ref_c = os.path.join(folder, "ref_cycles_%s_%dspp.exr" % (tag, a.ref_spp))
        cached(ref_r, a.refresh, lambda out: relief_render(a, scene, env, out, a.ref_spp, seed=7919))
        cached(ref_c, a.refresh, lambda out: cycles_render(a, scene, env, out, a.ref_spp, seed=7919))
        for adaptive in modes:
            rows.append(measure(a, name, folder, scene, env, tag, ref_r, ref_c, adaptive))
    print()
    print("%dx%d, relief --max-depth %d (Cycles max_bounces %d), %d threads, references %d spp each; samples/s per"
          " CPU second (relief's includes its glTF load), median of %d alternated repetitions; relief shading normals: %s"
          % (a.size, a.size, a.depth, max(a.depth - 1, 0), a.threads, a.ref_spp, a.reps, a.shading_normals or "its default"))
    if True in modes:
        print("adaptive: --noise-threshold %g --min-spp %d (Cycles: adaptive_threshold, adaptive_min_samples); samples/s"
              " counts the caps" % (a.noise_threshold, a.min_spp))
    base = " | baseline relief samples/s ÷ Cycles'" if a.baseline_relief else ""
    print("| scene | sampling | relief samples/s ÷ Cycles'%s | RMSE at Cycles' %d-spp time: relief | Cycles | relief ÷ Cycles |"
          % (base, a.spp))
    print("| --- | --- | --- |%s --- | --- | --- |" % (" --- |" if base else ""))
    for name, mode, ratio, e_r, e_c, adjusted, ratio_b in rows:
        b = " %.3f |" % ratio_b if a.baseline_relief else ""
        print("| %s | %s | %.3f |%s %.5f%s | %.5f | %.2f |"
              % (name, mode, ratio, b, e_r, " (t^-1/2 adjusted)" if adjusted else "", e_c, e_r / e_c))


if __name__ == "__main__":
    main()
