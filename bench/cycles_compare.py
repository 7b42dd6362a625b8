# Blender side of the relief / Cycles comparison (driver: bench/compare_cycles.py).
#
#   blender -b --factory-startup --python bench/cycles_compare.py -- render SCENE.gltf OUT.exr \
#       --width 256 --height 256 --spp 64 --depth 5 [--env R,G,B] [--threads 2] [--seed 0]
#       [--noise-threshold 0.01 --min-spp 16]
#   blender -b --factory-startup --python bench/cycles_compare.py -- rmse A.exr B.exr
#   blender -b --factory-startup --python bench/cycles_compare.py -- diff A.exr B.exr OUT.png [--range 0.5]
#
# render: imports the glTF file, renders it with Cycles on the CPU with the settings that make it
# comparable with relief (fixed thread count, 1-pixel box filter, no denoising, no adaptive
# sampling unless --noise-threshold is given (then use_adaptive_sampling with that
# adaptive_threshold and adaptive_min_samples = --min-spp, --spp the cap), no clamping or glossy
# blur, fixed seed, the same path depth), writes a linear float EXR
# and prints "cycles_render_seconds S" (the time of the render call alone: scene sync, BVH build
# and sampling, not Blender's start-up or the import) and "cycles_render_cpu_seconds C" (the CPU time
# of all of Blender's threads during that call, which other load on the machine does not inflate).
#
# Path depth: relief's --max-depth D counts scattering events (D = 1 is direct lighting only);
# Cycles' max_bounces counts bounces after the first hit (0 = direct lighting only), so Cycles
# gets max_bounces = D - 1.
#
# rmse: prints "rmse X" over the R, G, B channels of two EXR files of equal size.
# diff: prints "mean_rgb A_R A_G A_B B_R B_G B_B" and writes OUT.png, a false-colour image of the
# per-pixel relative difference (A - B) / max(B, 0.02) of the mean of R, G, B: blue where A is
# darker, white where equal, red where brighter, saturated at +-range (bench/compare_cycles_materials.py).
import json
import os
import sys
import time

import bpy
import numpy

numpy.bool = bool  # Debian 12's numpy drops numpy.bool, which Blender 3.4's glTF importer still uses


def args_after_dashes():
    argv = sys.argv
    return argv[argv.index("--") + 1:] if "--" in argv else []


def option(args, name, default):
    if name in args:
        return args[args.index(name) + 1]
    return default


def load_pixels(path):
    img = bpy.data.images.load(path)
    img.colorspace_settings.name = "Non-Color"  # EXR data is linear already; no conversion
    w, h = img.size
    px = numpy.array(img.pixels[:], dtype=numpy.float64).reshape(h, w, 4)[:, :, :3]
    return px


def rmse(a, b):
    pa, pb = load_pixels(a), load_pixels(b)
    if pa.shape != pb.shape:
        raise SystemExit("rmse: %s and %s differ in size" % (a, b))
    print("rmse %.9g" % float(numpy.sqrt(numpy.mean((pa - pb) ** 2))))
    print("mean %.9g %.9g" % (float(pa.mean()), float(pb.mean())))


def diff(a, b, out, limit):
    pa, pb = load_pixels(a), load_pixels(b)
    if pa.shape != pb.shape:
        raise SystemExit("diff: %s and %s differ in size" % (a, b))
    print("mean_rgb " + " ".join("%.9g" % v for v in list(pa.mean(axis=(0, 1))) + list(pb.mean(axis=(0, 1)))))
    ya, yb = pa.mean(axis=2), pb.mean(axis=2)
    t = numpy.clip((ya - yb) / numpy.maximum(yb, 0.02) / limit, -1.0, 1.0)
    h, w = t.shape
    rgba = numpy.ones((h, w, 4))
    rgba[:, :, 0] = numpy.where(t < 0, 1 + t, 1)  # t = -1: blue (0, 0, 1); 0: white; +1: red (1, 0, 0)
    rgba[:, :, 1] = 1 - numpy.abs(t)
    rgba[:, :, 2] = numpy.where(t > 0, 1 - t, 1)
    img = bpy.data.images.new("diff", w, h, alpha=True)
    img.pixels = rgba.reshape(-1).tolist()  # bottom row first, as load_pixels read them
    img.filepath_raw = out
    img.file_format = "PNG"
    img.save()


def fix_up_materials(gltf_path):
    """Applies what Blender 3.4's importer may not: KHR_materials_emissive_strength and
    KHR_materials_specular's specularFactor, read from the .gltf JSON by material name."""
    with open(gltf_path) as f:
        doc = json.load(f)
    for m in doc.get("materials", []):
        mat = bpy.data.materials.get(m.get("name", ""))
        if mat is None or not mat.use_nodes:
            continue
        ext = m.get("extensions", {})
        bsdf = next((n for n in mat.node_tree.nodes if n.type == "BSDF_PRINCIPLED"), None)
        strength = ext.get("KHR_materials_emissive_strength", {}).get("emissiveStrength")
        if strength is not None:
            for n in mat.node_tree.nodes:
                if n.type == "EMISSION":
                    n.inputs["Strength"].default_value = float(strength)
            if bsdf is not None and "Emission Strength" in bsdf.inputs:
                bsdf.inputs["Emission Strength"].default_value = float(strength)
            if bsdf is not None and not bsdf.inputs["Emission"].is_linked:
                bsdf.inputs["Emission"].default_value = list(m.get("emissiveFactor", [0, 0, 0])) + [1.0]
        spec = ext.get("KHR_materials_specular", {}).get("specularFactor")
        if spec is not None and bsdf is not None:
            # Principled v1's Specular input is F0 / 0.08: 0.5 is glTF's 4%; specularFactor scales it.
            bsdf.inputs["Specular"].default_value = 0.5 * float(spec)


def render(args):
    scene_path, out_path = os.path.abspath(args[1]), os.path.abspath(args[2])
    width = int(option(args, "--width", 256))
    height = int(option(args, "--height", 256))
    spp = int(option(args, "--spp", 64))
    depth = int(option(args, "--depth", 5))
    threads = int(option(args, "--threads", 2))
    seed = int(option(args, "--seed", 0))
    env = [float(v) for v in option(args, "--env", "0,0,0").split(",")]
    noise_threshold = option(args, "--noise-threshold", None)
    min_spp = int(option(args, "--min-spp", 0))

    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.import_scene.gltf(filepath=scene_path)
    fix_up_materials(scene_path)
    scene = bpy.context.scene
    cams = [o for o in scene.objects if o.type == "CAMERA"]
    if not cams:
        raise SystemExit("cycles_compare: %s has no camera" % scene_path)
    scene.camera = cams[0]

    world = bpy.data.worlds.new("env")
    world.use_nodes = True
    bg = world.node_tree.nodes["Background"]
    bg.inputs["Color"].default_value = (env[0], env[1], env[2], 1.0)
    bg.inputs["Strength"].default_value = 1.0
    scene.world = world

    r = scene.render
    r.engine = "CYCLES"
    r.resolution_x, r.resolution_y, r.resolution_percentage = width, height, 100
    r.threads_mode = "FIXED"
    r.threads = threads
    r.use_persistent_data = False
    r.film_transparent = False
    r.image_settings.file_format = "OPEN_EXR"
    r.image_settings.color_depth = "32"
    r.image_settings.exr_codec = "ZIP"
    r.filepath = out_path
    scene.view_settings.view_transform = "Standard"

    c = scene.cycles
    c.device = "CPU"
    c.samples = spp
    c.use_adaptive_sampling = noise_threshold is not None
    if noise_threshold is not None:
        c.adaptive_threshold = float(noise_threshold)
        c.adaptive_min_samples = min_spp
    c.use_denoising = False
    c.seed = seed
    c.use_animated_seed = False
    c.pixel_filter_type = "BOX"
    c.filter_width = 1.0
    bounces = max(depth - 1, 0)
    c.max_bounces = bounces
    c.diffuse_bounces = c.glossy_bounces = c.transmission_bounces = bounces
    c.volume_bounces = c.transparent_max_bounces = bounces
    c.sample_clamp_direct = 0.0
    c.sample_clamp_indirect = 0.0
    c.blur_glossy = 0.0
    c.light_sampling_threshold = 0.0
    c.use_layer_samples = "IGNORE"
    if hasattr(c, "time_limit"):
        c.time_limit = 0.0
    scene.view_layers[0].cycles.use_denoising = False

    t0, c0 = time.perf_counter(), time.process_time()
    bpy.ops.render.render(write_still=True)
    seconds, cpu = time.perf_counter() - t0, time.process_time() - c0
    print("cycles_render_seconds %.6f" % seconds)
    print("cycles_render_cpu_seconds %.6f" % cpu)  # all threads of the Blender process
    print("cycles_samples_per_second %.6g" % (width * height * spp / seconds))


def main():
    args = args_after_dashes()
    if not args:
        raise SystemExit(__doc__)
    if args[0] == "render":
        render(args)
    elif args[0] == "rmse":
        rmse(args[1], args[2])
    elif args[0] == "diff":
        diff(args[1], args[2], os.path.abspath(args[3]), float(option(args, "--range", 0.5)))
    else:
        raise SystemExit("cycles_compare: unknown mode %r" % args[0])


main()
