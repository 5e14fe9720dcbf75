"""Headless Chromium for the browser tests (``test_browser.py``, ``test_site.py``): one way to start it.

The flags give WebGL in software (SwiftShader), so a page's pixels do not depend on a GPU, and
no background traffic. Chromium and chromedriver come from Debian (``apt-get install chromium
chromium-driver``, which ``make test`` does through ``tools/ensure_browser.sh`` when run as
root); without them a browser test fails, it does not skip. The JavaScript snippets read
meshcat's scene graph in the page (``viewer``, the global of meshcat's page).
"""

from __future__ import annotations

import contextlib
import io
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

CHROMIUM = Path("/usr/bin/chromium")
CHROMEDRIVER = Path("/usr/bin/chromedriver")
WIDTH, HEIGHT = 1280, 800
TIMEOUT = 30.0  # explicit waits [s]: generous for a 2-core CI machine

# Flags: headless, software WebGL (SwiftShader: --use-gl=swiftshader no longer gives WebGL in
# current Chromium; --enable-unsafe-swiftshader opts in), and no background traffic to Google
# services, which this machine's closed network refuses.
CHROMIUM_FLAGS = (
    "--headless=new",
    "--no-sandbox",  # runs as root in CI
    "--disable-gpu",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-dev-shm-usage",  # small /dev/shm in containers
    f"--window-size={WIDTH},{HEIGHT}",
)

# Looks a meshcat node up by its path ("/meshcat/scara/..."); null if there is none.
FIND_JS = """
function find(path) {
  let node = viewer.scene_tree;
  for (const part of path.split("/").filter((s) => s.length > 0)) {
    node = node.children[part];
    if (node === undefined) return null;
  }
  return node;
}
"""


# The page's scene, as seen by the camera: for each visual node, whether it is a visible mesh,
# its colour, where its centre projects on the screen [CSS px], and which robot mesh a ray from
# the camera through that pixel meets first.
SCENE_JS = (
    """
const [robotName, paths] = arguments;
const THREE = MeshCat.THREE;
"""
    + FIND_JS
    + """viewer.scene.updateMatrixWorld(true);
const canvas = viewer.renderer.domElement;
const rect = canvas.getBoundingClientRect();
const meshes = new Map();
const out = {nodes: {}, lines: {}, canvas: [rect.left, rect.top, rect.width, rect.height],
             ratio: window.devicePixelRatio};
for (const path of paths) {
  const node = find(path);
  const leaf = node && node.children["<object>"];
  if (!leaf) { out.nodes[path] = null; continue; }
  const obj = leaf.object;
  meshes.set(obj, path);
  let visible = true;
  for (let o = obj; o; o = o.parent) visible = visible && o.visible;
  const p = obj.getWorldPosition(new THREE.Vector3()).project(viewer.camera);
  out.nodes[path] = {
    type: obj.type, visible: visible, color: obj.material ? obj.material.color.getHex() : null,
    ndc: [p.x, p.y, p.z],
    x: rect.left + (p.x + 1) / 2 * rect.width, y: rect.top + (1 - p.y) / 2 * rect.height,
  };
}
const robot = find("/meshcat/" + robotName);
for (const path in out.nodes) {
  const n = out.nodes[path];
  if (!n || !robot) continue;
  const ray = new THREE.Raycaster();
  ray.setFromCamera(new THREE.Vector2(n.ndc[0], n.ndc[1]), viewer.camera);
  const hits = ray.intersectObject(robot.object, true).filter((h) => meshes.has(h.object));
  n.first = hits.length > 0 ? meshes.get(hits[0].object) : null;
}
for (const kind of ["desired", "executed"]) {
  const node = find("/meshcat/paths/" + kind);
  const leaf = node && node.children["<object>"];
  out.lines[kind] = leaf ? {type: leaf.object.type, points: leaf.object.geometry.attributes.position.count,
                            color: leaf.object.material.color.getHex()} : null;
}
const gl = viewer.renderer.getContext();
const info = gl.getExtension("WEBGL_debug_renderer_info");
out.webgl = info ? gl.getParameter(info.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER);
return out;
"""
)


# True once every visual node of the robot is a mesh in the page's scene graph.
NODES_READY_JS = """
const paths = arguments[0];
if (typeof viewer === "undefined") return false;
return paths.every((path) => {
  let node = viewer.scene_tree;
  for (const part of path.split("/").filter((s) => s.length > 0)) {
    node = node.children[part];
    if (node === undefined) return false;
  }
  const leaf = node.children["<object>"];
  return leaf !== undefined && leaf.object.isMesh === true;
});
"""

# Set a node's visibility, then call back after two frames (the render happens in the first).
SHOW_JS = """
const [path, visible, done] = arguments;
let node = viewer.scene_tree;
for (const part of path.split("/").filter((s) => s.length > 0)) node = node.children[part];
node.object.visible = visible;
viewer.set_dirty();
requestAnimationFrame(() => requestAnimationFrame(() => done(true)));
"""


@contextlib.contextmanager
def session() -> Iterator[object]:
    """One headless Chromium (a selenium WebDriver) with a fresh profile; always quit."""
    missing = [str(p) for p in (CHROMIUM, CHROMEDRIVER) if not os.access(p, os.X_OK)]
    if missing:
        pytest.fail(
            f"the browser test needs headless Chromium, missing: {', '.join(missing)}; install the Debian "
            "packages chromium and chromium-driver (apt-get install -y chromium chromium-driver; .ci/run does)",
            pytrace=False,
        )
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = str(CHROMIUM)
    for flag in CHROMIUM_FLAGS:
        options.add_argument(flag)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL", "performance": "ALL"})
    with tempfile.TemporaryDirectory(prefix="scara-pin-chromium-", ignore_cleanup_errors=True) as profile:
        options.add_argument(f"--user-data-dir={profile}")
        # An explicit driver path: Selenium Manager is never asked to download anything.
        driver = webdriver.Chrome(service=Service(executable_path=str(CHROMEDRIVER)), options=options)
        try:
            driver.set_script_timeout(TIMEOUT)
            yield driver
        finally:
            driver.quit()


def wait_for(driver, script: str, *args, timeout: float = TIMEOUT) -> None:
    from selenium.common.exceptions import TimeoutException
    from selenium.webdriver.support.ui import WebDriverWait

    try:
        WebDriverWait(driver, timeout, poll_frequency=0.1).until(lambda d: d.execute_script(script, *args))
    except TimeoutException:
        logs = driver.get_log("browser")
        pytest.fail(f"timed out after {timeout} s waiting for: {script[:200]}\nbrowser log: {logs}")


def flush_logs(driver) -> None:
    driver.get_log("browser")
    driver.get_log("performance")


def screenshot(driver, path: Path) -> np.ndarray:
    from PIL import Image

    png = driver.get_screenshot_as_png()
    path.write_bytes(png)
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)


def set_visible(driver, node: str, visible: bool) -> None:
    driver.execute_async_script(SHOW_JS, node, visible)


def console_errors(driver) -> list[dict]:
    """The SEVERE entries in the browser log since the last read, but a missing favicon.

    The browser asks every http server for /favicon.ico; meshcat's (and the site's) has none and
    answers 404, which Chromium logs as a SEVERE *network* entry. That one entry is not a page
    error.
    """
    return [
        e
        for e in driver.get_log("browser")
        if e["level"] == "SEVERE"
        and not (e.get("source") == "network" and e["message"].split(" ", 1)[0].endswith("/favicon.ico"))
    ]


def assert_no_errors(driver) -> None:
    """No SEVERE entry in the browser log since the last read (:func:`console_errors`)."""
    errors = console_errors(driver)
    assert errors == [], errors
