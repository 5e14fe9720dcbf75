"""The meshcat visualisation without a browser: scene, lines, animation, HTML export, CLI, server."""

from __future__ import annotations

import base64
import json
import math
import re
import subprocess
import sys
import time
from types import SimpleNamespace

import numpy as np
import pinocchio as pin
import pytest

import scara_pin as sp
from scara_pin.cli import main
from scara_pin.exceptions import InvalidInputError, NonFiniteError, ShapeError, ViewerError
from scara_pin.model.scara import load_scara_from_xml
from scara_pin.model.scara_urdf import scara_urdf_xml
from scara_pin.viz import camera, recording
from scara_pin.viz import viewer as vis
from scara_pin.viz.demo import demo_motion, demo_result
from scara_pin.viz.motion import DESIRED_COLOR, EXECUTED_COLOR, path_line, tool_path
from scara_pin.viz.server import start_server


def scene_messages(html: str) -> list[dict]:
    """The meshcat messages a page exported by scara-pin replays, decoded."""
    import umsgpack

    match = re.search(r"var commands = (\[.*?\]);", html, flags=re.S)
    assert match, "no embedded scene in the page"
    return [umsgpack.unpackb(base64.b64decode(c)) for c in json.loads(match.group(1))]


def visual_names(robot: sp.Robot) -> list[str]:
    """Names of the robot's visual geometries, read from its URDF independently of the viewer."""
    geoms = pin.buildGeomFromUrdf(
        robot.model, robot.source, pin.GeometryType.VISUAL, package_dirs=list(robot.package_dirs)
    )
    return [g.name for g in geoms.geometryObjects]


@pytest.fixture(scope="module")
def demo(scara):
    return demo_result(scara, duration=2.0, rate=50.0)


def test_importing_the_package_does_not_load_meshcat():
    modules = "scara_pin.viz.viewer, scara_pin.viz.server, scara_pin.viz.recording, scara_pin.viz.demo"
    code = f"import sys, scara_pin, {modules}; assert 'meshcat' not in sys.modules, 'meshcat loaded'"
    subprocess.run([sys.executable, "-c", code], check=True)


def test_html_export_holds_the_robot_and_needs_no_network(scara, demo, tmp_path):
    path = vis.export_html(tmp_path / "demo.html", scara, demo.t, demo.q, x_desired=demo.x_desired, x=demo.x)
    html = path.read_text(encoding="utf-8")
    assert recording.external_urls(html) == []
    assert not re.search(r"<(script|link|img|iframe)[^>]*\s(src|href)\s*=", html, flags=re.I)
    messages = scene_messages(html)
    objects = {m["path"] for m in messages if m["type"] == "set_object"}
    nodes = [f"/meshcat/scara/visuals/{name}" for name in visual_names(scara)]
    assert len(nodes) == 11
    assert set(nodes) <= objects
    assert {"/meshcat/paths/desired", "/meshcat/paths/executed"} <= objects
    (animation,) = [m for m in messages if m["type"] == "set_animation"]
    assert messages[-1] is animation  # replayed after the objects it moves
    assert sorted(a["path"] for a in animation["animations"]) == sorted(nodes)
    assert animation["options"]["repetitions"] == math.inf  # export loops by default
    keys = animation["animations"][0]["clip"]["tracks"][0]["keys"]
    assert keys[0]["time"] == 0.0 and keys[-1]["time"] == pytest.approx(2.0)
    manifest = json.loads(re.search(r"Object\.assign\((\{.*?\}), \{ready", html).group(1))
    assert manifest["nodes"] == nodes and manifest["duration"] == pytest.approx(2.0)


def test_external_urls_finds_network_references_and_ignores_namespaces():
    page = (
        '<script src="https://cdn.example.org/three.js"></script><img src=//img.example.org/a.png>'
        "<style>a { background: url(//fonts.example.org/f.woff) }</style>"
        '<script>document.createElementNS("http://www.w3.org/1999/xhtml", "a"); '
        "fetch('http://127.0.0.1:7000/x')</script>"
    )
    assert recording.external_urls(page) == [
        "//fonts.example.org/f.woff",
        "//img.example.org/a.png",
        "http://127.0.0.1:7000/x",
        "https://cdn.example.org/three.js",
    ]
    assert recording.external_urls("<p>plain</p>") == []


def test_path_line_has_one_vertex_per_point():
    points = np.column_stack([np.linspace(0, 1, 37), np.zeros(37), np.full(37, 0.07)])
    line = path_line(points, DESIRED_COLOR)
    assert type(line).__name__ == "Line"
    assert line.geometry.position.shape == (3, 37) and line.geometry.position.dtype == np.float32
    lowered = line.lower()
    (geometry,) = lowered["geometries"]
    position = geometry["data"]["attributes"]["position"]
    assert position["itemSize"] == 3 and len(position["array"].data) == 37 * 3 * 4
    np.testing.assert_allclose(
        np.frombuffer(position["array"].data, dtype=np.float32).reshape(37, 3), points, atol=1e-7
    )
    (material,) = lowered["materials"]
    assert material["type"] == "LineBasicMaterial" and material["color"] == DESIRED_COLOR


def test_paths_are_drawn_with_distinct_colours(scara, demo):
    viewer = vis.RobotViewer(scara)
    viewer.draw_paths(demo.x_desired, demo.x)
    lines = {
        m["path"]: m["object"]
        for m in scene_messages(viewer.static_html())
        if m["type"] == "set_object" and m["path"].startswith("/meshcat/paths/")
    }
    assert set(lines) == {"/meshcat/paths/desired", "/meshcat/paths/executed"}
    colours = set()
    for obj in lines.values():
        assert obj["object"]["type"] == "Line"
        n = len(obj["geometries"][0]["data"]["attributes"]["position"]["array"].data) // 12
        assert n == demo.t.shape[0]
        colours.add(obj["materials"][0]["color"])
    assert colours == {DESIRED_COLOR, EXECUTED_COLOR}


@pytest.mark.parametrize(
    ("kwargs", "error", "argument"),
    [
        ({"q": np.zeros((101, 3))}, ShapeError, "q"),
        ({"q": np.zeros(4)}, ShapeError, "q"),
        ({"q": np.where(np.arange(404).reshape(101, 4) == 57, np.nan, 0.0)}, NonFiniteError, "q"),
        ({"q": np.zeros((100, 4))}, ShapeError, "q"),  # one row fewer than t
        ({"t": np.linspace(0, 1, 101)[::-1].copy()}, InvalidInputError, "t"),
        ({"t": np.full(101, np.inf)}, NonFiniteError, "t"),
        ({"t": np.zeros((101, 1))}, ShapeError, "t"),
        ({"x_desired": np.zeros((101, 2))}, ShapeError, "x_desired"),
        ({"x_desired": np.zeros((99, 3))}, ShapeError, "x_desired"),
        ({"x": np.full((101, 3), np.nan)}, NonFiniteError, "x"),
        ({"speed": 0.0}, InvalidInputError, "speed"),
    ],
)
def test_play_rejects_bad_input_naming_the_argument(scara, kwargs, error, argument):
    viewer = vis.RobotViewer(scara)
    args = {"t": np.linspace(0, 1, 101), "q": np.zeros((101, 4))} | kwargs
    t, q = args.pop("t"), args.pop("q")
    with pytest.raises(error) as info:
        vis.play(viewer, t, q, **args)
    assert info.value.argument == argument
    assert str(info.value).startswith(f"{argument}: ")


def test_other_entry_points_name_their_bad_argument(scara):
    viewer = vis.RobotViewer(scara)
    with pytest.raises(ShapeError, match=r"^q: .*\(4,\)"):
        viewer.display(np.zeros(3))
    with pytest.raises(NonFiniteError, match=r"^q: "):
        viewer.display([0.0, np.nan, 0.0, 0.0])
    with pytest.raises(ShapeError, match=r"^q: "):
        tool_path(scara, np.zeros((5, 5)))
    with pytest.raises(ShapeError, match=r"^points: "):
        path_line(np.zeros((5, 2)), 0xFF0000)
    with pytest.raises(InvalidInputError, match=r"^result: "):
        vis.show_result(SimpleNamespace(t=np.zeros(3)), viewer)
    robot_from_text = load_scara_from_xml(scara_urdf_xml())
    with pytest.raises(InvalidInputError, match=r"^robot: .*URDF file"):
        vis.RobotViewer(robot_from_text)


def test_tool_path_is_the_tool_frame_position(scara):
    q = np.zeros((1, 4))
    np.testing.assert_allclose(tool_path(scara, q), [[0.8, 0.0, 0.07]], atol=1e-12)


def test_demo_motion_is_periodic_smooth_and_within_limits(scara):
    t, q = demo_motion(scara, duration=3.0, rate=100.0)
    assert t.shape == (301,) and q.shape == (301, 4) and t[-1] == 3.0
    np.testing.assert_allclose(q[0], q[-1], atol=1e-12)
    assert np.all(q >= scara.model.lowerPositionLimit) and np.all(q <= scara.model.upperPositionLimit)
    assert np.all(np.ptp(q, axis=0) > 0)
    demo = demo_result(scara, duration=3.0, rate=100.0)
    assert np.all(demo.q >= scara.model.lowerPositionLimit) and np.all(demo.q <= scara.model.upperPositionLimit)
    gap = np.linalg.norm(demo.x - demo.x_desired, axis=1)
    assert gap[0] > 0.05 and gap[-1] < 1e-3  # the "executed" path converges onto the desired one


def test_animation_keyframes_are_capped_and_end_at_the_last_sample(scara):
    viewer = vis.RobotViewer(scara)
    t = np.linspace(0.5, 1.5, 1001)  # 1 kHz, starting at 0.5 s
    _, q = demo_motion(scara, duration=1.0, rate=1000.0)
    assert viewer.animate(t, q, frame_rate=30.0) == 31
    (animation,) = [m for m in scene_messages(viewer.static_html()) if m["type"] == "set_animation"]
    assert animation["options"]["repetitions"] == 1
    for clip in animation["animations"]:
        assert clip["clip"]["fps"] == 1
        for track in clip["clip"]["tracks"]:
            times = [k["time"] for k in track["keys"]]
            assert times[0] == 0.0 and times[-1] == pytest.approx(1.0) and np.all(np.diff(times) > 0)
    assert viewer.animate([0.0], q[:1]) == 0  # a single sample: a still robot, no animation


def test_streamed_play_keeps_real_time_and_ends_at_the_last_sample(scara):
    viewer = vis.RobotViewer(scara)
    t, q = demo_motion(scara, duration=0.4, rate=500.0)
    start = time.perf_counter()
    frames = vis.play(viewer, t, q, animate=False, frame_rate=50.0)
    elapsed = time.perf_counter() - start
    assert 0.4 <= elapsed < 1.2
    assert 2 <= frames <= 0.4 * 50 + 2
    np.testing.assert_allclose(viewer.visualizer.data.oMi[4].translation, _placement(scara, q[-1]), atol=1e-12)


def _placement(robot, q):
    data = robot.model.createData()
    pin.forwardKinematics(robot.model, data, q)
    return data.oMi[4].translation


@pytest.mark.parametrize("motion", ["demo", "folded, small circle"])
def test_camera_keeps_the_whole_scene_in_view_and_fills_it(scara, demo, motion):
    viewer = vis.RobotViewer(scara)
    if motion == "demo":
        q, paths = demo.q, (demo.x_desired, demo.x)
    else:  # the arm folded over its base, a 20 mm circle: a compact scene
        q = np.tile([0.3, 2.4, -1.0, 0.0], (50, 1))
        centre = tool_path(scara, q[:1])[0]
        s = np.linspace(0, 2 * np.pi, 50)
        circle = centre + 0.02 * np.column_stack([np.cos(s), np.sin(s), np.zeros(50)])
        paths = (circle, circle + 0.001)
    viewer.draw_paths(*paths)
    target, position = viewer.frame(q)
    points = viewer._scene_points(q)
    forward = (target - position) / np.linalg.norm(target - position)
    right = np.cross(forward, [0, 0, 1]) / np.linalg.norm(np.cross(forward, [0, 0, 1]))
    up = np.cross(right, forward)
    rel = points - position
    u, v = rel @ right / (rel @ forward), rel @ up / (rel @ forward)  # image-plane coordinates
    half = np.tan(np.radians(camera.CAMERA_FOV / 2))
    assert np.all(rel @ forward > 0)
    assert max(np.abs(u).max(), np.abs(v).max()) <= 0.85 * half + 1e-9  # all in the field of view
    assert max(np.abs(u).max(), np.abs(v).max()) > 0.8 * half  # filling it, not a speck
    assert abs(u.min() + u.max()) < 0.05 * half and abs(v.min() + v.max()) < 0.05 * half  # centred
    assert position[2] > target[2]  # from above, looking down at the arm


def test_camera_moves_the_scene_because_meshcat_aims_at_the_origin(scara, demo):
    viewer = vis.RobotViewer(scara)
    target, position = viewer.frame(demo.q)
    assert viewer.camera[0] is not target and np.allclose(viewer.camera[0], target)
    messages = scene_messages(viewer.static_html())
    shifts = {
        m["path"]: m["matrix"]
        for m in messages
        if m["type"] == "set_transform" and m["path"] in ("/meshcat", "/Grid", "/Axes", "/Cameras/default")
    }
    for path in ("/meshcat", "/Grid", "/Axes"):  # column-major 4x4: the translation is [12:15]
        np.testing.assert_allclose(shifts[path][12:15], -target, atol=1e-12)
    np.testing.assert_allclose(shifts["/Cameras/default"], np.eye(4).ravel(), atol=0)
    (camera,) = [m for m in messages if m["type"] == "set_property" and m["path"].endswith("rotated/<object>")]
    offset = position - target
    assert camera["property"] == "position"
    np.testing.assert_allclose(camera["value"], [offset[0], offset[2], -offset[1]], atol=1e-12)
    with pytest.raises(InvalidInputError, match=r"^position: "):
        viewer.set_camera(target, target)


def test_show_result_takes_any_object_with_t_q_and_paths(scara, demo, tmp_path):
    result = SimpleNamespace(t=demo.t, q=demo.q, x_desired=demo.x_desired, x=demo.x)
    viewer = vis.show_result(result, robot=scara, html=tmp_path / "result.html")
    assert not viewer.live and (tmp_path / "result.html").is_file()
    assert set(viewer.path_nodes) == {"desired", "executed"}
    bare = SimpleNamespace(t=demo.t, q=demo.q)  # no task-space paths
    viewer = vis.show_result(bare, vis.RobotViewer(scara))
    assert viewer.path_nodes == {}


def test_any_urdf_robot_with_meshes(example_robots):
    ur5 = example_robots["ur5"]
    viewer = vis.RobotViewer(ur5)
    assert len(viewer.node_paths) == len(visual_names(ur5)) > 0
    t, q = demo_motion(ur5, duration=1.0, rate=20.0)
    vis.play(viewer, t, q, x_desired=tool_path(ur5, q))
    html = viewer.static_html()
    assert recording.external_urls(html) == []
    objects = {m["path"] for m in scene_messages(html) if m["type"] == "set_object"}
    assert set(viewer.node_paths) <= objects


def test_cli_view_html_writes_a_self_contained_page(tmp_path, capsys):
    out = tmp_path / "sub" / "view.html"
    assert main(["view", "--html", str(out)]) == 0
    assert str(out) in capsys.readouterr().out
    html = out.read_text(encoding="utf-8")
    assert recording.external_urls(html) == []
    assert any(m["type"] == "set_animation" for m in scene_messages(html))
    still = tmp_path / "still.html"
    assert main(["view", "--html", str(still), "--q", "30", "-45", "90", "0.05"]) == 0
    assert not any(m["type"] == "set_animation" for m in scene_messages(still.read_text(encoding="utf-8")))


def test_cli_view_converts_degrees_and_rejects_a_wrong_count(scara, capsys):
    from scara_pin.cli.view import _configuration_from_cli

    np.testing.assert_allclose(
        _configuration_from_cli(scara, [90, -180, 45, 0.05]), [np.pi / 2, -np.pi, np.pi / 4, 0.05]
    )
    assert main(["view", "--html", "unused.html", "--q", "1", "2"]) == 2
    assert "--q: expected 4 values" in capsys.readouterr().err


def test_cli_view_serves_prints_the_url_and_stops_its_server(monkeypatch, capsys):
    started = []
    original = vis.start_server  # live_viewer looks start_server up in scara_pin.viz.viewer

    def spy(**kwargs):
        started.append(original(**kwargs))
        return started[-1]

    monkeypatch.setattr(vis, "start_server", spy)
    try:
        assert main(["view", "--seconds", "0.3", "--duration", "1"]) == 0
        out = capsys.readouterr().out
        (server,) = started
        assert f"meshcat viewer: {server.web_url}" in out and re.search(r"http://127\.0\.0\.1:\d+/static/", out)
        assert not server.alive
    finally:
        for server in started:
            server.close()


def test_live_server_lifecycle(scara):
    server = start_server()
    try:
        assert server.alive and server.web_url.startswith("http://127.0.0.1:")
        with vis.RobotViewer(scara, server=server, timeout=1.0) as viewer:
            assert viewer.live and viewer.url == server.web_url
            t, q = demo_motion(scara, duration=0.2, rate=100.0)
            assert vis.play(viewer, t, q, x_desired=tool_path(scara, q)) >= 2  # streamed
            server.close()
            assert not server.alive
            with pytest.raises(ViewerError, match="no answer from the meshcat server within 1 s"):
                viewer.display(q[0])
            assert not viewer.live
        server.close()  # idempotent
    finally:
        server.close()


def test_live_viewer_owns_its_server(scara):
    viewer = vis.live_viewer(scara)
    server = viewer.server
    try:
        assert server.alive
    finally:
        viewer.close()
    assert not server.alive


def test_meshcats_own_static_html_exports_a_recorded_scene(scara):
    """meshcat.Visualizer.static_html() asks its window for the scene: ours has it, no server needed."""
    viewer = vis.RobotViewer(scara)
    html = viewer.meshcat.static_html()
    assert recording.external_urls(html) == []
    objects = {m["path"] for m in scene_messages(html) if m["type"] == "set_object"}
    assert set(viewer.node_paths) <= objects


# -- between the ticks: the fine record, slow motion, magnification ---------------------------


@pytest.fixture(scope="module")
def tsm_fine(scara):
    """50 ms of the paper's circle under the explicit TSM, recorded at 10 kHz (its period-2 cycle)."""
    from scara_pin.study.scenarios import paper_scenarios, run_scenario, with_changes

    (scenario,) = [s for s in paper_scenarios() if s.name == "circle/main/TSM"]
    return run_scenario(with_changes(scenario, duration=0.05), scara, output_rate=10_000)


def page_motion(html: str) -> dict:
    return json.loads(re.search(r"Object\.assign\((\{.*?\}), \{ready", html).group(1))["motion"]


def key_times(html: str) -> np.ndarray:
    (animation,) = [m for m in scene_messages(html) if m["type"] == "set_animation"]
    return np.array([k["time"] for k in animation["animations"][0]["clip"]["tracks"][0]["keys"]])


def test_show_result_plays_the_record_between_the_ticks_when_there_is_one(scara, tsm_fine, tmp_path):
    html = vis.show_result(tsm_fine, robot=scara, html=tmp_path / "fine.html").static_html()
    motion = page_motion(html)
    assert motion["record"] == "fine" and motion["output_rate"] == 10_000.0
    assert motion["samples"] == tsm_fine.fine.t.shape[0] == 501 and motion["window"] == [0.0, 0.05]
    lines = {m["path"]: m["object"] for m in scene_messages(html) if m["type"] == "set_object"}
    executed = lines["/meshcat/paths/executed"]["geometries"][0]["data"]["attributes"]["position"]["array"].data
    np.testing.assert_allclose(np.frombuffer(executed, np.float32).reshape(-1, 3), tsm_fine.fine.x, atol=1e-7)
    ticks = page_motion(vis.show_result(tsm_fine, robot=scara, html=tmp_path / "t.html", fine=False).static_html())
    assert ticks["record"] == "ticks" and ticks["samples"] == 51 and ticks["output_rate"] is None
    bare = SimpleNamespace(t=tsm_fine.t, q=tsm_fine.q)
    assert vis.motion_of(bare).info["record"] == "ticks"  # None: the ticks when there is no fine record
    with pytest.raises(InvalidInputError, match=r"^fine: .*output_rate") as info:
        vis.show_result(bare, vis.RobotViewer(scara), fine=True)
    assert info.value.argument == "fine"


def test_slow_motion_carries_every_fine_sample_at_the_playback_clock(scara, tsm_fine, tmp_path):
    viewer = vis.show_result(tsm_fine, robot=scara, html=tmp_path / "slow.html", window=(0.02, 0.04), speed=0.005)
    html = (tmp_path / "slow.html").read_text(encoding="utf-8")
    fine = tsm_fine.fine.window(0.02, 0.04)
    motion = page_motion(html)
    assert motion == viewer.motion
    assert motion["samples"] == motion["keyframes"] == fine.t.shape[0] == 201
    assert motion["speed"] == 0.005 and motion["window"] == pytest.approx([0.02, 0.04])
    np.testing.assert_allclose(key_times(html), (fine.t - fine.t[0]) / 0.005, rtol=1e-12, atol=1e-9)
    assert key_times(html)[-1] == pytest.approx(4.0)  # 20 ms of motion in 4 s
    assert json.loads(re.search(r"Object\.assign\((\{.*?\}), \{ready", html).group(1))["duration"] == pytest.approx(4.0)
    # every sample a keyframe on request, at any speed
    viewer = vis.show_result(tsm_fine, vis.RobotViewer(scara), fine=True, frame_rate=None)
    assert viewer.motion["keyframes"] == viewer.motion["samples"] == 501


def test_thinned_fine_frames_are_warned_about_and_recorded(scara, tsm_fine, caplog):
    with caplog.at_level("WARNING", logger="scara_pin.viz.viewer"):
        viewer = vis.show_result(tsm_fine, vis.RobotViewer(scara), fine=True, window=(0.02, 0.04), speed=0.01)
    assert viewer.motion["samples"] == 201 and viewer.motion["keyframes"] < 201
    (warning,) = [r for r in caplog.records if r.levelname == "WARNING"]
    assert f"kept {viewer.motion['keyframes']} of the 201 samples" in warning.getMessage()
    assert "speed ≤ 0.006" in warning.getMessage()
    caplog.clear()
    with caplog.at_level("WARNING", logger="scara_pin.viz.viewer"):  # fine=None did not ask for every sample
        viewer = vis.show_result(tsm_fine, vis.RobotViewer(scara))
    assert viewer.motion["keyframes"] < viewer.motion["samples"] and caplog.records == []


def test_magnify_scales_the_error_about_the_reference(scara, tsm_fine):
    fine = tsm_fine.fine
    plain, big = vis.motion_of(tsm_fine), vis.motion_of(tsm_fine, magnify=1000)
    np.testing.assert_array_equal(plain.q, fine.q)
    np.testing.assert_allclose(big.q - fine.q_ref, 1000 * (fine.q - fine.q_ref), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(big.x - fine.x_ref, 1000 * (fine.x - fine.x_ref), rtol=1e-9, atol=1e-12)
    np.testing.assert_array_equal(big.x_desired, fine.x_ref)
    assert big.info["magnify"] == 1000.0
    # with the robot, the executed path is the tool's at the magnified configuration ...
    drawn = vis.motion_of(tsm_fine, magnify=1000, robot=scara)
    np.testing.assert_array_equal(drawn.x, tool_path(scara, big.q))
    # ... which is the magnified error to first order: the gap shrinks as m² while the error grows as m
    gaps = []
    for m in (10.0, 100.0):
        linear, tool = vis.motion_of(tsm_fine, magnify=m), vis.motion_of(tsm_fine, magnify=m, robot=scara)
        gaps.append(np.linalg.norm(tool.x - linear.x, axis=1).max() / (m * fine.task_error.max()))
    assert gaps[0] < 1e-2 and 5 < gaps[1] / gaps[0] < 20


@pytest.mark.parametrize(
    ("kwargs", "argument"),
    [
        ({"window": (0.06, 0.07)}, "window"),  # after the run
        ({"window": (0.04, 0.02)}, "window"),
        ({"window": (0.0,)}, "window"),
        ({"magnify": 0.5}, "magnify"),
        ({"magnify": np.inf}, "magnify"),
        ({"fine": "yes"}, "fine"),
        ({"speed": 1e-5}, "speed"),  # 50 ms would play for 5000 s
        ({"frame_rate": 0.0}, "frame_rate"),
    ],
)
def test_fine_playback_rejects_bad_input_naming_the_argument(scara, tsm_fine, kwargs, argument):
    with pytest.raises(InvalidInputError) as info:
        vis.show_result(tsm_fine, vis.RobotViewer(scara), **kwargs)
    assert info.value.argument == argument and str(info.value).startswith(f"{argument}: ")


def test_magnify_needs_the_reference(scara, tsm_fine):
    bare = SimpleNamespace(t=tsm_fine.t, q=tsm_fine.q, x_desired=tsm_fine.x_ref, x=tsm_fine.x)
    with pytest.raises(InvalidInputError, match=r"^magnify: .*q_ref"):
        vis.motion_of(bare, magnify=10)
