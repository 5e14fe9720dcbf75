"""The robot in meshcat: its desired and executed tool paths, animations, self-contained HTML.

A :class:`RobotViewer` holds a robot in a meshcat scene: Pinocchio's
``pinocchio.visualize.MeshcatVisualizer`` with the visual ``GeometryModel`` built from the
robot's URDF (``robot.source``, ``robot.package_dirs``), the desired and the executed tool paths
as lines, and the camera framed on the motion. It is either *live*, connected to a meshcat
server whose web page shows the scene (:func:`start_server`, :func:`live_viewer`), or
*recorded*: every viewer keeps the scene it was sent, so that :meth:`RobotViewer.save_html`
writes it to one HTML file that opens with no server and no network (the meshcat viewer's
JavaScript, three.js included, is inlined; the scene and the animation are embedded as
base64 messages that the page replays on load).

A motion is played at real speed: streamed sample by sample to a live viewer
(:func:`play`), or sent as a meshcat animation that the browser plays at real speed (on a live
viewer or into an HTML file). :func:`show_result` plays a simulation result (any object with
``t``, ``q``, ``x_desired`` and ``x``); :func:`demo_result` makes one from a smooth joint motion.

meshcat is imported inside the functions that need it (``import scara_pin`` does not load it).
The library logs through :mod:`logging` and never prints; ``scara-pin view`` prints the URL.
"""

from __future__ import annotations

import html as _html
import json
import logging
import math
import os
import re
import subprocess
import sys
import threading
import time
import warnings
import weakref
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from .._validation import as_array, as_vector, positive_scalar
from ..exceptions import InvalidInputError, ShapeError, ViewerError
from ..model.robot import Robot

log = logging.getLogger(__name__)

#: Colour of the desired tool path (green), as 0xRRGGBB.
DESIRED_COLOR = 0x00B050
#: Colour of the executed tool path (magenta), as 0xRRGGBB.
EXECUTED_COLOR = 0xE0007A
#: The scene node under which everything is drawn (meshcat's default).
SCENE_ROOT = "meshcat"
#: Scene path of the tool paths: ``/meshcat/paths/desired`` and ``/meshcat/paths/executed``.
PATHS_NODE = "paths"
#: Vertical field of view of the viewer's camera [deg] (meshcat's default, 75°, distorts a close arm).
CAMERA_FOV = 40.0
#: Direction from the target to the camera (front right, above), in the world frame.
CAMERA_DIRECTION = (0.6, -1.0, 0.6)

# XML namespace names: identifiers that pages pass to createElementNS, never fetched.
_NAMESPACE_PREFIXES = ("http://www.w3.org/",)
_INSTALL_HINT = "the meshcat viewer needs the meshcat package: pip install 'meshcat>=0.3.2'"


def _import_meshcat():
    """meshcat, and Pinocchio's MeshcatVisualizer (which imports it), or an install hint."""
    try:
        with warnings.catch_warnings():
            # meshcat 0.3.2's server module imports zmq.eventloop.ioloop, which pyzmq ≥ 17
            # deprecates at import; nothing a caller can act on, so it is silenced here only.
            warnings.filterwarnings(
                "ignore", message=r"zmq\.eventloop\.ioloop is deprecated", category=DeprecationWarning
            )
            import meshcat
            import meshcat.animation
            import meshcat.geometry
            import meshcat.path
            import pinocchio.visualize  # noqa: F401  (imports meshcat in turn)
    except ImportError as exc:
        raise ImportError(f"{_INSTALL_HINT} ({exc})") from exc
    return meshcat


# --------------------------------------------------------------------------------------------
# The meshcat server, in a child process


class MeshcatServer:
    """A meshcat server (``python -m meshcat.servers.zmqserver``) running in a child process.

    The server serves the viewer's web page at :attr:`web_url` and takes scene commands on
    :attr:`zmq_url`; it picks free ports itself (ZeroMQ from 6000, HTTP from 7000). Its output
    goes to this module's logger at DEBUG level. Stop it with :meth:`close` (or use it as a
    context manager); it is also stopped when garbage-collected and at interpreter exit.

    Attributes:
        zmq_url: where scene commands go, e.g. ``"tcp://127.0.0.1:6000"``.
        web_url: the page that shows the scene, e.g. ``"http://127.0.0.1:7000/static/"``.
        process: the child process.
    """

    def __init__(self, process: subprocess.Popen, zmq_url: str, web_url: str, reader: threading.Thread) -> None:
        self.process = process
        self.zmq_url = zmq_url
        self.web_url = web_url
        self._finalizer = weakref.finalize(self, _stop_process, process, reader)

    @property
    def pid(self) -> int:
        """The server's process id."""
        return self.process.pid

    @property
    def alive(self) -> bool:
        """Whether the server process is still running."""
        return self.process.poll() is None

    def close(self) -> None:
        """Stop the server (SIGTERM, then SIGKILL after 5 s); idempotent."""
        self._finalizer()

    def __enter__(self) -> MeshcatServer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __repr__(self) -> str:
        state = "running" if self.alive else f"exited {self.process.returncode}"
        return f"MeshcatServer(pid={self.pid}, web_url={self.web_url!r}, zmq_url={self.zmq_url!r}, {state})"


def _stop_process(process: subprocess.Popen, reader: threading.Thread) -> None:
    if process.poll() is None:
        process.terminate()
        try:
            process.wait(timeout=5.0)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()
    reader.join(timeout=5.0)
    if process.stdout is not None:
        process.stdout.close()
    log.debug("meshcat server (pid %d) stopped, exit status %s", process.pid, process.returncode)


def start_server(*, timeout: float = 30.0) -> MeshcatServer:
    """Start a meshcat server in a child process and wait until it listens.

    Args:
        timeout: how long to wait for the server to report its URLs [s].

    Returns:
        The running server; its page is at ``server.web_url``.

    Raises:
        ViewerError: the server exited or did not report its URLs within ``timeout``.
        ImportError: meshcat is not installed (with an install hint).
    """
    timeout = positive_scalar("timeout", timeout)
    _import_meshcat()
    process = subprocess.Popen(
        [sys.executable, "-u", "-m", "meshcat.servers.zmqserver"],
        stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        # Its own session: a Ctrl-C in the terminal reaches only us, and we stop it in order.
        start_new_session=True,
    )
    urls: dict[str, str] = {}
    lines: list[str] = []
    ready = threading.Event()

    def read() -> None:  # drains the pipe for the server's whole life, so that it never blocks
        for line in process.stdout:
            line = line.rstrip("\n")
            key, sep, value = line.partition("=")
            if sep and key in ("zmq_url", "web_url") and not ready.is_set():
                urls[key] = value
                if len(urls) == 2:
                    ready.set()
            else:
                if not ready.is_set():
                    lines.append(line)
                log.debug("meshcat server: %s", line)
        ready.set()  # EOF: the server exited

    reader = threading.Thread(target=read, name=f"meshcat-server-{process.pid}", daemon=True)
    reader.start()
    if not ready.wait(timeout) or len(urls) < 2:
        _stop_process(process, reader)
        output = "\n".join(lines[-20:])
        reason = (
            f"the server exited with status {process.returncode}"
            if len(urls) < 2 and process.returncode not in (None, -15)
            else f"the server did not report its URLs within {timeout:g} s"
        )
        raise ViewerError(None, f"{reason}; its output: {output or '(none)'}")
    server = MeshcatServer(process, urls["zmq_url"], urls["web_url"], reader)
    log.info("meshcat server (pid %d) serving %s, commands on %s", process.pid, server.web_url, server.zmq_url)
    return server


# --------------------------------------------------------------------------------------------
# Where meshcat commands go: a recorded scene (always) and a live server (if any)


class _SceneWindow:
    """Stands in for ``meshcat.visualizer.ViewerWindow``: records the scene, forwards to a server.

    The record keeps, per scene path, the last object, the last value of each of its
    properties and the last transform, and the last animation; :meth:`messages` replays it.
    """

    def __init__(self, zmq_url: str | None, timeout: float) -> None:
        self.zmq_url = zmq_url
        self.web_url: str | None = None
        self._timeout_ms = int(timeout * 1000)
        self._nodes: dict[tuple[str, ...], dict[str, Any]] = {}
        self._animation: bytes | None = None
        self._socket = None
        if zmq_url is not None:
            self._connect()
            self.web_url = self._request([b"url"]).decode()
            # The server mishandles the first scene command on a socket that asked for the URL
            # before a browser connected; meshcat's own client reconnects here too.
            self._connect()

    def _connect(self) -> None:
        import zmq

        if self._socket is not None:
            self._socket.close(linger=0)
        sock = zmq.Context.instance().socket(zmq.REQ)
        sock.setsockopt(zmq.LINGER, 0)
        sock.setsockopt(zmq.RCVTIMEO, self._timeout_ms)
        sock.setsockopt(zmq.SNDTIMEO, self._timeout_ms)
        sock.connect(self.zmq_url)
        self._socket = sock

    def _request(self, frames: list[bytes]) -> bytes:
        import zmq

        if self._socket is None:
            raise ViewerError(self.zmq_url, "the viewer is closed")
        try:
            self._socket.send_multipart(frames)
            return self._socket.recv()
        except zmq.Again:
            self.close()
            raise ViewerError(
                self.zmq_url, f"no answer from the meshcat server within {self._timeout_ms / 1000:g} s"
            ) from None

    @property
    def live(self) -> bool:
        return self._socket is not None

    def send(self, command: Any) -> None:
        import umsgpack

        data = command.lower()
        kind, path = data["type"], data["path"]
        packed = umsgpack.packb(data)
        self._record(kind, tuple(p for p in path.split("/") if p), packed, data.get("property"))
        if self._socket is not None:
            reply = self._request([kind.encode(), path.encode(), packed])
            if reply != b"ok":
                raise ViewerError(self.zmq_url, f"the server refused {kind} {path}: {reply.decode(errors='replace')}")

    def _record(self, kind: str, path: tuple[str, ...], packed: bytes, prop: str | None = None) -> None:
        if kind == "set_animation":
            self._animation = packed
            return
        if kind == "delete":
            for key in [k for k in self._nodes if k[: len(path)] == path]:
                del self._nodes[key]
            if not path:
                self._animation = None
            return
        node = self._nodes.setdefault(path, {"object": None, "properties": {}, "transform": None})
        if kind == "set_object":
            node["object"] = packed
            node["properties"] = {}
        elif kind == "set_property":  # the last value of each property wins: keep only that one
            node["properties"][prop] = packed
        elif kind == "set_transform":
            node["transform"] = packed

    def messages(self) -> list[bytes]:
        """The recorded scene as meshcat messages, in replay order (animation last)."""
        out: list[bytes] = []
        for node in self._nodes.values():
            if node["object"] is not None:
                out.append(node["object"])
            out.extend(node["properties"].values())
            if node["transform"] is not None:
                out.append(node["transform"])
        if self._animation is not None:
            out.append(self._animation)
        return out

    def get_scene(self) -> str:  # meshcat.Visualizer.static_html() calls this
        return _static_html(self.messages(), title="MeshCat", info={})

    def get_image(self):  # pragma: no cover - meshcat API we do not support
        raise ViewerError(self.zmq_url, "image capture is not supported; take a browser screenshot")

    def open(self) -> None:  # pragma: no cover - needs a desktop
        import webbrowser

        if self.web_url:
            webbrowser.open(self.web_url, new=2)

    def close(self) -> None:
        if self._socket is not None:
            self._socket.close(linger=0)
            self._socket = None


def _viewer_script() -> str:
    meshcat = _import_meshcat()
    path = Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js"
    if not path.is_file():
        raise ViewerError(None, f"meshcat's bundled viewer {path} is missing; reinstall meshcat")
    # Inline <script> content must not close the element early; "<\/" is "</" in JavaScript.
    return re.sub(r"</(script)", r"<\\/\1", path.read_text(encoding="utf-8"), flags=re.I)


def _static_html(messages: Sequence[bytes], *, title: str, info: dict[str, Any]) -> str:
    import base64

    commands = json.dumps([base64.b64encode(m).decode("ascii") for m in messages])
    info_json = json.dumps(info).replace("</", "<\\/")
    return f"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>{_html.escape(title)}</title>
<style>
  body {{ margin: 0; }}
  #meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
</style>
</head>
<body>
<div id="meshcat-pane"></div>
<script>
{_viewer_script()}
</script>
<script>
// The scene, replayed in order: meshcat messages (msgpack), base64-encoded. No server needed.
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
(function () {{
  var commands = {commands};
  for (var i = 0; i < commands.length; i++) {{
    var text = atob(commands[i]);
    var bytes = new Uint8Array(text.length);
    for (var j = 0; j < text.length; j++) bytes[j] = text.charCodeAt(j);
    viewer.handle_command_bytearray(bytes);
  }}
  window.scaraPin = Object.assign({info_json}, {{ready: true, commands: commands.length}});
}})();
</script>
</body>
</html>
"""


def external_urls(html: str) -> list[str]:
    """The network references of a page: ``http(s)://`` URLs and protocol-relative sources.

    XML namespace names (``http://www.w3.org/...``, which pages pass to ``createElementNS``
    and browsers never fetch) are not references and are left out.

    Args:
        html: the page's text.

    Returns:
        The distinct references, sorted; empty for a self-contained page.
    """
    found = set(re.findall(r"https?://[^\s\"'<>`)\\]+", html))
    found |= set(re.findall(r"""(?:src|href)\s*=\s*["']?(//[^\s"'>]+)""", html, flags=re.I))
    found |= set(re.findall(r"""url\(\s*["']?(//[^\s"')]+)""", html, flags=re.I))
    return sorted(u for u in found if not u.startswith(_NAMESPACE_PREFIXES))


# --------------------------------------------------------------------------------------------
# Geometry: tool paths, lines, camera


def tool_path(robot: Robot, q: Any) -> np.ndarray:
    """The tool frame's position along a joint trajectory.

    Args:
        robot: the robot; its ``tool_frame_id`` is used.
        q: joint trajectory, shape (N, nq) [rad | m].

    Returns:
        Positions of the tool frame origin in the world frame, shape (N, 3) [m].
    """
    q = as_array("q", q, (None, robot.nq))
    model = robot.model
    data = model.createData()
    out = np.empty((q.shape[0], 3))
    for k, qk in enumerate(q):
        pin.forwardKinematics(model, data, qk)
        out[k] = pin.updateFramePlacement(model, data, robot.tool_frame_id).translation
    return out


def path_line(points: Any, color: int, *, linewidth: float = 2.0, name: str = "points"):
    """A polyline through ``points`` as a meshcat object (``meshcat.geometry.Line``).

    Args:
        points: the vertices in order, shape (N, 3) [m].
        color: 0xRRGGBB.
        linewidth: width in pixels (browsers draw WebGL lines 1 px wide whatever this says).
        name: the argument name used in error messages.

    Returns:
        A ``meshcat.geometry.Line`` whose geometry holds the N points as float32, (3, N).
    """
    meshcat = _import_meshcat()
    points = as_array(name, points, (None, 3))
    if points.shape[0] < 1:
        raise ShapeError(name, points, "at least one point, shape (N, 3)", f"shape {points.shape}")
    geometry = meshcat.geometry.PointsGeometry(position=np.ascontiguousarray(points.T, dtype=np.float32))
    material = meshcat.geometry.LineBasicMaterial(color=int(color), linewidth=float(linewidth))
    return meshcat.geometry.Line(geometry, material)


def camera_pose(
    points: Any, *, direction: Sequence[float] = CAMERA_DIRECTION, fill: float = 0.85
) -> tuple[np.ndarray, np.ndarray]:
    """A camera target and position that frame ``points``: all in view, centred, filling it.

    The camera looks along −``direction`` (z up). With the target t and the distance D, a
    point p is seen at the image-plane coordinates (u, v) = (p − c)·(right, up) / (p − c)·forward,
    c = t + D·direction. D is the smallest distance (by bisection) with every |u|, |v| within
    ``fill`` × tan(:data:`CAMERA_FOV` / 2); t starts at the centre
    of the points' bounding box and is moved, a few times, to centre the range of (u, v).

    Args:
        points: points to keep in view, shape (N, 3) [m].
        direction: from the target towards the camera, world frame (normalised here; not
            vertical).
        fill: the largest |u|, |v| as a fraction of tan(:data:`CAMERA_FOV` / 2) (0 < fill < 1).

    Returns:
        ``(target, position)``, each (3,) [m], in the world frame.
    """
    points = as_array("points", points, (None, 3))
    if points.shape[0] == 0:
        raise ShapeError("points", points, "at least one point, shape (N, 3)", "no points")
    d = as_vector("direction", direction, 3)
    if not np.linalg.norm(d[:2]) > 1e-9 * np.linalg.norm(d):
        raise InvalidInputError("direction", d, "a non-zero, non-vertical vector")
    if not 0 < fill < 1:
        raise InvalidInputError("fill", fill, "a fraction 0 < fill < 1")
    d = d / np.linalg.norm(d)
    forward = -d
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    limit = fill * math.tan(math.radians(CAMERA_FOV) / 2)
    lo, hi = points.min(axis=0), points.max(axis=0)
    target = 0.5 * (lo + hi)
    radius = max(0.5 * float(np.linalg.norm(hi - lo)), 0.05)

    def image(target: np.ndarray, distance: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        rel = points - (target + distance * d)
        depth = rel @ forward
        return rel @ right / np.maximum(depth, 1e-12), rel @ up / np.maximum(depth, 1e-12), depth

    def fit(target: np.ndarray) -> float:
        def fits(distance: float) -> bool:
            u, v, depth = image(target, distance)
            return bool(np.all(depth > 0) and np.all(np.abs(u) <= limit) and np.all(np.abs(v) <= limit))

        near, far = 0.0, 2.0 * radius / math.sin(math.atan(limit)) + radius
        while not fits(far):  # the target moved off centre: back off until it fits
            near, far = far, 2.0 * far
        for _ in range(40):
            mid = 0.5 * (near + far)
            near, far = (near, mid) if fits(mid) else (mid, far)
        return far

    distance = fit(target)
    for _ in range(4):
        u, v, _depth = image(target, distance)
        shift = 0.5 * (u.min() + u.max()) * right + 0.5 * (v.min() + v.max()) * up
        target = target + distance * shift
        distance = fit(target)
    return target, target + distance * d


# --------------------------------------------------------------------------------------------
# The viewer


class RobotViewer:
    """A robot in a meshcat scene, live or recorded.

    The visual geometry comes from the robot's URDF (``pin.buildGeomFromUrdf`` on
    ``robot.source`` with ``robot.package_dirs``), with the URDF's material colours, drawn by
    Pinocchio's ``MeshcatVisualizer`` under ``/meshcat/<name>/visuals/<geometry>``.

    Args:
        robot: the robot; it must come from a URDF file (``robot.source`` is its path).
        server: a :class:`MeshcatServer` or a server's ZeroMQ URL to show the scene live; None
            for a recorded scene only (for :meth:`save_html`).
        name: the scene node of the robot (default ``robot.name``).
        timeout: how long to wait for each answer of the server [s].

    Attributes:
        robot: the robot.
        name: its scene node, under ``/meshcat``.
        visualizer: Pinocchio's ``MeshcatVisualizer`` (own data; ``robot.data`` is not used).
        meshcat: the ``meshcat.Visualizer`` handle of the scene.

    Raises:
        InvalidInputError: the robot has no URDF file.
        ViewerError: the server does not answer.
    """

    def __init__(
        self,
        robot: Robot,
        *,
        server: MeshcatServer | str | None = None,
        name: str | None = None,
        timeout: float = 10.0,
    ) -> None:
        meshcat = _import_meshcat()
        from pinocchio.visualize import MeshcatVisualizer

        if not isinstance(robot, Robot):
            raise InvalidInputError("robot", robot, "a scara_pin.Robot")
        if not Path(robot.source).is_file():
            raise InvalidInputError(
                "robot", robot, "a Robot loaded from a URDF file (its visual geometry is read from robot.source)"
            )
        self.robot = robot
        self.name = name or robot.name
        if not re.fullmatch(r"[A-Za-z0-9_.-]+", self.name):
            raise InvalidInputError("name", self.name, "a scene node name (letters, digits, _ . -)")
        timeout = positive_scalar("timeout", timeout)
        self._server = server if isinstance(server, MeshcatServer) else None
        self._owns_server = False
        zmq_url = server.zmq_url if isinstance(server, MeshcatServer) else server
        visual_model = pin.buildGeomFromUrdf(
            robot.model, robot.source, pin.GeometryType.VISUAL, package_dirs=list(robot.package_dirs)
        )
        self._window = _SceneWindow(zmq_url, timeout)
        self.meshcat = meshcat.Visualizer(window=self._window)
        self.visualizer = MeshcatVisualizer(robot.model, None, visual_model)
        self.visualizer.initViewer(viewer=self.meshcat)
        self.visualizer.loadViewerModel(rootNodeName=self.name)
        self.meshcat["/Cameras/default/rotated"].set_object(
            meshcat.geometry.PerspectiveCamera(fov=CAMERA_FOV, aspect=1.0, near=0.01, far=100.0)
        )
        self._paths: dict[str, np.ndarray] = {}
        self._duration = 0.0
        self._camera: tuple[np.ndarray, np.ndarray] | None = None
        self.display(pin.neutral(robot.model))
        self.frame()
        log.debug("viewer of %s: %d visual nodes, %s", self.name, len(self.node_paths), self.url or "recorded only")

    # -- state ---------------------------------------------------------------------------------

    @property
    def live(self) -> bool:
        """Whether the scene is sent to a meshcat server."""
        return self._window.live

    @property
    def url(self) -> str | None:
        """The web page of the live scene, or None for a recorded one."""
        return self._window.web_url

    @property
    def server(self) -> MeshcatServer | None:
        """The server this viewer was given or started, if any."""
        return self._server

    @property
    def node_paths(self) -> tuple[str, ...]:
        """Scene paths of the robot's visual geometries, ``/meshcat/<name>/visuals/<geometry>``."""
        return tuple(f"/meshcat/{self.name}/visuals/{g.name}" for g in self.visualizer.visual_model.geometryObjects)

    @property
    def path_nodes(self) -> dict[str, str]:
        """Scene paths of the tool paths drawn so far, by kind (``"desired"``, ``"executed"``)."""
        return {kind: f"/meshcat/{PATHS_NODE}/{kind}" for kind in self._paths}

    # -- drawing -------------------------------------------------------------------------------

    def display(self, q: Any) -> None:
        """Show the robot at configuration ``q``, shape (nq,) [rad | m]."""
        q = as_vector("q", q, self.robot.nq)
        self.visualizer.display(q)

    def draw_path(self, kind: str, points: Any, *, color: int | None = None) -> None:
        """Draw (or replace) a tool path as a line at ``/meshcat/paths/<kind>``.

        Args:
            kind: ``"desired"`` or ``"executed"`` (or any other node name).
            points: the path, shape (N, 3) [m].
            color: 0xRRGGBB; default :data:`DESIRED_COLOR` for "desired", else
                :data:`EXECUTED_COLOR`.
        """
        if not re.fullmatch(r"[A-Za-z0-9_.-]+", str(kind)):
            raise InvalidInputError("kind", kind, "a scene node name (letters, digits, _ . -)")
        if color is None:
            color = DESIRED_COLOR if kind == "desired" else EXECUTED_COLOR
        argument = {"desired": "x_desired", "executed": "x"}.get(kind, "points")
        line = path_line(points, color, name=argument)
        self.meshcat[f"{PATHS_NODE}/{kind}"].set_object(line)
        self._paths[kind] = np.asarray(line.geometry.position, dtype=float).T

    def draw_paths(self, x_desired: Any = None, x: Any = None) -> None:
        """Draw the desired (green) and the executed (magenta) tool paths, each (N, 3) [m] or None."""
        if x_desired is not None:
            self.draw_path("desired", x_desired)
        if x is not None:
            self.draw_path("executed", x)

    def set_camera(self, target: Any, position: Any) -> None:
        """Aim meshcat's camera at ``target`` from ``position``, each (3,) [m], world frame.

        meshcat 0.3.2's viewer always aims its camera, and orbits it, at the origin of its
        world, and has no command to move that point. So the scene moves instead: ``/meshcat``
        (everything drawn here), ``/Grid`` and ``/Axes`` are translated by −``target`` and the
        camera is put at ``position`` − ``target``. Coordinates under ``/meshcat`` are unchanged.
        """
        target = as_vector("target", target, 3)
        position = as_vector("position", position, 3)
        if not np.linalg.norm(position - target) > 0:
            raise InvalidInputError("position", position, "a camera position away from the target")
        shift = np.eye(4)
        shift[:3, 3] = -target
        for node in (f"/{SCENE_ROOT}", "/Grid", "/Axes"):
            self.meshcat[node].set_transform(shift)
        self.meshcat["/Cameras/default"].set_transform(np.eye(4))
        offset = position - target
        # The camera's frame is three.js' y-up world: (x, y, z) here is (x, z, -y) there.
        self.meshcat["/Cameras/default/rotated/<object>"].set_property(
            "position", [float(offset[0]), float(offset[2]), float(-offset[1])]
        )
        self._camera = (target.copy(), position.copy())

    @property
    def camera(self) -> tuple[np.ndarray, np.ndarray] | None:
        """The camera's ``(target, position)`` [m] last set, or None."""
        return self._camera

    def frame(self, q: Any = None) -> tuple[np.ndarray, np.ndarray]:
        """Frame the camera on the robot over configurations ``q`` and on the drawn paths.

        Args:
            q: configurations to keep in view, (N, nq) or (nq,) [rad | m]; default the neutral one.

        Returns:
            The camera's ``(target, position)`` (see :func:`camera_pose`).
        """
        if q is None:
            q = pin.neutral(self.robot.model)[None, :]
        q = np.asarray(q, dtype=float)
        q = as_array("q", q[None, :] if q.ndim == 1 else q, (None, self.robot.nq))
        target, position = camera_pose(self._scene_points(q))
        self.set_camera(target, position)
        return target, position

    def _scene_points(self, q: np.ndarray) -> np.ndarray:
        """Corners of the visual geometries' bounding boxes over (≤ 40 of) ``q``, and the paths [m]."""
        model, gmodel = self.robot.model, self.visualizer.visual_model
        data, gdata = model.createData(), gmodel.createData()
        half = []
        for g in gmodel.geometryObjects:
            try:
                g.geometry.computeLocalAABB()
                box = g.geometry.aabb_local
                half.append((np.asarray(box.min_, dtype=float), np.asarray(box.max_, dtype=float)))
            except (AttributeError, RuntimeError):  # no bounding box: its origin only
                half.append((np.zeros(3), np.zeros(3)))
        points = []
        step = max(1, q.shape[0] // 40)
        for qk in q[::step]:
            pin.forwardKinematics(model, data, qk)
            pin.updateGeometryPlacements(model, data, gmodel, gdata)
            for (lo, hi), g, placement in zip(half, gmodel.geometryObjects, gdata.oMg):
                scale = np.asarray(g.meshScale, dtype=float)
                for c in _box_corners(lo * scale, hi * scale):
                    points.append(placement.act(c))
        points.extend(p for path in self._paths.values() for p in path)
        return np.asarray(points, dtype=float).reshape(-1, 3)

    def animate(self, t: Any, q: Any, *, loop: bool = False, frame_rate: float = 60.0) -> int:
        """Send the motion as a meshcat animation; the browser plays it at real speed.

        The keyframes are the samples of ``q`` at most ``frame_rate`` per second (the first
        and the last always); the browser interpolates between them (linear positions,
        spherical-linear orientations). A recorded scene keeps the animation for
        :meth:`save_html`; the page plays it on load.

        Args:
            t: sample times, (N,) [s], strictly increasing (shifted to start at 0).
            q: joint trajectory, (N, nq) [rad | m].
            loop: repeat forever instead of once.
            frame_rate: the highest keyframe rate [1/s].

        Returns:
            The number of keyframes sent (0 for a single sample: the robot is just displayed).
        """
        meshcat = _import_meshcat()
        t, q = _motion(t, q, self.robot.nq)
        frame_rate = positive_scalar("frame_rate", frame_rate)
        self.display(q[0])
        if t.shape[0] == 1:
            return 0
        keys = _keyframes(t, frame_rate)
        model, gmodel = self.robot.model, self.visualizer.visual_model
        data, gdata = model.createData(), gmodel.createData()
        ngeom = len(gmodel.geometryObjects)
        positions = [[] for _ in range(ngeom)]
        quaternions = [[] for _ in range(ngeom)]
        for k in keys:
            pin.forwardKinematics(model, data, q[k])
            pin.updateGeometryPlacements(model, data, gmodel, gdata)
            for i, placement in enumerate(gdata.oMg):
                positions[i].append(placement.translation.tolist())
                quaternions[i].append(pin.Quaternion(placement.rotation).coeffs().tolist())  # x, y, z, w
        times = (t[keys] - t[0]).tolist()
        animation = meshcat.animation.Animation()
        for i, g in enumerate(gmodel.geometryObjects):
            path = meshcat.path.Path(("meshcat", self.name, "visuals", g.name))
            # fps = 1: keyframe "frames" are times in seconds (three.js divides them by fps).
            animation.clips[path] = meshcat.animation.AnimationClip(
                tracks={
                    "position": meshcat.animation.AnimationTrack("position", "vector3", list(times), positions[i]),
                    "quaternion": meshcat.animation.AnimationTrack(
                        "quaternion", "quaternion", list(times), quaternions[i]
                    ),
                },
                fps=1,
            )
        self.meshcat.set_animation(animation, play=True, repetitions=math.inf if loop else 1)
        self._duration = float(times[-1])
        return len(keys)

    # -- export --------------------------------------------------------------------------------

    def static_html(self, *, title: str | None = None) -> str:
        """The scene as one self-contained HTML page (no server, no network).

        The page inlines meshcat's bundled viewer (three.js included) and replays the recorded
        scene, then sets ``window.scaraPin = {robot, nodes, paths, duration, ready: true, ...}``.
        """
        info = {
            "robot": self.name,
            "nodes": list(self.node_paths),
            "paths": self.path_nodes,
            "duration": self._duration,
        }
        text = _static_html(self._window.messages(), title=title or f"{self.name} · scara-pin", info=info)
        bad = external_urls(text)
        if bad:
            log.warning("the exported page references the network, it will not open offline: %s", bad[:5])
        return text

    def save_html(self, path: str | os.PathLike[str], *, title: str | None = None) -> Path:
        """Write :meth:`static_html` to ``path`` (parent directories are created); returns it."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(self.static_html(title=title), encoding="utf-8")
        log.info("wrote %s (%.1f MB)", path, path.stat().st_size / 1e6)
        return path

    def close(self) -> None:
        """Disconnect from the server, and stop it if this viewer started it; idempotent."""
        self._window.close()
        if self._owns_server and self._server is not None:
            self._server.close()

    def __enter__(self) -> RobotViewer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __repr__(self) -> str:
        where = self.url if self.live else "recorded"
        return f"RobotViewer({self.name!r}, {len(self.node_paths)} visual nodes, {where})"


def _box_corners(lo: np.ndarray, hi: np.ndarray) -> list[np.ndarray]:
    return [np.array([x, y, z]) for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]


def live_viewer(robot: Robot, *, timeout: float = 30.0) -> RobotViewer:
    """Start a meshcat server and show ``robot`` in it.

    The viewer owns the server: :meth:`RobotViewer.close` stops it. Its page is at
    ``viewer.url`` (logged at INFO level).
    """
    server = start_server(timeout=timeout)
    try:
        viewer = RobotViewer(robot, server=server)
    except BaseException:
        server.close()
        raise
    viewer._owns_server = True
    log.info("meshcat viewer of %s at %s", viewer.name, viewer.url)
    return viewer


# --------------------------------------------------------------------------------------------
# Motions


def _motion(t: Any, q: Any, nq: int) -> tuple[np.ndarray, np.ndarray]:
    """Validated (t, q): t (N,) strictly increasing, q (N, nq), N ≥ 1, all finite."""
    t = as_array("t", t, (None,))
    if t.shape[0] < 1:
        raise ShapeError("t", t, "at least one sample, shape (N,)", "no samples")
    if np.any(np.diff(t) <= 0):
        k = int(np.argmax(np.diff(t) <= 0))
        raise InvalidInputError(
            "t", t, "strictly increasing times [s]", f"t[{k + 1}] = {t[k + 1]!r} ≤ t[{k}] = {t[k]!r}"
        )
    q = as_array("q", q, (None, nq))
    if q.shape[0] != t.shape[0]:
        raise ShapeError("q", q, f"one row per sample of t, shape ({t.shape[0]}, {nq})", f"shape {q.shape}")
    return t, q


def _path(name: str, x: Any, n: int) -> np.ndarray | None:
    if x is None:
        return None
    x = as_array(name, x, (None, 3))
    if x.shape[0] != n:
        raise ShapeError(name, x, f"one row per sample of t, shape ({n}, 3)", f"shape {x.shape}")
    return x


def _keyframes(t: np.ndarray, rate: float) -> np.ndarray:
    """Indices of the first sample at or after each tick of a ``rate`` grid, and the last one."""
    grid = t[0] + np.arange(0.0, t[-1] - t[0], 1.0 / rate)
    idx = np.searchsorted(t, grid - 1e-12, side="left")
    return np.unique(np.append(idx, t.shape[0] - 1))


def play(
    viewer: RobotViewer,
    t: Any,
    q: Any,
    *,
    x_desired: Any = None,
    x: Any = None,
    speed: float = 1.0,
    animate: bool | None = None,
    loop: bool = False,
    frame: bool = True,
    frame_rate: float = 60.0,
) -> int:
    """Play a motion in ``viewer`` at real speed, with its tool paths drawn.

    Streamed (``animate=False``): the robot is shown, at most ``frame_rate`` times a second,
    at the sample whose time has come by the wall clock; returns after ``t[-1] - t[0]`` /
    ``speed`` seconds. As an animation (``animate=True``): sent at once, played by the browser
    (see :meth:`RobotViewer.animate`); returns immediately.

    Args:
        viewer: where to play it.
        t: sample times, (N,) [s], strictly increasing.
        q: joint trajectory, (N, nq) [rad | m].
        x_desired: desired tool path, (N, 3) [m], or None.
        x: executed tool path, (N, 3) [m], or None.
        speed: playback speed, 1 = real time (streamed only; in the browser meshcat's
            "timeScale" control does it).
        animate: send an animation instead of streaming; default: stream to a live viewer,
            animate a recorded one.
        loop: repeat the animation forever (animations only).
        frame: frame the camera on the motion and the paths first.
        frame_rate: the highest rate of frames or keyframes [1/s].

    Returns:
        The number of frames streamed, or of keyframes sent.

    Raises:
        ShapeError, NonFiniteError, InvalidInputError: a malformed argument (named).
    """
    t, q = _motion(t, q, viewer.robot.nq)
    x_desired = _path("x_desired", x_desired, t.shape[0])
    x = _path("x", x, t.shape[0])
    speed = positive_scalar("speed", speed)
    frame_rate = positive_scalar("frame_rate", frame_rate)
    viewer.draw_paths(x_desired, x)
    if frame:
        viewer.frame(q)
    if animate is None:
        animate = not viewer.live
    if animate:
        return viewer.animate(t, q, loop=loop, frame_rate=frame_rate)
    rel = t - t[0]
    n = t.shape[0]
    shown, last = 0, -1
    start = time.perf_counter()
    while True:
        now = (time.perf_counter() - start) * speed
        i = min(int(np.searchsorted(rel, now, side="right")) - 1, n - 1)
        if i != last:
            viewer.display(q[i])
            shown, last = shown + 1, i
        if i == n - 1:
            return shown
        next_sample = start + rel[i + 1] / speed
        next_frame = time.perf_counter() + 1.0 / frame_rate
        time.sleep(max(0.0, max(next_sample, next_frame) - time.perf_counter()))


def show_result(
    result: Any,
    viewer: RobotViewer | None = None,
    *,
    robot: Robot | None = None,
    html: str | os.PathLike[str] | None = None,
    animate: bool = True,
    loop: bool = False,
    speed: float = 1.0,
) -> RobotViewer:
    """Show a simulation result: the robot's motion with the desired and executed tool paths.

    ``result`` is any object with these attributes (``scara_pin.sim.results.SimulationResult``
    has them):

    - ``t``: sample times, (N,) [s], strictly increasing;
    - ``q``: the executed joint trajectory, (N, nq) [rad | m];
    - ``x_desired`` (optional, may be None): the desired tool path, (N, 3) [m];
    - ``x`` (optional, may be None): the executed tool path, (N, 3) [m].

    Args:
        result: the result.
        viewer: where to show it; default a new one: recorded if ``html`` is given, else
            live on a new server (the returned viewer owns it: close the viewer to stop it).
        robot: the robot of the result, for a new viewer (default :func:`scara_pin.load_scara`).
        html: also write the scene, animation included, to this self-contained HTML file.
        animate: send the motion as an animation (the browser plays it; returns at once);
            False streams it at real speed (blocks; live viewers only).
        loop: repeat the animation forever.
        speed: playback speed when streaming (1 = real time).

    Returns:
        The viewer.
    """
    for attr in ("t", "q"):
        if not hasattr(result, attr):
            raise InvalidInputError(
                "result", result, "an object with attributes t (N,) [s], q (N, nq), x_desired and x (N, 3) [m]"
            )
    if viewer is None:
        if robot is None:
            from ..model.scara import load_scara

            robot = load_scara()
        viewer = RobotViewer(robot) if html is not None else live_viewer(robot)
    x_desired = getattr(result, "x_desired", None)
    x = getattr(result, "x", None)
    play(
        viewer,
        result.t,
        result.q,
        x_desired=x_desired,
        x=x,
        animate=animate or html is not None,
        loop=loop,
        speed=speed,
    )
    if html is not None:
        viewer.save_html(html)
    return viewer


def export_html(
    path: str | os.PathLike[str],
    robot: Robot,
    t: Any,
    q: Any,
    *,
    x_desired: Any = None,
    x: Any = None,
    loop: bool = True,
    title: str | None = None,
) -> Path:
    """Write a self-contained HTML file that plays a motion at real speed (no server needed).

    Args:
        path: the file to write.
        robot: the robot (from a URDF file).
        t: sample times, (N,) [s], strictly increasing; N = 1 shows a still robot.
        q: joint trajectory, (N, nq) [rad | m].
        x_desired: desired tool path, (N, 3) [m], or None.
        x: executed tool path, (N, 3) [m], or None.
        loop: repeat the animation forever.
        title: the page title.

    Returns:
        The path written.
    """
    viewer = RobotViewer(robot)
    play(viewer, t, q, x_desired=x_desired, x=x, animate=True, loop=loop)
    return viewer.save_html(path, title=title)


@dataclass(frozen=True, kw_only=True, eq=False)
class DemoResult:
    """A stand-in for a simulation result (the attributes :func:`show_result` reads).

    Attributes:
        t: times, (N,) [s].
        q: "executed" joint trajectory, (N, nq): ``q_desired`` plus an error decaying from 25 %
            of each joint's amplitude with a 0.4 s time constant [rad | m].
        q_desired: the smooth periodic motion of :func:`demo_motion`, (N, nq) [rad | m].
        x_desired: tool path of ``q_desired``, (N, 3) [m].
        x: tool path of ``q``, (N, 3) [m].
    """

    t: np.ndarray
    q: np.ndarray
    q_desired: np.ndarray
    x_desired: np.ndarray
    x: np.ndarray


def demo_motion(robot: Robot, *, duration: float = 4.0, rate: float = 50.0) -> tuple[np.ndarray, np.ndarray]:
    """A smooth periodic joint motion within the joint limits, for demos and tests.

    Every joint with one coordinate (revolute, prismatic) follows
    q_j(t) = c_j + a_j sin(2π k_j t / T + φ_j), with c_j the middle of its limits, a_j = 35 %
    of their half-range (at most 1 rad or 1 m; 0.5 if unbounded), k_j = 1, 2, 1, 2, ... and
    φ_j = j π / 3; other joints (free-flyer, spherical) stay at the neutral configuration. The
    motion has period T = ``duration``, so that a looped animation has no jump.

    Args:
        robot: the robot.
        duration: the period T [s].
        rate: samples per second [1/s]; N = round(T · rate) + 1 samples, t from 0 to T.

    Returns:
        ``(t, q)``: t (N,) [s] and q (N, nq) [rad | m].
    """
    duration = positive_scalar("duration", duration)
    rate = positive_scalar("rate", rate)
    model = robot.model
    n = max(2, int(round(duration * rate)) + 1)
    t = np.linspace(0.0, duration, n)
    q = np.tile(pin.neutral(model), (n, 1))
    j = 0
    for jid in range(1, model.njoints):
        if model.nqs[jid] != 1 or model.nvs[jid] != 1:
            continue
        iq = model.idx_qs[jid]
        lo, hi = model.lowerPositionLimit[iq], model.upperPositionLimit[iq]
        if np.isfinite(lo) and np.isfinite(hi) and hi - lo < 1e6:
            centre, amplitude = 0.5 * (lo + hi), min(0.35 * 0.5 * (hi - lo), 1.0)
        else:
            centre, amplitude = q[0, iq], 0.5
        k = 1 + j % 2
        q[:, iq] = centre + amplitude * np.sin(2 * np.pi * k * t / duration + j * np.pi / 3)
        j += 1
    return t, q


def demo_result(robot: Robot | None = None, *, duration: float = 4.0, rate: float = 50.0) -> DemoResult:
    """A result-like motion for the viewer before simulations exist (see :class:`DemoResult`).

    Args:
        robot: the robot (default :func:`scara_pin.load_scara`).
        duration: period of the desired motion [s].
        rate: samples per second [1/s].
    """
    if robot is None:
        from ..model.scara import load_scara

        robot = load_scara()
    t, q_desired = demo_motion(robot, duration=duration, rate=rate)
    amplitude = 0.5 * (q_desired.max(axis=0) - q_desired.min(axis=0))
    q = q_desired + 0.25 * amplitude * np.exp(-t / 0.4)[:, None]
    return DemoResult(t=t, q=q, q_desired=q_desired, x_desired=tool_path(robot, q_desired), x=tool_path(robot, q))


__all__ = [
    "CAMERA_DIRECTION",
    "CAMERA_FOV",
    "DESIRED_COLOR",
    "DemoResult",
    "EXECUTED_COLOR",
    "MeshcatServer",
    "PATHS_NODE",
    "RobotViewer",
    "SCENE_ROOT",
    "camera_pose",
    "demo_motion",
    "demo_result",
    "export_html",
    "external_urls",
    "live_viewer",
    "path_line",
    "play",
    "show_result",
    "start_server",
    "tool_path",
]
