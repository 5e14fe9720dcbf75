"""The robot in meshcat: its desired and executed tool paths, animations, self-contained HTML.

A :class:`RobotViewer` puts meshcat's and Pinocchio's machinery together: a ``meshcat.Visualizer``
(meshcat's scene commands and objects), Pinocchio's ``MeshcatVisualizer`` drawing the visual
geometry of the robot's URDF with its colours, the tool paths as meshcat lines and the motion as
a meshcat animation (:mod:`~scara_pin.viz.motion`). It is *live*, sent to a meshcat server whose
page shows it (:func:`live_viewer`, :mod:`~scara_pin.viz.server`), or *recorded* only; every
viewer records its scene, so that :meth:`RobotViewer.save_html` writes one HTML file that opens
with no server and no network (:mod:`~scara_pin.viz.recording`). Ours, because meshcat lacks
them: the camera framing (:mod:`~scara_pin.viz.camera`), recording without a server, real-time
streaming (:func:`play`). :func:`show_result` plays any result with ``t``, ``q``, ``x_desired``
and ``x``; :func:`export_html` writes a motion to a file.

meshcat is imported when first needed (extra ``viz``; ``import scara_pin`` does not load it).
The library logs through :mod:`logging` and never prints; ``scara-pin view`` prints the URL.
"""

from __future__ import annotations

import logging
import math
import os
import re
from pathlib import Path

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .._validation import as_array, as_vector, positive_scalar
from ..exceptions import InvalidInputError
from ..model.robot import Robot
from ..model.scara import load_scara
from . import camera
from ._meshcat import SCENE_ROOT, import_meshcat, import_module
from .motion import DESIRED_COLOR, EXECUTED_COLOR, animation, path_line, stream, validate_motion, validate_path
from .recording import SceneWindow, external_urls
from .server import MeshcatServer, start_server

log = logging.getLogger(__name__)

#: Scene path of the tool paths: ``/meshcat/paths/desired`` and ``/meshcat/paths/executed``.
PATHS_NODE = "paths"

_NODE_NAME = re.compile(r"[A-Za-z0-9_.-]+")


class RobotViewer:
    """A robot in a meshcat scene, live or recorded.

    The visual geometry comes from the robot's URDF (``pin.buildGeomFromUrdf`` on
    ``robot.source`` with ``robot.package_dirs``), with the URDF's material colours, drawn by
    Pinocchio's ``MeshcatVisualizer`` under ``/meshcat/<name>/visuals/<geometry>``.

    Args:
        robot: the robot; it must come from a URDF file (``robot.source`` is its path).
        server: a :class:`~scara_pin.viz.server.MeshcatServer` or a server's ZeroMQ URL to show
            the scene live; None for a recorded scene only (for :meth:`save_html`).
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
        MissingDependencyError: meshcat is not installed (extra ``viz``).
    """

    def __init__(
        self, robot: Robot, *, server: MeshcatServer | str | None = None, name: str | None = None, timeout: float = 10.0
    ) -> None:
        meshcat = import_meshcat()
        MeshcatVisualizer = import_module("pinocchio.visualize").MeshcatVisualizer

        if not isinstance(robot, Robot):
            raise InvalidInputError("robot", robot, "a scara_pin.Robot")
        if not Path(robot.source).is_file():
            raise InvalidInputError(
                "robot", robot, "a Robot loaded from a URDF file (its visual geometry is read from robot.source)"
            )
        self.robot = robot
        self.name = name or robot.name
        if not _NODE_NAME.fullmatch(self.name):
            raise InvalidInputError("name", self.name, "a scene node name (letters, digits, _ . -)")
        timeout = positive_scalar("timeout", timeout)
        self._server = server if isinstance(server, MeshcatServer) else None
        self._owns_server = False
        zmq_url = server.zmq_url if isinstance(server, MeshcatServer) else server
        visual_model = pin.buildGeomFromUrdf(
            robot.model, robot.source, pin.GeometryType.VISUAL, package_dirs=list(robot.package_dirs)
        )
        self._window = SceneWindow(zmq_url, timeout)
        self.meshcat = meshcat.Visualizer(window=self._window)
        self.visualizer = MeshcatVisualizer(robot.model, None, visual_model)
        self.visualizer.initViewer(viewer=self.meshcat)
        self.visualizer.loadViewerModel(rootNodeName=self.name)
        self.meshcat["/Cameras/default/rotated"].set_object(
            meshcat.geometry.PerspectiveCamera(fov=camera.CAMERA_FOV, aspect=1.0, near=0.01, far=100.0)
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
        geoms = self.visualizer.visual_model.geometryObjects
        return tuple(f"/{SCENE_ROOT}/{self.name}/visuals/{g.name}" for g in geoms)

    @property
    def path_nodes(self) -> dict[str, str]:
        """Scene paths of the tool paths drawn so far, by kind (``"desired"``, ``"executed"``)."""
        return {kind: f"/{SCENE_ROOT}/{PATHS_NODE}/{kind}" for kind in self._paths}

    @property
    def camera(self) -> tuple[np.ndarray, np.ndarray] | None:
        """The camera's ``(target, position)`` [m] last set, or None."""
        return self._camera

    # -- drawing -------------------------------------------------------------------------------

    def display(self, q: ArrayLike) -> None:
        """Show the robot at configuration ``q``, shape (nq,) [rad | m]."""
        self.visualizer.display(as_vector("q", q, self.robot.nq))

    def draw_path(self, kind: str, points: ArrayLike, *, color: int | None = None) -> None:
        """Draw (or replace) a tool path as a line at ``/meshcat/paths/<kind>``.

        Args:
            kind: ``"desired"`` or ``"executed"`` (or any other node name).
            points: the path, shape (N, 3) [m].
            color: 0xRRGGBB; default :data:`~scara_pin.viz.motion.DESIRED_COLOR` for "desired",
                else :data:`~scara_pin.viz.motion.EXECUTED_COLOR`.
        """
        if not _NODE_NAME.fullmatch(str(kind)):
            raise InvalidInputError("kind", kind, "a scene node name (letters, digits, _ . -)")
        if color is None:
            color = DESIRED_COLOR if kind == "desired" else EXECUTED_COLOR
        argument = {"desired": "x_desired", "executed": "x"}.get(kind, "points")
        line = path_line(points, color, name=argument)
        self.meshcat[f"{PATHS_NODE}/{kind}"].set_object(line)
        self._paths[kind] = np.asarray(line.geometry.position, dtype=float).T

    def draw_paths(self, x_desired: ArrayLike | None = None, x: ArrayLike | None = None) -> None:
        """Draw the desired (green) and the executed (magenta) tool paths, each (N, 3) [m] or None."""
        if x_desired is not None:
            self.draw_path("desired", x_desired)
        if x is not None:
            self.draw_path("executed", x)

    def set_camera(self, target: ArrayLike, position: ArrayLike) -> None:
        """Aim the camera at ``target`` from ``position``, each (3,) [m] (see :func:`~scara_pin.viz.camera.aim`)."""
        self._camera = camera.aim(self.meshcat, target, position)

    def frame(self, q: ArrayLike | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Frame the camera on the robot over configurations ``q`` and on the drawn paths.

        Args:
            q: configurations to keep in view, (N, nq) or (nq,) [rad | m]; default the neutral one.

        Returns:
            The camera's ``(target, position)`` (see :func:`~scara_pin.viz.camera.camera_pose`).
        """
        q = pin.neutral(self.robot.model) if q is None else np.asarray(q, dtype=float)
        q = as_array("q", q[None, :] if q.ndim == 1 else q, (None, self.robot.nq))
        target, position = camera.camera_pose(self._scene_points(q))
        self.set_camera(target, position)
        return target, position

    def _scene_points(self, q: np.ndarray) -> np.ndarray:
        """What :meth:`frame` keeps in view over ``q``, (N, nq): see :func:`~scara_pin.viz.camera.scene_points`."""
        return camera.scene_points(self.robot.model, self.visualizer.visual_model, q, list(self._paths.values()))

    def animate(self, t: ArrayLike, q: ArrayLike, *, loop: bool = False, frame_rate: float = 60.0) -> int:
        """Send the motion as a meshcat animation; the browser plays it at real speed.

        A recorded scene keeps the animation for :meth:`save_html`; the page plays it on load.

        Args:
            t: sample times, (N,) [s], strictly increasing (shifted to start at 0).
            q: joint trajectory, (N, nq) [rad | m].
            loop: repeat forever instead of once.
            frame_rate: the highest keyframe rate [1/s] (see :func:`~scara_pin.viz.motion.animation`).

        Returns:
            The number of keyframes sent (0 for a single sample: the robot is just displayed).
        """
        t, q = validate_motion(t, q, self.robot.nq)
        frame_rate = positive_scalar("frame_rate", frame_rate)
        self.display(q[0])
        if t.shape[0] == 1:
            return 0
        anim, self._duration, count = animation(
            self.robot.model, self.visualizer.visual_model, self.name, t, q, frame_rate=frame_rate
        )
        self.meshcat.set_animation(anim, play=True, repetitions=math.inf if loop else 1)
        return count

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
        text = self._window.get_scene(title=title or f"{self.name} · scara-pin", info=info)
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


def play(
    viewer: RobotViewer,
    t: ArrayLike,
    q: ArrayLike,
    *,
    x_desired: ArrayLike | None = None,
    x: ArrayLike | None = None,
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
    t, q = validate_motion(t, q, viewer.robot.nq)
    x_desired = validate_path("x_desired", x_desired, t.shape[0])
    x = validate_path("x", x, t.shape[0])
    speed = positive_scalar("speed", speed)
    frame_rate = positive_scalar("frame_rate", frame_rate)
    viewer.draw_paths(x_desired, x)
    if frame:
        viewer.frame(q)
    if animate is None:
        animate = not viewer.live
    if animate:
        return viewer.animate(t, q, loop=loop, frame_rate=frame_rate)
    return stream(viewer.display, t, q, speed=speed, frame_rate=frame_rate)


def show_result(
    result: object,
    viewer: RobotViewer | None = None,
    *,
    robot: Robot | None = None,
    html: str | os.PathLike[str] | None = None,
    animate: bool = True,
    loop: bool = False,
    speed: float = 1.0,
) -> RobotViewer:
    """Show a simulation result: the robot's motion with the desired and executed tool paths.

    ``result`` is any object with ``t`` (N,) [s] and ``q`` (N, nq) [rad | m], and optionally
    ``x_desired`` and ``x`` (N, 3) [m] or None (``scara_pin.sim.results.SimulationResult`` has them).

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
        robot = load_scara() if robot is None else robot
        viewer = RobotViewer(robot) if html is not None else live_viewer(robot)
    x_desired, x = getattr(result, "x_desired", None), getattr(result, "x", None)
    animate = animate or html is not None
    play(viewer, result.t, result.q, x_desired=x_desired, x=x, animate=animate, loop=loop, speed=speed)
    if html is not None:
        viewer.save_html(html)
    return viewer


def export_html(
    path: str | os.PathLike[str],
    robot: Robot,
    t: ArrayLike,
    q: ArrayLike,
    *,
    x_desired: ArrayLike | None = None,
    x: ArrayLike | None = None,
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


__all__ = ["PATHS_NODE", "RobotViewer", "export_html", "live_viewer", "play", "show_result"]
