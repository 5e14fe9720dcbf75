"""Headless Chromium opens the viewer as a user would: the exported HTML file and the live page.

For each page the test waits (explicitly, no fixed sleeps) until the scene holds the robot,
then checks three things in the browser and in screenshots written to pytest's temporary
directory (``<basetemp>/browser0/``, beside the load timings), never into the checkout:

1. the scene graph (JavaScript in the page): every visual geometry of the URDF is a visible
   mesh at ``/meshcat/scara/visuals/<name>``, with the URDF material's colour, and both tool
   paths are lines with one vertex per sample;
2. the pixels: screenshots with the robot shown and hidden differ around the screen projection
   of every geometry (the robot is drawn where it projects, inside the frame), the colour there
   is the URDF colour of the mesh the camera sees first, and hiding the paths changes pixels;
3. the logs: no JavaScript error in the browser log, WebGL is on (SwiftShader, in software),
   and the HTML file made no network request.

Chromium and chromedriver come from Debian (``apt-get install chromium chromium-driver``, which
``make test`` does through ``tools/ensure_browser.sh`` when run as root); without them the test
fails, it does not skip.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import chromium
import numpy as np
import pytest
from chromium import (
    FIND_JS,
    NODES_READY_JS,
    SCENE_JS,
    assert_no_errors,
    flush_logs,
    screenshot,
    set_visible,
    wait_for,
)

from scara_pin.cli import main
from scara_pin.viz import viewer as vis
from scara_pin.viz.demo import demo_result
from scara_pin.viz.motion import DESIRED_COLOR, EXECUTED_COLOR
from scara_pin.viz.server import start_server

pytestmark = pytest.mark.browser

SEEK = 1.0  # the HTML animation is paused at this time [s] for the screenshots


# True once every node is at its expected position [m] and the camera aims at the target [m].
POSE_JS = (
    """
const [expected, target, offset] = arguments;
"""
    + FIND_JS
    + """const close = (v, w) => v.toArray().every((c, i) => Math.abs(c - w[i]) < 1e-5);
// The viewer aims at the world origin, so the scene is moved by -target (see set_camera).
const root = find("/meshcat");
if (!root || !close(root.object.position, target.map((c) => -c))) return false;
if (!close(viewer.camera.position, offset)) return false;
return Object.entries(expected).every(([path, xyz]) => {
  const node = find(path);
  return node !== null && close(node.object.position, xyz);
});
"""
)


@pytest.fixture(scope="module")
def artifacts(tmp_path_factory) -> Path:
    """Where the screenshots and timings go: pytest's temporary directory, never the checkout."""
    return tmp_path_factory.mktemp("browser")


@pytest.fixture(scope="module")
def browser():
    """One headless Chromium for the module, with a fresh profile; always quit."""
    with chromium.session() as driver:
        yield driver


@pytest.fixture
def live_viewer(scara, request):
    """A meshcat server (it picks free ports) with the SCARA in it; always stopped."""
    server = start_server()
    request.addfinalizer(server.close)
    viewer = vis.RobotViewer(scara, server=server)
    request.addfinalizer(viewer.close)
    yield viewer
    viewer.close()
    server.close()
    assert not server.alive


def test_exported_html_draws_the_robot_offline(browser, scara, artifacts, tmp_path, capsys):
    page = tmp_path / "scara.html"
    assert main(["view", "--html", str(page)]) == 0  # as a user makes it
    capsys.readouterr()
    demo = demo_result(scara)  # what `scara-pin view` shows, made the same way
    viewer = vis.RobotViewer(scara)
    vis.play(viewer, demo.t, demo.q, x_desired=demo.x_desired, x=demo.x, animate=True, loop=True)
    flush_logs(browser)
    start = time.perf_counter()
    browser.get(page.as_uri())
    wait_for(browser, "return window.scaraPin !== undefined && window.scaraPin.ready === true;")
    wait_for(browser, NODES_READY_JS, list(viewer.node_paths))
    loaded = time.perf_counter() - start
    assert browser.execute_script("return viewer.animator.actions.length;") == len(viewer.node_paths)
    # The animation plays at real speed: its time advances as fast as the page's clock. Both are
    # read in animation-frame callbacks (after the viewer's update), so slow frames do not skew it.
    (t0, w0), (t1, w1) = browser.execute_async_script(
        "const done = arguments[0], a = viewer.animator.actions[0];"
        "requestAnimationFrame((w0) => { const first = [a.time, w0 / 1000];"
        "  setTimeout(() => requestAnimationFrame((w1) => done([first, [a.time, w1 / 1000]])), 600); });"
    )
    rate = ((t1 - t0) % 4.0) / (w1 - w0)
    assert 0.8 < rate < 1.2, f"the animation runs at {rate:.2f} × real time"
    browser.execute_async_script(
        "const [t, done] = arguments; viewer.animator.pause(); viewer.animator.seek(t);"
        "requestAnimationFrame(() => requestAnimationFrame(() => done(true)));",
        SEEK,
    )
    wait_for_pose(browser, viewer, demo.q[int(round(SEEK * 50))])  # the sample at t = SEEK
    check_page(browser, scara, viewer.node_paths, artifacts / "browser-html", demo.t.shape[0])
    requests = page_requests(browser)
    assert [u for u in requests if u.split(":", 1)[0] in ("http", "https", "ws", "wss")] == [], requests
    record_timing(artifacts, "html", loaded, start)


def test_live_viewer_draws_the_robot(browser, scara, live_viewer, artifacts):
    demo = demo_result(scara)
    live_viewer.draw_paths(demo.x_desired, demo.x)
    live_viewer.frame(demo.q)
    q = demo.q[int(round(SEEK * 50))]
    live_viewer.display(q)
    flush_logs(browser)
    start = time.perf_counter()
    browser.get(live_viewer.url)
    wait_for(browser, NODES_READY_JS, list(live_viewer.node_paths))
    wait_for_pose(browser, live_viewer, q)  # the whole scene has arrived by websocket
    loaded = time.perf_counter() - start
    check_page(browser, scara, live_viewer.node_paths, artifacts / "browser-live", demo.t.shape[0])
    # A command sent now reaches the open page through the server: the page is live.
    live_viewer.display(demo.q[0])
    wait_for_pose(browser, live_viewer, demo.q[0])
    assert_no_errors(browser)
    record_timing(artifacts, "live", loaded, start)


# --------------------------------------------------------------------------------------------


def wait_for_pose(driver, viewer, q) -> None:
    """Wait until the page shows the robot at ``q`` [rad | m] and the viewer's camera."""
    import pinocchio as pin

    model, gmodel = viewer.robot.model, viewer.visualizer.visual_model
    data, gdata = model.createData(), gmodel.createData()
    pin.forwardKinematics(model, data, q)
    pin.updateGeometryPlacements(model, data, gmodel, gdata)
    expected = {path: gdata.oMg[i].translation.tolist() for i, path in enumerate(viewer.node_paths)}
    target, position = viewer.camera
    offset = position - target
    three = [float(offset[0]), float(offset[2]), float(-offset[1])]  # three.js' y-up frame
    wait_for(driver, POSE_JS, expected, [float(c) for c in target], three)


def page_requests(driver) -> list[str]:
    """URLs the page requested since the last flush (Chrome DevTools network events)."""
    urls = []
    for entry in driver.get_log("performance"):
        message = json.loads(entry["message"])["message"]
        if message["method"] in ("Network.requestWillBeSent", "Network.webSocketCreated"):
            url = message["params"].get("request", {}).get("url") or message["params"].get("url", "")
            if not url.startswith("chrome:"):  # the browser's own pages (new tab), not ours
                urls.append(url)
    return urls


def check_page(driver, robot, nodes, stem: Path, samples: int) -> None:
    """The three checks of the module docstring; screenshots at ``<stem>*.png``."""
    scene = driver.execute_script(SCENE_JS, robot.name, list(nodes))
    assert "SwiftShader" in scene["webgl"], scene["webgl"]  # WebGL works, in software

    # 1. The scene graph.
    colours = urdf_colours(robot)
    for path in nodes:
        node = scene["nodes"][path]
        assert node is not None, f"{path} is not in the page's scene"
        assert node["type"] == "Mesh" and node["visible"], (path, node)
        assert node["color"] == colours[path.rsplit("/", 1)[1]], (path, hex(node["color"]))
    for kind, colour in (("desired", DESIRED_COLOR), ("executed", EXECUTED_COLOR)):
        assert scene["lines"][kind] == {"type": "Line", "points": samples, "color": colour}, scene["lines"]

    # 2. The pixels: robot shown (kept as the artefact), robot hidden, paths hidden.
    shown = screenshot(driver, stem.with_suffix(".png"))
    set_visible(driver, f"/meshcat/{robot.name}", False)
    bare = screenshot(driver, stem.with_name(stem.name + "-without-robot.png"))
    set_visible(driver, f"/meshcat/{robot.name}", True)
    set_visible(driver, "/meshcat/paths", False)
    no_paths = screenshot(driver, stem.with_name(stem.name + "-without-paths.png"))
    set_visible(driver, "/meshcat/paths", True)
    height, width = shown.shape[:2]
    ratio = scene["ratio"]
    seen_first = 0
    for path in nodes:
        node = scene["nodes"][path]
        x, y = round(node["x"] * ratio), round(node["y"] * ratio)
        assert 3 <= x < width - 3 and 3 <= y < height - 3 and -1 < node["ndc"][2] < 1, f"{path} is out of frame"
        patch, background = shown[y - 3 : y + 4, x - 3 : x + 4], bare[y - 3 : y + 4, x - 3 : x + 4]
        changed = np.mean(np.abs(patch - background).max(axis=2) > 24)
        assert changed >= 0.5, f"{path}: no robot drawn at its projection ({x}, {y}); {changed:.0%} of pixels changed"
        if node["first"] == path:  # the camera sees this mesh there: its colour must show
            seen_first += 1
            assert_colour_matches(path, np.median(patch.reshape(-1, 3), axis=0), colours[path.rsplit("/", 1)[1]])
    assert seen_first >= len(nodes) // 2, "most geometries are hidden behind others: bad framing"
    path_pixels = int(np.sum(np.abs(shown - no_paths).max(axis=2) > 24))
    assert path_pixels > 300, f"the tool paths cover only {path_pixels} pixels"

    # 3. No JavaScript error (warnings, e.g. SwiftShader's "GPU stall due to ReadPixels", are fine).
    assert_no_errors(driver)


def urdf_colours(robot) -> dict[str, int]:
    """The URDF material colour of each visual geometry, as three.js holds it (0xRRGGBB)."""
    import pinocchio as pin

    geoms = pin.buildGeomFromUrdf(robot.model, robot.source, pin.GeometryType.VISUAL)
    return {
        g.name: int(g.meshColor[0] * 255) << 16 | int(g.meshColor[1] * 255) << 8 | int(g.meshColor[2] * 255)
        for g in geoms.geometryObjects
    }


def assert_colour_matches(path: str, pixel: np.ndarray, colour: int) -> None:
    """Shading scales a colour (and highlights whiten it): compare chromaticities, rgb / sum."""
    expected = np.array([(colour >> 16) & 255, (colour >> 8) & 255, colour & 255], dtype=float)
    got, want = pixel / max(pixel.sum(), 1), expected / expected.sum()
    assert np.abs(got - want).max() < 0.12, f"{path}: pixel {pixel} has not the URDF colour {expected}"


def record_timing(artifacts: Path, page: str, loaded: float, start: float) -> None:
    path = artifacts / "browser-timings.json"
    timings = json.loads(path.read_text()) if path.is_file() else {}
    timings[page] = {"load_s": round(loaded, 3), "checks_s": round(time.perf_counter() - start - loaded, 3)}
    path.write_text(json.dumps(timings, indent=2) + "\n")


def test_fine_slow_motion_page_shows_the_plant_between_the_ticks(browser, scara, tmp_path):
    """The explicit TSM's cycle, 20 ms of it at 10 kHz played 200 times slower and magnified 1000 times.

    The page's animation runs on the playback clock (its 4 s at real time) and, seeked to a
    time between two ticks, shows the robot at the fine sample there, not at the ticks' mean.
    """
    import pinocchio as pin

    from scara_pin.study.scenarios import paper_scenarios, run_scenario, with_changes

    (scenario,) = [s for s in paper_scenarios() if s.name == "circle/main/TSM"]
    result = run_scenario(with_changes(scenario, duration=0.05), scara, output_rate=10_000)
    page = tmp_path / "fine.html"
    speed, magnify = 0.005, 1000.0
    viewer = vis.show_result(
        result, robot=scara, html=page, window=(0.02, 0.04), speed=speed, magnify=magnify, loop=True
    )
    assert viewer.motion["keyframes"] == viewer.motion["samples"] == 201
    flush_logs(browser)
    browser.get(page.as_uri())
    wait_for(browser, "return window.scaraPin !== undefined && window.scaraPin.ready === true;")
    wait_for(browser, NODES_READY_JS, list(viewer.node_paths))
    assert browser.execute_script("return window.scaraPin.motion;") == viewer.motion
    clip = browser.execute_script("return viewer.animator.actions[0].getClip().duration;")
    assert clip == pytest.approx(0.02 / speed)  # 20 ms of motion play for 4 s
    (t0, w0), (t1, w1) = browser.execute_async_script(
        "const done = arguments[0], a = viewer.animator.actions[0];"
        "requestAnimationFrame((w0) => { const first = [a.time, w0 / 1000];"
        "  setTimeout(() => requestAnimationFrame((w1) => done([first, [a.time, w1 / 1000]])), 600); });"
    )
    rate = ((t1 - t0) % clip) / (w1 - w0)
    assert 0.8 < rate < 1.2, f"the playback clock runs at {rate:.2f} × real time"
    fine = result.fine.window(0.02, 0.04)
    shown = fine.q_ref + magnify * (fine.q - fine.q_ref)
    j = 105  # t = 30.5 ms, halfway between the ticks at 30 and 31 ms
    browser.execute_async_script(
        "const [t, done] = arguments; viewer.animator.pause(); viewer.animator.seek(t);"
        "requestAnimationFrame(() => requestAnimationFrame(() => done(true)));",
        (fine.t[j] - fine.t[0]) / speed,
    )
    wait_for_pose(browser, viewer, shown[j])
    # what the ticks alone would show there: far from it (the pose check's tolerance is 1e-5 m)
    model, gmodel = scara.model, viewer.visualizer.visual_model
    data, gdata = model.createData(), gmodel.createData()
    placements = []
    for q in (shown[j], 0.5 * (shown[100] + shown[110])):
        pin.forwardKinematics(model, data, q)
        pin.updateGeometryPlacements(model, data, gmodel, gdata)
        placements.append(np.array([g.translation for g in gdata.oMg]))
    assert np.abs(placements[0] - placements[1]).max() > 1e-3
    assert_no_errors(browser)
