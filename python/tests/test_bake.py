"""relief.bake: `relief bake`'s maps as numpy arrays (python/bake_binding.cpp)."""
import numpy as np
import pytest

import relief


def write_obj(path, positions, faces, uvs=None):
    with open(path, "w") as f:
        for p in positions:
            f.write("v %.9g %.9g %.9g\n" % tuple(p))
        for t in uvs or []:
            f.write("vt %.9g %.9g\n" % (t[0], 1.0 - t[1]))  # OBJ's v runs up
        for face in faces:
            f.write("f " + " ".join(("%d/%d" % (i + 1, i + 1)) if uvs else str(i + 1) for i in face) + "\n")


def pyramid_pair(tmp_path, slope=0.32):
    """HIGH: one flat-faced pyramid over the unit square (apex height slope/2); LOW: the square, u = x, v = z."""
    a = slope / 2
    write_obj(tmp_path / "high.obj", [(0, 0, 0), (1, 0, 0), (1, 0, 1), (0, 0, 1), (0.5, a, 0.5)],
              [(1, 0, 4), (2, 1, 4), (3, 2, 4), (0, 3, 4)])
    write_obj(tmp_path / "low.obj", [(0, 0, 0), (1, 0, 0), (1, 0, 1), (0, 0, 1)], [(0, 2, 1), (0, 3, 2)],
              uvs=[(0, 0), (1, 0), (1, 1), (0, 1)])
    return str(tmp_path / "high.obj"), str(tmp_path / "low.obj")


def test_bake_returns_the_maps_as_arrays_with_the_analytic_facets(tmp_path):
    high, low = pyramid_pair(tmp_path)
    r = relief.bake(high, low, size=32, maps="normal,height,object-normal", max_front=0.3, max_back=0.01)
    assert r.normal.shape == (32, 32, 3) and r.normal.dtype == np.float32
    assert r.object_normal.shape == (32, 32, 3)
    assert r.height.shape == (32, 32) and r.miss.shape == (32, 32)
    assert r.texels_covered == 32 * 32 and r.texels_missed == 0
    assert np.allclose(np.linalg.norm(r.normal, axis=-1), 1, atol=1e-5)
    # Texel (row 16, column 28) lies on the facet facing +x: world normal ∝ (slope, 1, 0); in the
    # quad's frame (T = +x, B = -z, N = +y) that is ∝ (slope, 0, 1).
    want = np.array([0.32, 0.0, 1.0]) / np.hypot(0.32, 1.0)
    assert np.allclose(r.normal[16, 28], want, atol=1e-5)
    assert np.allclose(r.object_normal[16, 28], [want[0], want[2], 0.0], atol=1e-5)
    # Height: distance up to the facet; the encoding maps it back.
    x = (28 + 0.5) / 32
    assert r.height[16, 28] == pytest.approx(0.16 * (1 - 2 * abs(x - 0.5)), abs=1e-5)
    assert r.scale > 0 and 0 <= r.midlevel <= 1


def test_bake_is_the_same_for_one_and_two_threads(tmp_path):
    high, low = pyramid_pair(tmp_path)
    one = relief.bake(high, low, size=48, samples=4, threads=1)
    two = relief.bake(high, low, size=48, samples=4, threads=2)
    assert np.array_equal(one.normal.view(np.uint32), two.normal.view(np.uint32))
    assert np.array_equal(one.height.view(np.uint32), two.height.view(np.uint32))


def test_bake_bad_values_raise_the_cli_message_and_unknown_keywords_type_error(tmp_path):
    high, low = pyramid_pair(tmp_path)
    with pytest.raises(relief.Error, match="--size"):
        relief.bake(high, low, size=0)
    with pytest.raises(relief.Error, match="--max-front"):
        relief.bake(high, low, max_front=float("nan"))
    with pytest.raises(relief.Error, match="TEXCOORD_0"):
        relief.bake(low, high)  # HIGH as LOW: no UVs
    with pytest.raises(TypeError, match="gloss"):
        relief.bake(high, low, gloss=1)
    with pytest.raises(TypeError, match="size"):
        relief.bake(high, low, size="big")
