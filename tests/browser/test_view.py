"""The page of `relief view` in a real browser (Debian's headless chromium through chromedriver).

Starts `relief view` on 127.0.0.1 (--port 0), opens the page at 1280x800 and checks, against
`relief render` of the same scene and camera:
  - the image appears and refines (frames at more samples are closer to a converged render);
  - a click on a pixel shows the inspector, every field of /api/inspect, and its AOVs equal that
    pixel of `relief render --aov ...` at the same camera, size, seed and spp; status.command
    renders the image the page shows;
  - the normal-map toggle, A/B and the convention (with the diagnostics' warning) change the image;
    Stop and Continue; a drag, a pinch and a one-finger orbit move the camera (URL, state, image);
  - opening a copied URL restores the view (state, controls and image), in the same tab and fresh.
The page may only ever ask its own server for anything.

Environment (set by CMake's browser_tests): RELIEF_CLI (the relief binary), RELIEF_TEST_DATA
(tests/data), PYTHONPATH holding the relief module (relief.read_exr), RELIEF_VIEW_SCREENSHOT (where
the screenshot of the page with the inspector is written).
"""
import base64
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
import urllib.error
import urllib.request
from urllib.parse import parse_qsl, urlsplit

import numpy as np
import pytest
from selenium import webdriver
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.action_chains import ActionChains
from selenium.webdriver.common.by import By
from selenium.webdriver.common.keys import Keys
from selenium.webdriver.support.select import Select

import relief  # the module of this build (PYTHONPATH=build/python): relief.read_exr

CLI = os.environ.get("RELIEF_CLI", "")
DATA = os.environ.get("RELIEF_TEST_DATA", "")
SCENE = os.path.join(DATA, "gltf", "NormalTangentTest", "NormalTangentTest.glb")
SCREENSHOT = os.environ.get("RELIEF_VIEW_SCREENSHOT") or os.path.join(tempfile.gettempdir(), "relief_view_screenshot.png")
CHROMIUM, CHROMEDRIVER = "/usr/bin/chromium", "/usr/bin/chromedriver"

W, H = 128, 96
CAMERA = {"look_from": [0, -0.125, 2.6], "look_at": [0, -0.125, 0.035], "up": [0, 1, 0], "fov": 50}
REFINE_SPP = 256     # the progressive render watched frame by frame
SPP = 32             # everything after it
REFERENCE_SPP = 1024
AOVS = ["normal", "geometric_normal", "tangent", "bitangent", "uv", "albedo", "depth"]
URL_FIELDS = ["look_from", "look_at", "up", "fov", "normal_maps", "normal_map_convention", "shading_normals",
              "spp", "env", "aov", "exposure", "tonemap"]


def camera_flags(cam):
    return ["--look-from", ",".join(map(str, cam["look_from"])), "--look-at", ",".join(map(str, cam["look_at"])),
            "--up", ",".join(map(str, cam["up"])), "--fov", str(cam["fov"])]


def read_png(data):
    """RGB in [0, 1] of PNG bytes, decoded by relief's own reader (relief.read_image: 8/16-bit codes)."""
    img = relief.read_image(bytes(data))
    img = img / (65535.0 if img.dtype == np.uint16 else 255.0)
    if img.shape[2] in (1, 2):
        img = np.repeat(img[..., :1], 3, axis=2)
    return img[..., :3]


def rmse(a, b):
    assert a.shape == b.shape, (a.shape, b.shape)
    return float(np.sqrt(np.mean((a - b) ** 2)))


# ---- waiting, the server's API -------------------------------------------------------------------
def wait_until(what, fn, timeout=30.0, interval=0.05):
    """fn() until it returns something truthy; an AssertionError naming `what` after timeout s."""
    end = time.monotonic() + timeout
    last = None
    while True:
        try:
            last = fn()
            if last:
                return last
        except (urllib.error.URLError, ConnectionError) as e:
            last = e
        if time.monotonic() > end:
            raise AssertionError("timed out after %.0f s waiting for %s (last: %r)" % (timeout, what, last))
        time.sleep(interval)


class Server:
    def __init__(self, url, proc, folder):
        self.url, self.proc, self.folder = url, proc, folder

    def get(self, path):
        with urllib.request.urlopen(self.url + path.lstrip("/"), timeout=10) as r:
            return r.read()

    def status(self):
        return json.loads(self.get("api/status"))

    def post(self, path, body=None):
        req = urllib.request.Request(self.url + path.lstrip("/"), data=json.dumps(body or {}).encode(),
                                     headers={"Content-Type": "application/json"}, method="POST")
        with urllib.request.urlopen(req, timeout=10) as r:
            return json.loads(r.read())


def close(a, b, rel=1e-6):
    if isinstance(a, (list, tuple)):
        return isinstance(b, (list, tuple)) and len(a) == len(b) and all(close(x, y, rel) for x, y in zip(a, b))
    if isinstance(a, (int, float)) and not isinstance(a, bool):
        return isinstance(b, (int, float)) and abs(a - b) <= rel * max(1.0, abs(a), abs(b))
    return a == b


def state_matches(state, expected):
    return all(close(expected[k], state.get(k)) for k in expected)


def run(cmd, **kw):
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=120, **kw)
    assert p.returncode == 0, "%s failed (%d):\n%s" % (shlex.join(cmd), p.returncode, p.stderr[-2000:])
    return p


# ---- fixtures ------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def work():
    assert CLI and os.access(CLI, os.X_OK), "RELIEF_CLI must name the relief binary (got %r)" % CLI
    assert os.path.isfile(SCENE), "test data missing: %s" % SCENE
    with tempfile.TemporaryDirectory(prefix="relief_view_test_") as d:
        yield d


@pytest.fixture(scope="module")
def references(work):
    """relief render of the test camera: converged (PNG) and at SPP with every AOV (EXR). Started in
    the background at once; .get(name) waits for one."""
    jobs = {
        "converged": [CLI, "render", SCENE, "--width", str(W), "--height", str(H), "--spp", str(REFERENCE_SPP),
                      "--seed", "1", *camera_flags(CAMERA), "-q", "-o", os.path.join(work, "converged.png")],
        "aovs": [CLI, "render", SCENE, "--width", str(W), "--height", str(H), "--spp", str(SPP),
                 *camera_flags(CAMERA), "--aov", ",".join(AOVS), "-q", "-o", os.path.join(work, "aovs.exr")],
    }
    procs = {k: subprocess.Popen(v, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True) for k, v in jobs.items()}

    class Refs:
        def get(self, name):
            p = procs[name]
            _, err = p.communicate(timeout=120)
            assert p.returncode == 0, "%s failed: %s" % (shlex.join(jobs[name]), err)
            return jobs[name][-1]
    try:
        yield Refs()
    finally:
        for p in procs.values():
            if p.poll() is None:
                p.kill()
            p.wait()


@pytest.fixture(scope="module")
def server(work):
    out = open(os.path.join(work, "view.stdout"), "w+")
    err = open(os.path.join(work, "view.stderr"), "w+")
    cmd = [CLI, "view", SCENE, "--width", str(W), "--height", str(H), "--spp", str(SPP), *camera_flags(CAMERA),
           "--threads", "1", "--port", "0"]
    proc = subprocess.Popen(cmd, stdout=out, stderr=err, stdin=subprocess.DEVNULL, cwd=work)
    try:
        def first_line():
            assert proc.poll() is None, "relief view exited (%s): %s" % (proc.returncode, open(err.name).read()[-2000:])
            text = open(out.name).read()
            return text.split("\n", 1)[0] if "\n" in text else None
        line = wait_until("relief view's first line", first_line, timeout=30)
        m = re.fullmatch(r"relief view: (http://127\.0\.0\.1:(\d+)/)", line)
        assert m and int(m.group(2)) > 0, "unexpected first line: %r" % line
        yield Server(m.group(1), proc, work)
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
        out.close()
        err.close()


@pytest.fixture(scope="module")
def browser(work):
    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    for a in ["--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--window-size=1280,800",
              "--no-first-run", "--no-default-browser-check", "--disable-extensions", "--disable-background-networking",
              "--disable-component-update", "--disable-sync", "--disable-default-apps", "--no-pings",
              "--disable-domain-reliability", "--user-data-dir=" + os.path.join(work, "chromium")]:
        opts.add_argument(a)
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER, log_output=os.path.join(work, "chromedriver.log")),
                              options=opts)
    try:
        driver.set_page_load_timeout(30)
        driver.set_script_timeout(20)
        driver.execute_cdp_cmd("Emulation.setDeviceMetricsOverride",
                               {"width": 1280, "height": 800, "deviceScaleFactor": 1, "mobile": False})
        yield driver
    finally:
        driver.quit()


# ---- the page --------------------------------------------------------------------------------------
GRAB_FRAME = """
const done = arguments[arguments.length - 1];
const img = document.getElementById('frame');
const info = {src: img.currentSrc || img.src, frame: img.dataset.frame, spp: img.dataset.spp};
if (!info.src.startsWith('blob:')) { done(null); return; }
fetch(info.src).then((r) => r.arrayBuffer()).then((buf) => {
  const b = new Uint8Array(buf); let s = '';
  for (let i = 0; i < b.length; i += 0x8000) s += String.fromCharCode.apply(null, b.subarray(i, i + 0x8000));
  info.png = btoa(s); done(info);
}).catch((e) => done({error: String(e)}));
"""


def shown_frame(driver):
    """The image the page shows: (frame, spp, pixels), or None while there is none."""
    info = driver.execute_async_script(GRAB_FRAME)
    if not info or "png" not in info:
        return None
    return int(info["frame"]), int(info["spp"]), read_png(base64.b64decode(info["png"]))


def shown_frame_number(driver):
    return driver.execute_script("return document.getElementById('frame').dataset.frame || null")


def page_state(driver):
    """The view state in the page's URL (its hash), A/B sets left out."""
    frag = urlsplit(driver.current_url).fragment
    out = {}
    for k, v in parse_qsl(frag, keep_blank_values=True):
        if k in ("look_from", "look_at", "up"):
            out[k] = [float(x) for x in v.split(",")]
        elif k in ("fov", "exposure"):
            out[k] = float(v)
        elif k == "spp":
            out[k] = int(v)
        elif k in URL_FIELDS:
            out[k] = v
    return out


def final_frame(driver, server, expect=None, timeout=40):
    """Waits until the server is done at its target spp (with `expect` in its state) and the page shows
    that frame; returns (status, pixels)."""
    def ready():
        s = server.status()
        if expect and not state_matches(s["state"], expect):
            return None
        if s["running"] or s["preview"] or s["spp"] != s["target_spp"]:
            return None
        if shown_frame_number(driver) != str(s["frame"]):
            return None
        f = shown_frame(driver)
        return (s, f) if f and f[0] == s["frame"] else None
    s, (frame, spp, pixels) = wait_until("the final frame (%r)" % (expect,), ready, timeout=timeout)
    assert spp == s["target_spp"] and pixels.shape == (H, W, 3), (spp, pixels.shape)
    return s, pixels


def assert_only_own_server(driver, server):
    urls = driver.execute_script(
        "return performance.getEntriesByType('navigation').concat(performance.getEntriesByType('resource'))"
        ".map((e) => e.name)")
    assert urls, "no requests recorded"
    foreign = [u for u in urls if not (u.startswith(server.url) or u.startswith("blob:") or u.startswith("data:"))]
    assert not foreign, "the page requested something outside its server: %r" % foreign


def assert_no_console_errors(driver):
    errors = [e for e in driver.get_log("browser") if e.get("level") == "SEVERE"]
    assert not errors, "console errors: %r" % errors


def img_rect(driver):
    return driver.execute_script(
        "const r = document.getElementById('frame').getBoundingClientRect();"
        "return {left: r.left, top: r.top, width: r.width, height: r.height}")


def client_point(driver, x, y):
    """Viewport coordinates (integers) inside full-resolution pixel (x, y) of the image."""
    r = img_rect(driver)
    return (int(math.floor(r["left"] + (x + 0.5) * r["width"] / W)),
            int(math.floor(r["top"] + (y + 0.5) * r["height"] / H)))


def click_pixel(driver, x, y):
    cx, cy = client_point(driver, x, y)
    actions = ActionChains(driver)
    actions.w3c_actions.pointer_action.move_to_location(cx, cy)
    actions.w3c_actions.pointer_action.click()
    actions.perform()


# ---- the tests, in order: one page and one server for the module ------------------------------------
def test_page_shows_the_render_and_it_refines(server, browser, references):
    # The URL's state is sent before any frame is shown: here only spp, so the render restarts and is
    # watched from its first frames.
    browser.get(server.url + "#spp=%d" % REFINE_SPP)
    wait_until("the page to start", lambda: browser.execute_script("return document.body.dataset.ready === '1'"),
               timeout=20)
    wait_until("spp from the URL", lambda: server.status()["state"]["spp"] == REFINE_SPP, timeout=10)

    frames = {}
    def collect():
        n = shown_frame_number(browser)
        if n is not None and int(n) not in frames:
            f = shown_frame(browser)
            if f:
                frames[f[0]] = f
        s = server.status()
        return not s["running"] and s["spp"] == REFINE_SPP and str(s["frame"]) == shown_frame_number(browser) \
            and s["frame"] in frames
    wait_until("the progressive render to finish", collect, timeout=60, interval=0.03)

    by_spp = {}
    for _, spp, px in sorted(frames.values()):
        assert px.shape == (H, W, 3), px.shape
        if spp > 0:
            by_spp.setdefault(spp, px)
    spps = sorted(by_spp)
    assert spps[-1] == REFINE_SPP
    assert len(spps) >= 3, "the page showed too few steps of the render: spp %r" % spps
    first, last = spps[0], spps[-1]
    middle = min(spps[1:-1], key=lambda s: abs(math.log(s) - 0.5 * (math.log(first) + math.log(last))))
    converged = read_png(open(references.get("converged"), "rb").read())
    errors = [rmse(by_spp[s], converged) for s in (first, middle, last)]
    assert errors[0] > errors[1] > errors[2], "frames at spp %r: RMSE %r" % ((first, middle, last), errors)
    assert errors[2] < 0.01, errors

    # The URL now holds the whole state: the camera given to relief view and the URL's spp.
    st = page_state(browser)
    assert set(st) == set(URL_FIELDS), sorted(st)
    assert state_matches(st, dict(CAMERA, spp=REFINE_SPP)), st
    s = server.status()
    assert state_matches(s["state"], st), (s["state"], st)
    assert browser.find_element(By.ID, "spp").text == str(REFINE_SPP)
    assert browser.find_element(By.ID, "target-spp").text == str(REFINE_SPP)
    assert "samples/s" in browser.find_element(By.ID, "rate").text
    assert browser.find_element(By.ID, "command").text == s["command"] and s["command"].startswith("relief render ")
    assert browser.find_element(By.ID, "save-exr").get_attribute("href") == server.url + "api/save.exr"
    assert browser.find_element(By.ID, "save-png").get_attribute("href") == server.url + "api/save.png"
    # Diagnostics: one card per normal map of the scene, as the status lists them.
    cards = browser.find_elements(By.CSS_SELECTOR, "#normal-maps .nmap")
    assert len(cards) == len(s["normal_maps"]) >= 1
    for card, m in zip(cards, s["normal_maps"]):
        assert m["material"] in card.text
        assert card.find_element(By.CSS_SELECTOR, '[data-diag="convention_in_use"]').text == m["convention_in_use"]
        assert bool(card.find_elements(By.CSS_SELECTOR, '[data-diag="warning"]')) == bool(m["disagrees"])
    assert_only_own_server(browser, server)
    assert_no_console_errors(browser)


def test_inspector_shows_the_pixels_aovs(server, browser, references):
    # The spp control: fewer samples from here on.
    box = browser.find_element(By.ID, "spp-target")
    box.send_keys(Keys.CONTROL, "a")
    box.send_keys(str(SPP), Keys.ENTER)
    s, pixels = final_frame(browser, server, {"spp": SPP})
    assert page_state(browser)["spp"] == SPP

    exr = relief.read_exr(references.get("aovs"))
    depth = exr["depth"][..., 0]
    # Pixels on the surface (every sample a hit: depth > 0 at it and its neighbours), and one of sky.
    picks = [(40, 30), (100, 70)]
    for x, y in picks:
        assert (depth[y - 1:y + 2, x - 1:x + 2] > 0).all(), "pixel %r is not inside the surface" % ((x, y),)
    sky = (3, 2)
    assert depth[sky[1], sky[0]] == 0, "pixel %r is not sky" % (sky,)

    for x, y in [sky] + picks:   # a surface pixel last: the screenshot shows its inspector
        click_pixel(browser, x, y)
        field = lambda name: browser.find_element(By.CSS_SELECTOR, '[data-field="%s"]' % name).text
        wait_until("the inspector at %r" % ((x, y),), lambda: browser.find_elements(
            By.CSS_SELECTOR, '[data-field="x"]') and field("x") == str(x) and field("y") == str(y)
            and field("samples") == str(SPP), timeout=10)
        # Every field of /api/inspect is in the panel, numbers printed as the JSON gives them.
        raw = json.loads(server.get("api/inspect?x=%d&y=%d" % (x, y)), parse_float=str, parse_int=str)
        def leaves(obj, prefix=""):
            for k, v in obj.items():
                path = prefix + k
                if isinstance(v, dict):
                    yield from leaves(v, path + ".")
                else:
                    yield path, v
        shown = {}
        for path, v in leaves(raw):
            if isinstance(v, list):
                want = ", ".join(v)
            elif v is None:
                want = "null"
            elif isinstance(v, bool):
                want = "true" if v else "false"
            else:
                want = str(v)
            shown[path] = field(path)
            assert shown[path] == want, "inspector %s: shows %r, the server says %r" % (path, shown[path], want)
        # ... and those are the numbers relief render writes for the pixel.
        def numbers(path):
            return np.array([float(t) for t in shown[path].split(",")], np.float32)
        for name in AOVS:
            got, want = numbers("aovs." + name), exr[name][y, x].astype(np.float32)
            assert np.array_equal(got, want), "aovs.%s at %r: page %r, relief render %r" % (name, (x, y), got, want)
        assert np.array_equal(numbers("radiance"), exr[""][y, x].astype(np.float32)), (shown["radiance"], exr[""][y, x])
        assert shown["hit"] == ("false" if (x, y) == sky else "true")
    marker = browser.find_element(By.ID, "marker")
    assert marker.is_displayed()

    # The command line reproduces the image the page shows.
    argv = shlex.split(s["command"])
    assert argv[:2] == ["relief", "render"], argv
    clean = []
    i = 2
    while i < len(argv):
        if argv[i] in ("-o", "--output"):
            i += 2
            continue
        if argv[i].startswith("--output=") or argv[i] in ("-q", "--quiet"):
            i += 1
            continue
        clean.append(argv[i])
        i += 1
    out = os.path.join(server.folder, "command.png")
    run([CLI, "render", *clean, "-q", "-o", out], cwd=server.folder)
    assert np.array_equal(read_png(open(out, "rb").read()), pixels), "status.command renders another image"

    browser.save_screenshot(SCREENSHOT)
    shot = open(SCREENSHOT, "rb").read()
    assert struct.unpack(">II", shot[16:24]) == (1280, 800), "screenshot is not 1280x800"
    assert_no_console_errors(browser)


def test_normal_maps_toggle_and_ab(server, browser):
    s, on = final_frame(browser, server, {"normal_maps": "on"})
    box = browser.find_element(By.ID, "normal_maps")
    assert box.is_selected()
    box.click()
    s, off = final_frame(browser, server, {"normal_maps": "off"})
    assert page_state(browser)["normal_maps"] == "off"
    assert rmse(on, off) > 0.01, "normal maps off renders the same image (RMSE %g)" % rmse(on, off)

    # A/B preset "normal maps on / off": shows A (on) at once; the toggle goes to B and back.
    Select(browser.find_element(By.ID, "ab-preset")).select_by_value("normal_maps")
    s, a = final_frame(browser, server, {"normal_maps": "on"})
    assert np.array_equal(a, on), "A (normal maps on) is not the first normal-maps-on image"
    assert "ab=A" in browser.current_url
    browser.find_element(By.ID, "ab-toggle").click()
    s, b = final_frame(browser, server, {"normal_maps": "off"})
    assert np.array_equal(b, off)
    assert not browser.find_element(By.ID, "normal_maps").is_selected()
    browser.find_element(By.ID, "ab-toggle").click()
    final_frame(browser, server, {"normal_maps": "on"})
    assert browser.find_element(By.ID, "normal_maps").is_selected()

    # The convention control: DirectX on this OpenGL map changes the image, and the diagnostics warn;
    # their "Try opengl" button sets OpenGL, the file's own convention: the first image again.
    warnings = lambda: browser.find_elements(By.CSS_SELECTOR, '#normal-maps [data-diag="warning"]')
    assert not warnings() and not browser.find_element(By.ID, "nm-warning").is_displayed()
    Select(browser.find_element(By.ID, "normal_map_convention")).select_by_value("directx")
    s, directx = final_frame(browser, server, {"normal_map_convention": "directx"})
    assert rmse(directx, on) > 0.005, "the DirectX convention renders the same image"
    wait_until("the convention warning", lambda: warnings() and browser.find_element(By.ID, "nm-warning").is_displayed(),
               timeout=10)
    assert server.status()["normal_maps"][0]["disagrees"] is True
    warnings()[0].find_element(By.TAG_NAME, "button").click()
    s, opengl = final_frame(browser, server, {"normal_map_convention": "opengl"})
    assert np.array_equal(opengl, on)
    wait_until("the warning to go", lambda: not warnings(), timeout=10)
    assert browser.find_element(By.ID, "normal_map_convention").get_attribute("value") == "opengl"
    assert_no_console_errors(browser)


def test_stop_and_continue(server, browser):
    box = browser.find_element(By.ID, "spp-target")
    box.send_keys(Keys.CONTROL, "a")
    box.send_keys("100000", Keys.ENTER)
    wait_until("a long render", lambda: server.status()["state"]["spp"] == 100000 and server.status()["spp"] > 0,
               timeout=10)
    wait_until("an ETA", lambda: browser.find_element(By.ID, "eta").text.endswith(("s", "min")), timeout=5)
    browser.find_element(By.ID, "btn-stop").click()
    wait_until("the render to stop", lambda: not server.status()["running"], timeout=10)
    spp = server.status()["spp"]
    time.sleep(0.3)
    assert server.status()["spp"] == spp < 100000, "samples were added after Stop"
    wait_until("the stopped state", lambda: browser.find_element(By.ID, "run-state").text == "stopped"
               and browser.find_element(By.ID, "btn-continue").is_enabled(), timeout=5)
    browser.find_element(By.ID, "btn-continue").click()
    wait_until("the render to continue", lambda: server.status()["spp"] > spp, timeout=10)
    box.send_keys(Keys.CONTROL, "a")
    box.send_keys(str(SPP), Keys.ENTER)
    final_frame(browser, server, {"spp": SPP})
    assert_no_console_errors(browser)


def test_drag_orbits_the_camera(server, browser):
    before, image_before = final_frame(browser, server)
    url_before = page_state(browser)
    cx, cy = client_point(browser, W // 2, H // 2)
    actions = ActionChains(browser)
    pointer = actions.w3c_actions.pointer_action
    pointer.move_to_location(cx, cy)
    pointer.pointer_down()
    for i in range(1, 7):
        pointer.move_to_location(cx + 12 * i, cy - 3 * i)
    actions.perform()
    try:
        # Held down: the page asks for preview frames.
        wait_until("preview while dragging", lambda: server.status()["preview"], timeout=10)
    finally:
        actions = ActionChains(browser)
        actions.w3c_actions.pointer_action.move_to_location(cx + 80, cy - 20)
        actions.w3c_actions.pointer_action.pointer_up()
        actions.perform()
    after, image_after = final_frame(browser, server, {"preview": False}, timeout=40)
    st = after["state"]
    assert not close(st["look_from"], before["state"]["look_from"], 1e-3), "the drag did not move the camera"
    # An orbit about look_at: look_at and the distance to it stay.
    assert close(st["look_at"], before["state"]["look_at"], 1e-6)
    dist = lambda s: float(np.linalg.norm(np.subtract(s["look_from"], s["look_at"])))
    assert abs(dist(st) - dist(before["state"])) < 1e-4 * dist(before["state"])
    url_after = page_state(browser)
    assert not close(url_after["look_from"], url_before["look_from"], 1e-3)
    assert state_matches(st, url_after), (st, url_after)
    assert rmse(image_after, image_before) > 0.01, "the image did not change with the camera"
    assert_no_console_errors(browser)


def test_touch_pinch_and_orbit(server, browser):
    before, image_before = final_frame(browser, server)
    dist = lambda s: float(np.linalg.norm(np.subtract(s["state"]["look_from"], s["state"]["look_at"])))
    touch = lambda kind, points: browser.execute_cdp_cmd("Input.dispatchTouchEvent", {
        "type": kind, "touchPoints": [{"x": x, "y": y, "id": i} for i, (x, y) in enumerate(points)]})
    cx, cy = client_point(browser, W // 2, H // 2)
    # Two fingers 100 px apart spread to 200 px: dolly in to half the distance.
    touch("touchStart", [(cx - 50, cy), (cx + 50, cy)])
    for k in range(1, 11):
        touch("touchMove", [(cx - 50 - 5 * k, cy), (cx + 50 + 5 * k, cy)])
        time.sleep(0.02)
    wait_until("preview while pinching", lambda: server.status()["preview"], timeout=10)
    touch("touchEnd", [])
    pinched, _ = final_frame(browser, server, {"preview": False})
    ratio = dist(pinched) / dist(before)
    assert abs(ratio - 0.5) < 0.05, "a pinch from 100 to 200 px changed the distance by %g" % ratio
    # One finger orbits: the distance stays, the camera moves.
    touch("touchStart", [(cx, cy)])
    for k in range(1, 11):
        touch("touchMove", [(cx + 6 * k, cy)])
        time.sleep(0.02)
    touch("touchEnd", [])
    wait_until("the orbit", lambda: not close(server.status()["state"]["look_from"], pinched["state"]["look_from"], 1e-3),
               timeout=10)
    orbited, image = final_frame(browser, server, {"preview": False})
    assert abs(dist(orbited) - dist(pinched)) < 1e-4 * dist(pinched)
    assert state_matches(orbited["state"], page_state(browser))
    assert rmse(image, image_before) > 0.01
    assert_no_console_errors(browser)


def test_opening_a_copied_url_restores_the_view(server, browser):
    # A view that differs from the start in camera and controls.
    browser.find_element(By.ID, "normal_maps").click()
    Select(browser.find_element(By.ID, "shading_normals")).select_by_value("flip")
    Select(browser.find_element(By.ID, "aov")).select_by_value("normal")
    saved_status, saved_image = final_frame(browser, server, {"normal_maps": "off", "shading_normals": "flip",
                                                               "aov": "normal"})
    saved_url = browser.current_url
    saved = page_state(browser)
    assert state_matches(saved_status["state"], saved)

    # Someone else changes everything (the open page follows); then the copied URL is opened again:
    # pasted into the same tab (only the hash changes, no reload), then in a fresh page load.
    other = {"look_from": [1.5, 0.5, 2.0], "normal_maps": "on", "shading_normals": "schussler", "aov": "beauty",
             "spp": 8}
    for fresh in (False, True):
        server.post("api/state", other)
        final_frame(browser, server, other)
        wait_until("the page to follow the server", lambda: state_matches(page_state(browser), other), timeout=10)
        if fresh:
            browser.get("about:blank")
        browser.get(saved_url)
        if fresh:
            wait_until("the page to start",
                       lambda: browser.execute_script("return document.body.dataset.ready === '1'"), timeout=20)
        restored, image = final_frame(browser, server, saved)
        assert state_matches(restored["state"], saved), (restored["state"], saved)
        assert browser.current_url == saved_url
        assert not browser.find_element(By.ID, "normal_maps").is_selected()
        assert browser.find_element(By.ID, "shading_normals").get_attribute("value") == "flip"
        assert browser.find_element(By.ID, "aov").get_attribute("value") == "normal"
        assert np.array_equal(image, saved_image), \
            "the restored view renders another image (RMSE %g)" % rmse(image, saved_image)
    assert_only_own_server(browser, server)
    assert_no_console_errors(browser)
