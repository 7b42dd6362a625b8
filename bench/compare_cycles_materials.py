#!/usr/bin/env python3
"""relief next to Blender Cycles, one glTF material extension at a time (issue 20, "Side by side with Cycles").

  python3 bench/compare_cycles_materials.py [--relief build/relief] [--blender blender] [--size 128]
      [--spp 64] [--depth 8] [--threads 2] [--cases base,clearcoat,...] [--out bench/.cache/materials]
      [--range 0.5]

For each case below it writes one glTF file (a sphere on a floor, a camera; bench/compare_cycles.py's
writer), renders it with relief and with Cycles at the same size, samples per pixel, path depth and
thread count under the same constant white environment (1, 1, 1) (Cycles: box filter of one pixel,
no denoising, no adaptive sampling, no clamping: bench/cycles_compare.py), and prints

  case | extension | mean radiance relief | Cycles | ratio relief / Cycles

and writes OUT/CASE.diff.png: the per-pixel relative difference (relief - Cycles) / Cycles of the
mean of R, G, B, blue where relief is darker, white where equal, red where brighter, saturated at
+-range (default 50%). OUT/CASE.relief.exr and OUT/CASE.cycles.exr are the two images.

The cases are the extensions Blender 3.4's glTF importer maps (io_scene_gltf2/blender/imp/): what
it turns each into, in Principled BSDF v1 terms, is where the models differ:
  base          no extension: a dielectric (0.8, 0.3, 0.2), roughness 0.4 (the other cases change
                one thing of this material). Cycles' Principled v1 diffuse is Burley's, relief's is
                Lambert's, and Principled v1 does not take the specular's energy out of the diffuse
                as glTF's fresnel_mix does, so even this case differs by a few percent.
  clearcoat     KHR_materials_clearcoat 1, roughness 0.1, over base roughness 0.6 -> Principled
                Clearcoat / Clearcoat Roughness (a GGX coat of IOR 1.5; its roughness is squared
                differently, and Principled v1 does not darken the base under the coat).
  sheen         KHR_materials_sheen colour (1, 1, 1), roughness 0.5 on a dark base -> a Velvet BSDF
                added to the Principled one (Velvet is Ashikhmin's, not Charlie; no albedo scaling).
  transmission  KHR_materials_transmission 1 on a white base, roughness 0.05 -> Principled
                Transmission (a solid glass sphere in Cycles; glTF treats the surface thin-walled
                without KHR_materials_volume).
  volume        transmission 1 + KHR_materials_volume thickness 1, attenuation (0.8, 0.5, 0.3) at
                distance 0.5 -> a Volume Absorption node of density 1 / distance (Cycles' density
                scales absorption by 1 - colour; glTF's Beer-Lambert uses -ln(colour) / distance).
  ior           KHR_materials_ior 2.0 on the base -> Principled IOR (Principled v1 uses IOR only
                for transmission; its reflection F0 comes from Specular, so Cycles ignores it here).
  specular      KHR_materials_specular 0.3 -> Principled Specular 0.5 x 0.3 (cycles_compare.py's
                fix-up: F0 = 0.08 x Specular).
  emissive      KHR_materials_emissive_strength 4 on emission (1, 0.5, 0.2) -> Emission Strength.
On a branch where a lobe is not rendered yet, relief shows the base for that case: the ratio then
says what the missing lobe is worth, not a disagreement.
"""
import argparse
import os
import re
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import compare_cycles as cc  # noqa: E402  (the glTF writer and the two renderers' runners)

BASE = {"pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.3, 0.2, 1.0], "metallicFactor": 0.0,
                                 "roughnessFactor": 0.4}}


def with_base(ext=None, base=None, roughness=None, **extra):
    m = {"pbrMetallicRoughness": dict(BASE["pbrMetallicRoughness"])}
    if base is not None:
        m["pbrMetallicRoughness"]["baseColorFactor"] = list(base) + [1.0]
    if roughness is not None:
        m["pbrMetallicRoughness"]["roughnessFactor"] = roughness
    if ext:
        m["extensions"] = ext
    m.update(extra)
    return m


CASES = {
    "base": ("-", with_base()),
    "clearcoat": ("KHR_materials_clearcoat",
                  with_base({"KHR_materials_clearcoat": {"clearcoatFactor": 1.0, "clearcoatRoughnessFactor": 0.1}},
                            roughness=0.6)),
    "sheen": ("KHR_materials_sheen",
              with_base({"KHR_materials_sheen": {"sheenColorFactor": [1.0, 1.0, 1.0], "sheenRoughnessFactor": 0.5}},
                        base=(0.1, 0.05, 0.05), roughness=0.8)),
    "transmission": ("KHR_materials_transmission",
                     with_base({"KHR_materials_transmission": {"transmissionFactor": 1.0}}, base=(1, 1, 1),
                               roughness=0.05)),
    "volume": ("KHR_materials_volume",
               with_base({"KHR_materials_transmission": {"transmissionFactor": 1.0},
                          "KHR_materials_volume": {"thicknessFactor": 1.0, "attenuationDistance": 0.5,
                                                   "attenuationColor": [0.8, 0.5, 0.3]}},
                         base=(1, 1, 1), roughness=0.05)),
    "ior": ("KHR_materials_ior", with_base({"KHR_materials_ior": {"ior": 2.0}})),
    "specular": ("KHR_materials_specular", with_base({"KHR_materials_specular": {"specularFactor": 0.3}})),
    "emissive": ("KHR_materials_emissive_strength",
                 with_base({"KHR_materials_emissive_strength": {"emissiveStrength": 4.0}},
                           emissiveFactor=[1.0, 0.5, 0.2])),
}


def make_case(name, folder, size):
    """Writes folder/NAME.gltf: the case's material on a unit sphere resting on a grey Lambert floor."""
    _, material = CASES[name]
    g = cc.Gltf()
    floor = g.material("floor", (0.5, 0.5, 0.5), specular=0.0)
    g.doc["materials"].append(dict(material, name=name))
    used = set(g.doc["extensionsUsed"])
    used.update(material.get("extensions", {}).keys())
    g.doc["extensionsUsed"] = sorted(used)
    g.mesh("floor", cc.plane((0, 0, 0), 4.0), floor)
    g.mesh("sphere", cc.sphere((0, 1.0, 0), 1.0, 128, 64), len(g.doc["materials"]) - 1)
    g.camera((0, 1.6, 4.2), (0, 0.9, 0), 40.0, 1.0)
    path = os.path.join(folder, name + ".gltf")
    g.write(path)
    return path


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--relief", default=os.path.join(cc.ROOT, "build", "relief"))
    p.add_argument("--blender", default="blender")
    p.add_argument("--size", type=int, default=128)
    p.add_argument("--spp", type=int, default=64)
    p.add_argument("--depth", type=int, default=8)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--cases", default=",".join(CASES))
    p.add_argument("--out", default=os.path.join(HERE, ".cache", "materials"))
    p.add_argument("--range", type=float, default=0.5, help="relative difference at which the diff image saturates")
    a = p.parse_args()
    a.shading_normals = None  # relief's default mode (compare_cycles' runner reads these)
    a.noise_threshold, a.min_spp = 0.0, 0
    os.makedirs(a.out, exist_ok=True)
    env = "1,1,1"
    cases = [c for c in a.cases.split(",") if c]
    for c in cases:
        if c not in CASES:
            raise SystemExit("compare_cycles_materials: unknown case %r (cases: %s)" % (c, ", ".join(CASES)))
    print("relief %s vs Cycles (%s): %dx%d, %d spp, depth %d, %d threads, environment %s"
          % (a.relief, a.blender, a.size, a.size, a.spp, a.depth, a.threads, env))
    print("%-13s | %-32s | %12s | %12s | %8s" % ("case", "extension", "relief mean", "Cycles mean", "ratio"))
    for c in cases:
        scene = make_case(c, a.out, a.size)
        r_out, c_out = os.path.join(a.out, c + ".relief.exr"), os.path.join(a.out, c + ".cycles.exr")
        cc.relief_render(a, scene, env, r_out, a.spp)
        cc.cycles_render(a, scene, env, c_out, a.spp)
        text, _ = cc.run(cc.blender_cmd(a, "diff", r_out, c_out, os.path.join(a.out, c + ".diff.png"),
                                        "--range", str(a.range)))
        v = [float(x) for x in re.search(r"mean_rgb (.*)", text).group(1).split()]
        mr, mc = sum(v[:3]) / 3, sum(v[3:]) / 3
        print("%-13s | %-32s | %12.5f | %12.5f | %8.4f" % (c, CASES[c][0], mr, mc, mr / mc if mc > 0 else float("nan")),
              flush=True)
    print("diff images: %s/CASE.diff.png (blue: relief darker, red: brighter, saturated at %+.0f%%)"
          % (a.out, 100 * a.range))


if __name__ == "__main__":
    main()
