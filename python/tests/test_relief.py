"""Tests of the Python module `relief` (python/*.cpp), run by ctest (python_tests) with PYTHONPATH
at build/python, RELIEF_CLI at the relief executable and RELIEF_TEST_DATA at tests/data."""
import json
import os
import shutil
import signal
import subprocess
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import relief

HERE = Path(__file__).resolve().parent
DATA = Path(os.environ.get("RELIEF_TEST_DATA", HERE.parent.parent / "tests" / "data"))
CLI = os.environ.get("RELIEF_CLI", str(HERE.parent.parent / "build" / "relief"))
GLTF = DATA / "gltf" / "NormalTangentMirrorTest" / "NormalTangentMirrorTest.gltf"
MIKK = DATA / "mikktspace"
AOVS = ["normal", "geometric_normal", "tangent", "bitangent", "uv", "albedo", "depth"]
AOV_CHANNELS = {"uv": 2, "depth": 1}


def bits(a):
    """The float32 array's bit patterns, so that comparisons are exact (also for -0 and NaN)."""
    a = np.ascontiguousarray(a, dtype=np.float32)
    return a.view(np.uint32)


def test_render_returns_float32_arrays_of_the_image_shape():
    r = relief.render(demo="surfaces", width=24, height=16, spp=2, aov=AOVS)
    assert r.radiance.shape == (16, 24, 3)
    assert r.radiance.dtype == np.float32
    assert r.radiance.flags["C_CONTIGUOUS"]
    assert list(r.aovs.keys()) == AOVS
    for name, a in r.aovs.items():
        assert a.dtype == np.float32
        assert a.shape == (16, 24, AOV_CHANNELS.get(name, 3)), name
        assert np.isfinite(a).all(), name
    assert np.isfinite(r.radiance).all() and r.radiance.mean() > 0
    assert (r.samples_done, r.spp, r.complete) == (2, 2, True)
    assert isinstance(r.settings_hash, int) and r.settings_hash != 0
    assert relief.render(aov="uv", width=8, height=8, spp=1).aovs.keys() == {"uv"}


def test_render_equals_the_cli_exr_bit_for_bit(tmp_path):
    # Non-default options throughout: a keyword mapped to the wrong field changes the image.
    flags = {"width": 40, "height": 30, "spp": 3, "seed": 11, "max_depth": 3, "sampler": "sobol",
             "shading_normals": "chiang", "tangents": "mikktspace", "normal_map_aa": "off",
             "fov": 35.0, "look_from": "0,0.4,3", "look_at": "0,0,0", "env": "0.3,0.4,0.5"}
    aov = "normal,uv,depth"
    cli_exr = tmp_path / "cli.exr"
    argv = [CLI, "render", str(GLTF), "-q", "--aov", aov, "-o", str(cli_exr)]
    for k, v in flags.items():
        argv += ["--" + k.replace("_", "-"), str(v)]
    subprocess.run(argv, check=True, timeout=60)

    py_exr = tmp_path / "py.exr"
    r = relief.render(GLTF, aov=aov, output=py_exr, threads=2, **flags)
    assert r.files == [str(py_exr)]
    cli = relief.read_exr(cli_exr)
    assert sorted(cli.keys()) == ["", "depth", "normal", "uv"]
    assert np.array_equal(bits(cli[""]), bits(r.radiance))
    for name in ("normal", "uv", "depth"):
        assert np.array_equal(bits(cli[name]), bits(r.aovs[name])), name
    # output= writes what -o writes: the same bytes (pixels, channel layout, spp metadata).
    assert py_exr.read_bytes() == cli_exr.read_bytes()
    # ... and a changed option does change the image (the comparison above can fail).
    other = relief.render(GLTF, aov=aov, **{**flags, "max_depth": 1})
    assert not np.array_equal(bits(other.radiance), bits(r.radiance))


def test_render_is_identical_for_one_and_two_threads():
    a = relief.render(demo="default", width=32, height=24, spp=4, seed=3, threads=1, aov="albedo")
    b = relief.render(demo="default", width=32, height=24, spp=4, seed=3, threads=2, aov="albedo")
    assert np.array_equal(bits(a.radiance), bits(b.radiance))
    assert np.array_equal(bits(a.aovs["albedo"]), bits(b.aovs["albedo"]))
    assert a.settings_hash == b.settings_hash
    c = relief.render(demo="default", width=32, height=24, spp=4, seed=4, threads=2)
    assert not np.array_equal(bits(a.radiance), bits(c.radiance))
    assert c.settings_hash != a.settings_hash


def test_progress_is_called_on_the_calling_thread_with_increasing_counts():
    calls = []
    caller = threading.get_ident()
    r = relief.render(width=16, height=12, spp=6,
                      progress=lambda done, total: calls.append((done, total, threading.get_ident())))
    assert r.complete
    assert calls, "progress was never called"
    done = [c[0] for c in calls]
    assert done == sorted(set(done)) and 0 < done[0]
    assert calls[-1][:2] == (6, 6)
    assert all(c[1] == 6 and c[2] == caller for c in calls)


def test_ctrl_c_stops_the_render_and_returns_what_was_done():
    # 1200 passes of 64x48 take minutes here; SIGINT 0.2 s after the first finished pass must stop
    # the render within a pass or two (a pass takes milliseconds).
    timers = []

    def progress(done, total):
        if not timers:
            timers.append(threading.Timer(0.2, os.kill, (os.getpid(), signal.SIGINT)))
            timers[0].start()
            timers.append(time.monotonic())

    r = relief.render(width=64, height=48, spp=1200, threads=2, progress=progress)
    stopped = time.monotonic()
    timers[0].join()
    assert not r.complete
    assert 0 < r.samples_done < r.spp == 1200
    assert stopped - timers[1] < 5.0
    assert np.isfinite(r.radiance).all() and r.radiance.mean() > 0


def test_an_exception_in_progress_stops_the_render_and_propagates():
    calls = []

    def progress(done, total):
        calls.append(done)
        if len(calls) == 2:
            raise ValueError("stop here")

    start = time.monotonic()
    with pytest.raises(ValueError, match="stop here"):
        relief.render(width=64, height=48, spp=1200, threads=2, progress=progress)
    assert len(calls) == 2
    assert time.monotonic() - start < 10.0


def test_every_shading_normal_mode_and_the_default():
    """The keyword takes the CLI's modes; no keyword is the default, matte; 'microfacet' is the
    former name of schussler (the same image)."""
    kw = dict(width=48, height=32, spp=2)
    images = {m: relief.render(shading_normals=m, **kw).radiance for m in
              ["matte", "schussler", "flip", "chiang", "estevez", "microfacet"]}
    assert (bits(relief.render(**kw).radiance) == bits(images["matte"])).all()
    assert (bits(images["microfacet"]) == bits(images["schussler"])).all()
    for a in ["schussler", "flip", "chiang", "estevez"]:
        assert not (bits(images[a]) == bits(images["matte"])).all(), a
    with pytest.raises(relief.Error, match=r"^--shading-normals: unknown mode 'bump' \(known: matte\|schussler"):
        relief.render(shading_normals="bump", **kw)


def test_bad_options_and_files_raise_relief_error_with_the_cli_message(tmp_path):
    assert issubclass(relief.Error, RuntimeError)
    with pytest.raises(relief.Error) as e:
        relief.render(spp=0)
    assert str(e.value) == "--spp: expected an integer from 1 to 2147483647, got '0'"
    with pytest.raises(relief.Error, match=r"^--sampler: "):
        relief.render(sampler="halton", width=8, height=8, spp=1)
    with pytest.raises(relief.Error, match=r"^--displacement-method: expected tessellate, direct or auto"):
        relief.render(displacement_method="micro", width=8, height=8, spp=1)
    with pytest.raises(relief.Error, match=r"^--bvh-quality: expected auto, low, medium or high, got 'best'"):
        relief.render(bvh_quality="best", width=8, height=8, spp=1)
    with pytest.raises(relief.Error, match=r"^--aov: unknown AOV 'colour'"):
        relief.render(aov=["normal", "colour"], width=8, height=8, spp=1)
    missing = tmp_path / "missing.gltf"
    with pytest.raises(relief.Error) as e:
        relief.render(missing, spp=1)
    assert str(e.value) == f"{missing}: no such file"
    corrupt = tmp_path / "corrupt.gltf"
    corrupt.write_text('{"asset": {"version": "2.0"}, "meshes": [')
    with pytest.raises(relief.Error) as e:
        relief.render(corrupt, spp=1)
    assert str(e.value).startswith(f"{corrupt}: ") and "\n" not in str(e.value)
    with pytest.raises(relief.Error) as e:
        relief.tangents(missing)
    assert str(e.value) == f"{missing}: no such file"
    with pytest.raises(relief.Error, match=r"no such file"):
        relief.read_exr(tmp_path / "missing.exr")


def test_variant_keyword_picks_the_variants_materials(tmp_path):
    # KHR_materials_variants: variant= is --variant (a mapping on the model's one primitive).
    folder = tmp_path / "model"
    shutil.copytree(GLTF.parent, folder)
    path = folder / GLTF.name
    doc = json.loads(path.read_text())
    doc["materials"].append({"name": "Flat red", "pbrMetallicRoughness": {"baseColorFactor": [1, 0, 0, 1]}})
    doc["extensionsUsed"] = doc.get("extensionsUsed", []) + ["KHR_materials_variants"]
    doc.setdefault("extensions", {})["KHR_materials_variants"] = {"variants": [{"name": "red"}]}
    doc["meshes"][0]["primitives"][0]["extensions"] = {
        "KHR_materials_variants": {"mappings": [{"material": len(doc["materials"]) - 1, "variants": [0]}]}}
    path.write_text(json.dumps(doc))
    flags = {"width": 16, "height": 12, "spp": 1, "seed": 2, "threads": 2}
    plain = relief.render(path, **flags).radiance
    red = relief.render(path, variant="red", **flags).radiance
    assert not np.array_equal(bits(plain), bits(red))
    cli_exr = tmp_path / "cli.exr"
    subprocess.run([CLI, "render", str(path), "-q", "--variant", "red", "--width", "16", "--height", "12", "--spp", "1",
                    "--seed", "2", "-o", str(cli_exr)], check=True, timeout=60)
    assert np.array_equal(bits(relief.read_exr(cli_exr)[""]), bits(red))
    with pytest.raises(relief.Error) as e:
        relief.render(path, variant="blue", **flags)
    assert str(e.value) == f"{path}: variant 'blue' is not one of the file's variants: 'red'"


# One bad value per numeric keyword, and the message the CLI gives for its flag (the same table,
# src/relief/options/numeric_flags.cpp); the value as Python writes it.
BAD_NUMBERS = [
    ("width", 0, "--width: expected an integer from 1 to 16384, got '0'"),
    ("height", 16385, "--height: expected an integer from 1 to 16384, got '16385'"),
    ("spp", -4, "--spp: expected an integer from 1 to 2147483647, got '-4'"),
    ("spp", 2**40, "--spp: expected an integer from 1 to 2147483647, got '1099511627776'"),
    ("noise_threshold", -0.5, "--noise-threshold: expected a finite number >= 0 and <= 1, got '-0.5'"),
    ("noise_threshold", 2, "--noise-threshold: expected a finite number >= 0 and <= 1, got '2'"),
    ("min_spp", -1, "--min-spp: expected an integer from 0 to 2147483647, got '-1'"),
    ("max_depth", -1, "--max-depth: expected an integer from 0 to 2147483647, got '-1'"),
    ("threads", -2, "--threads: expected an integer from 0 to 2147483647, got '-2'"),
    ("seed", -1, "--seed: expected an integer from 0 to 9223372036854775807, got '-1'"),
    ("seed", 2**64, "--seed: expected an integer from 0 to 9223372036854775807, got '18446744073709551616'"),
    ("fov", 180.0, "--fov: expected a finite number >= 0 and < 180, got '180.0'"),
    ("bump_scale", float("inf"), "--bump-scale: expected a finite number, got 'inf'"),
    ("bump_scale", 1e39, "--bump-scale: expected a finite number, got '1e+39'"),
    ("displacement_scale", float("nan"), "--displacement-scale: expected a finite number, got 'nan'"),
    ("displacement_rate", 0, "--displacement-rate: expected a finite number > 0, got '0'"),
    ("displacement_budget", "0", "--displacement-budget: expected a byte count from 1 to 9223372036854775807 "
     "(K, M, G suffixes), got '0'"),
    ("exposure", float("-inf"), "--exposure: expected a finite number, got '-inf'"),
    ("exposure", 10**400, "--exposure: expected a finite number, got '" + str(10**400) + "'"),
    ("checkpoint_every", -1.5, "--checkpoint-every: expected a finite number >= 0, got '-1.5'"),
    ("max_image_dimension", 0, "--max-image-dimension: expected an integer from 1 to 2147483647, got '0'"),
    ("max_image_pixels", 0, "--max-image-pixels: expected an integer from 1 to 9223372036854775807, got '0'"),
    ("max_buffer_bytes", -1, "--max-buffer-bytes: expected a byte count from 1 to 9223372036854775807 "
     "(K, M, G suffixes), got '-1'"),
    ("max_accessor_count", 0, "--max-accessor-count: expected an integer from 1 to 9223372036854775807, got '0'"),
    ("max_triangles", 0, "--max-triangles: expected an integer from 1 to 9223372036854775807, got '0'"),
]


@pytest.mark.parametrize("keyword,value,message", BAD_NUMBERS, ids=[f"{k}={v!r}"[:40] for k, v, _ in BAD_NUMBERS])
def test_a_number_out_of_its_flags_range_raises_the_cli_message(keyword, value, message):
    with pytest.raises(relief.Error) as e:
        relief.render(**{**dict(width=8, height=8, spp=1), keyword: value})
    assert str(e.value) == message


def test_the_cli_refuses_those_numbers_with_the_same_message():
    for keyword, value, message in BAD_NUMBERS:
        if not isinstance(value, str) and (isinstance(value, float) or abs(value) > 2**63):
            continue  # Python's spelling of the value ('180.0', '1e+39') is not the one typed here
        flag = "--" + keyword.replace("_", "-")
        r = subprocess.run([CLI, "render", f"{flag}={value}", "-o", os.devnull], capture_output=True, text=True,
                           timeout=60)
        assert r.returncode == 1 and r.stdout == "" and r.stderr == f"relief: error: {message}\n", flag


def test_the_load_keywords_of_tangents_are_checked_too():
    with pytest.raises(relief.Error) as e:
        relief.tangents(MIKK / "a_quad.obj", max_triangles=0)
    assert str(e.value) == "--max-triangles: expected an integer from 1 to 9223372036854775807, got '0'"
    t = relief.tangents(MIKK / "a_quad.obj", max_triangles=2, max_buffer_bytes=1 << 20)
    assert len(t.face) > 0


def test_numbers_in_range_are_taken_as_given():
    # A float keyword takes an int; the edge values are in range.
    r = relief.render(width=1, height=16, spp=1, max_depth=0, seed=2**63 - 1, threads=1, fov=179,
                      bump_scale=-1, displacement_rate=1, exposure=0, checkpoint_every=0)
    assert r.radiance.shape == (16, 1, 3) and r.spp == 1


def test_unknown_keywords_and_wrong_types_raise_type_error():
    with pytest.raises(TypeError, match="unexpected keyword argument 'samples'"):
        relief.render(samples=4)
    with pytest.raises(TypeError, match="spp: expected int, got str"):
        relief.render(spp="4")
    with pytest.raises(TypeError, match="width: expected int, got bool"):
        relief.render(width=True)
    with pytest.raises(TypeError, match="unexpected keyword argument 'spp'"):
        relief.tangents(MIKK / "a_quad.obj", spp=4)


def read_reference(path):
    rows = [line.split() for line in path.read_text().splitlines()]
    face = np.array([int(r[0]) for r in rows], dtype=np.int32)
    corner = np.array([int(r[1]) for r in rows], dtype=np.int32)
    # %.9g round-trips binary32; parsing to double and rounding to float gives the same value.
    tangent = np.array([[float(x) for x in r[2:6]] for r in rows], dtype=np.float64).astype(np.float32)
    return face, corner, tangent


@pytest.mark.parametrize("mesh", sorted(p.name for p in MIKK.glob("*.obj")))
def test_tangents_equal_the_mikktspace_reference_bit_for_bit(mesh):
    t = relief.tangents(MIKK / mesh)
    face, corner, tangent = read_reference(MIKK / mesh.replace(".obj", ".tangents.txt"))
    assert t.tangent.dtype == np.float32 and t.tangent.shape == (len(face), 4)
    assert np.array_equal(t.face, face) and np.array_equal(t.corner, corner)
    assert np.array_equal(bits(t.tangent), bits(tangent))
    assert (t.mesh == -1).all() and (t.primitive == -1).all()


def test_tangents_of_a_gltf_are_what_the_cli_dumps():
    dump = subprocess.run([CLI, "tangents", str(GLTF), "--dump"], check=True, capture_output=True, text=True,
                          timeout=60).stdout
    t = relief.tangents(GLTF)
    rows = [line.split() for line in dump.splitlines()]
    assert len(rows) == len(t.face) > 0
    assert np.array_equal(t.face, [int(r[0]) for r in rows])
    assert np.array_equal(t.corner, [int(r[1]) for r in rows])
    ref = np.array([[float(x) for x in r[2:6]] for r in rows]).astype(np.float32)
    assert np.array_equal(bits(t.tangent), bits(ref))
    assert (t.mesh >= 0).all() and (t.primitive >= 0).all()
    assert set(np.unique(t.tangent[:, 3])) <= {-1.0, 1.0}


def test_other_python_threads_run_while_rendering():
    # The GIL is released during the render: a busy Python thread keeps counting meanwhile.
    count = [0]
    running = threading.Event()
    stop = threading.Event()

    def spin():
        running.set()
        while not stop.is_set():
            count[0] += 1

    spinner = threading.Thread(target=spin)
    spinner.start()
    running.wait()
    before = count[0]
    relief.render(width=64, height=48, spp=12, threads=1)
    during = count[0] - before
    stop.set()
    spinner.join()
    assert during > 10000


def test_adaptive_sampling_keywords_and_the_spp_aov():
    options = dict(demo="default", width=32, height=24, spp=16, seed=3, aov="spp")
    adaptive = relief.render(noise_threshold=0.05, min_spp=4, **options)
    counts = adaptive.aovs["spp"][..., 0]
    assert adaptive.complete
    assert counts.min() >= 4 and counts.max() <= 16 and counts.min() < counts.max()
    off = relief.render(noise_threshold=0.0, **options)
    assert (off.aovs["spp"] == 16).all()
    assert np.array_equal(bits(off.radiance), bits(relief.render(**options).radiance))


def test_checkpoint_and_resume_continue_to_the_uninterrupted_image(tmp_path):
    checkpoint = tmp_path / "render.ckpt"
    options = dict(demo="default", width=32, height=24, spp=16, seed=5, threads=2, aov="depth")

    sent = []

    def interrupt_after_three(done, total):
        if done >= 3 and not sent:  # (calls may skip passes)
            sent.append(done)
            os.kill(os.getpid(), signal.SIGINT)  # Ctrl-C, from inside the callback

    part = relief.render(checkpoint=checkpoint, progress=interrupt_after_three, **options)
    assert not part.complete and 3 <= part.samples_done < 16
    assert checkpoint.exists()
    resumed = relief.render(resume=checkpoint, **options)
    whole = relief.render(**options)
    assert resumed.complete and resumed.samples_done == 16
    assert np.array_equal(bits(resumed.radiance), bits(whole.radiance))
    assert np.array_equal(bits(resumed.aovs["depth"]), bits(whole.aovs["depth"]))
    with pytest.raises(relief.Error) as e:
        relief.render(resume=checkpoint, **{**options, "seed": 6})
    assert str(e.value).startswith(f"{checkpoint}: checkpoint was made with another scene")
    with pytest.raises(relief.Error, match=r"^--checkpoint-every needs --checkpoint FILE$"):
        relief.render(checkpoint_every=5.0, **options)


def test_read_image_gives_the_stored_codes_of_a_file_and_of_its_bytes(tmp_path):
    png = tmp_path / "demo.png"
    r = relief.render(width=12, height=8, spp=1, output=str(png))
    codes = relief.read_image(png)
    assert codes.shape == (8, 12, 3) and codes.dtype == np.uint8
    assert np.array_equal(codes, relief.read_image(png.read_bytes()))
    # The PNG is the clamped, sRGB-encoded radiance: dark pixels have low codes, bright ones high.
    lum = r.radiance.mean(axis=2)
    assert codes.mean(axis=2)[lum > np.percentile(lum, 90)].mean() > codes.mean(axis=2)[lum < np.percentile(lum, 10)].mean()
    exr = tmp_path / "demo.exr"
    relief.render(width=12, height=8, spp=1, output=str(exr))
    assert relief.read_image(exr).dtype == np.float32
    with pytest.raises(relief.Error, match="^<bytes>: "):
        relief.read_image(b"not an image")
    with pytest.raises(relief.Error, match="missing.png"):
        relief.read_image(tmp_path / "missing.png")


def test_bvh_quality_changes_the_build_not_the_image():
    # The same hits from any BVH (README: not part of the image), so the radiance is bit-identical.
    images = [relief.render(demo="surfaces", width=24, height=16, spp=2, bvh_quality=q).radiance for q in ("low", "high")]
    assert np.array_equal(bits(images[0]), bits(images[1]))
