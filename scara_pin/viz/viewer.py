"""The robot in meshcat: its desired and executed tool paths, animations, self-contained HTML.

A :class:`RobotViewer` puts meshcat's and Pinocchio's machinery together: a
``meshcat.Visualizer`` (meshcat's scene commands and objects), Pinocchio's ``MeshcatVisualizer``
drawing the visual geometry of the robot's URDF with its colours (its meshes checked by
:mod:`~scara_pin.viz.meshes`), the tool paths as meshcat lines and the motion as a meshcat
animation (:mod:`~scara_pin.viz.motion`). It is *live*, sent to a meshcat server whose page
shows it (:func:`live_viewer`, :mod:`~scara_pin.viz.server`), or *recorded* only; every viewer
records its scene, so that :meth:`RobotViewer.save_html` writes one HTML file that opens with no
server and no network (:mod:`~scara_pin.viz.recording`), of at most 100 MB
(:mod:`~scara_pin.viz.limits`, checked before each animation and path is built). Ours, because meshcat lacks them: the
camera framing (:mod:`~scara_pin.viz.camera`), recording without a server, real-time streaming
(:func:`play`). :func:`show_result` plays any result with ``t``, ``q``, ``x_desired`` and ``x``;
:func:`export_html` writes a motion to a file.

**Between the ticks.** A simulation recorded with ``output_rate`` carries the plant between the
controller's ticks (``result.fine``, ten points a 1 ms tick at 10 kHz). :func:`show_result`
plays that record when there is one (``fine=None``): the viewer shows the plant, and the tick
record is what a 1 kHz logger would see (the explicit TSM's 500 Hz limit cycle hides between
its samples). A person sees such a cycle slowed down and magnified, over a short window:
``show_result(result, window=(2.0, 2.02), speed=0.005, magnify=1000)`` plays 20 ms in 4 s,
every one of its 201 samples a keyframe, the error about the reference 1000 times larger. The
page records what it plays (``window.scaraPin.motion``: record, samples, keyframes, window,
speed, magnify); :func:`motion_of` is the selection on its own.

What a viewer may read, build and expose is bounded: meshes only from the URDF's directory and
the robot's package directories (:mod:`~scara_pin.viz.meshes`; ``allow_meshes_outside=True``
opts out), motions of at most 600 s and pages of at most 100 MB, checked before the scene is
built (:mod:`~scara_pin.viz.limits`); a live server listens on 127.0.0.1 unless given another
``host``.

meshcat is imported when first needed (extra ``viz``; ``import scara_pin`` does not load it).
The library logs through :mod:`logging` and never prints; ``scara-pin view`` prints the URL.
"""

from __future__ import annotations

import logging
import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .._validation import as_array, as_vector, positive_scalar, real_scalar
from ..exceptions import InvalidInputError
from ..model.robot import Robot, as_robot
from ..model.scara import load_scara
from . import camera, limits
from ._meshcat import SCENE_ROOT, import_meshcat, import_module
from .meshes import visual_model
from .motion import (
    DESIRED_COLOR,
    EXECUTED_COLOR,
    animation,
    path_line,
    stream,
    tool_path,
    validate_motion,
    validate_path,
)
from .recording import SceneWindow, external_urls, viewer_script_size, write_page
from .server import DEFAULT_HOST, MeshcatServer, start_server

log = logging.getLogger(__name__)

#: The frame rate of a streamed playback without one (``frame_rate=None``) [1/s].
STREAM_RATE = 60.0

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
        allow_meshes_outside: read meshes outside the URDF's directory and the robot's package
            directories too (see :mod:`~scara_pin.viz.meshes`); by default they are refused.

    Attributes:
        robot: the robot.
        name: its scene node, under ``/meshcat``.
        visualizer: Pinocchio's ``MeshcatVisualizer`` (own data; ``robot.data`` is not used).
        meshcat: the ``meshcat.Visualizer`` handle of the scene.
        motion: plain data on what the last animation plays (samples, keyframes, speed,
            frame_rate, and what :func:`~scara_pin.viz.viewer.show_result` adds: record,
            output_rate, window, magnify), or None; the page carries it as
            ``window.scaraPin.motion``.

    Raises:
        InvalidInputError: the robot has no URDF file.
        UnsafeMeshError: a mesh resolves outside the robot's directories; MeshError: one does not load.
        ViewerError: the server does not answer.
        MissingDependencyError: meshcat is not installed (extra ``viz``).
    """

    def __init__(
        self,
        robot: Robot,
        *,
        server: MeshcatServer | str | None = None,
        name: str | None = None,
        timeout: float = 10.0,
        allow_meshes_outside: bool = False,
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
        visual = visual_model(robot, allow_outside=allow_meshes_outside)
        self._window = SceneWindow(zmq_url, timeout)
        self.meshcat = meshcat.Visualizer(window=self._window)
        self.visualizer = MeshcatVisualizer(robot.model, None, visual)
        self.visualizer.initViewer(viewer=self.meshcat)
        self.visualizer.loadViewerModel(rootNodeName=self.name)
        self.meshcat["/Cameras/default/rotated"].set_object(
            meshcat.geometry.PerspectiveCamera(fov=camera.CAMERA_FOV, aspect=1.0, near=0.01, far=100.0)
        )
        self._paths: dict[str, np.ndarray] = {}
        self._duration = 0.0
        self.motion: dict | None = None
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
        self.check_page(vertices=len(points) if hasattr(points, "__len__") else 0)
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

    def animate(
        self,
        t: ArrayLike,
        q: ArrayLike,
        *,
        loop: bool = False,
        frame_rate: float | None = 60.0,
        speed: float = 1.0,
    ) -> int:
        """Send the motion as a meshcat animation; the browser plays it at ``speed`` × real speed.

        A recorded scene keeps the animation for :meth:`save_html`; the page plays it on load.
        What it plays is recorded in :attr:`motion`.

        Args:
            t: sample times, (N,) [s], strictly increasing (shifted to start at 0).
            q: joint trajectory, (N, nq) [rad | m].
            loop: repeat forever instead of once.
            frame_rate: the highest keyframe rate [1/s of playback], or None for every sample
                (see :func:`~scara_pin.viz.motion.animation`).
            speed: playback speed, 1 = real time, 0.01 = a hundred times slower; the motion
                plays for (t[-1] − t[0]) / speed ≤ 600 s.

        Returns:
            The number of keyframes sent (0 for a single sample: the robot is just displayed).
        """
        t, q = validate_motion(t, q, self.robot.nq)
        frame_rate = None if frame_rate is None else positive_scalar("frame_rate", frame_rate)
        speed = positive_scalar("speed", speed)
        played = limits.check_speed(float(t[-1] - t[0]), speed)
        self.check_page(keyframes=limits.keyframe_bound(t.shape[0], played, frame_rate))
        self.display(q[0])
        count = 0
        if t.shape[0] > 1:
            anim, self._duration, count = animation(
                self.robot.model, self.visualizer.visual_model, self.name, t, q, frame_rate=frame_rate, speed=speed
            )
            self.meshcat.set_animation(anim, play=True, repetitions=math.inf if loop else 1)
        self.motion = {"samples": int(t.shape[0]), "keyframes": count, "speed": speed, "frame_rate": frame_rate}
        return count

    # -- export --------------------------------------------------------------------------------

    def check_page(self, *, keyframes: int = 0, vertices: int = 0) -> int:
        """Refuse to add keyframes or path vertices that would make the page exceed 100 MB.

        Args:
            keyframes: keyframes to add, per visual node.
            vertices: path vertices to add.

        Returns:
            The estimated page size [bytes] (see :mod:`~scara_pin.viz.limits`).
        """
        nodes, scene = len(self.node_paths), self._window.recorder.size()
        size = limits.page_estimate(scene, viewer_script_size(), keyframes=keyframes, nodes=nodes, vertices=vertices)
        detail = f"{keyframes} keyframes × {nodes} nodes, {vertices} path vertices"
        return limits.check_page(size, estimated=True, detail=detail)

    def static_html(self, *, title: str | None = None) -> str:
        """The scene as one self-contained HTML page (no server, no network).

        The page inlines meshcat's bundled viewer (three.js included) and replays the recorded
        scene, then sets ``window.scaraPin = {robot, nodes, paths, duration, motion, ready: true, ...}``
        (``duration``: of the playback [s]; ``motion``: :attr:`motion`).
        """
        info = {
            "robot": self.name,
            "nodes": list(self.node_paths),
            "paths": self.path_nodes,
            "duration": self._duration,
            "motion": self.motion,
        }
        text = self._window.get_scene(title=title or f"{self.name} · scara-pin", info=info)
        limits.check_page(len(text.encode("utf-8")), estimated=False)
        bad = external_urls(text)
        if bad:
            log.warning("the exported page references the network, it will not open offline: %s", bad[:5])
        return text

    def save_html(self, path: str | os.PathLike[str], *, title: str | None = None) -> Path:
        """Write :meth:`static_html` atomically to ``path`` (directories created); returns it.

        Raises:
            InvalidInputError: ``path`` is empty, a directory or unwritable; the page exceeds 100 MB.
        """
        path = write_page(path, self.static_html(title=title))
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


def live_viewer(
    robot: Robot, *, host: str = DEFAULT_HOST, timeout: float = 30.0, allow_meshes_outside: bool = False
) -> RobotViewer:
    """Start a meshcat server on ``host`` (127.0.0.1: this machine only) and show ``robot`` in it.

    The viewer owns the server: :meth:`RobotViewer.close` stops it. Its page is at
    ``viewer.url`` (logged at INFO level). See :func:`~scara_pin.viz.server.start_server`
    for ``host`` and :class:`RobotViewer` for ``allow_meshes_outside``.
    """
    server = start_server(host=host, timeout=timeout)
    try:
        viewer = RobotViewer(robot, server=server, allow_meshes_outside=allow_meshes_outside)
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
    frame_rate: float | None = 60.0,
) -> int:
    """Play a motion in ``viewer`` at ``speed`` × real speed, with its tool paths drawn.

    Streamed (``animate=False``): the robot is shown, at most ``frame_rate`` times a second,
    at the sample whose time has come by the wall clock; returns after ``t[-1] - t[0]`` /
    ``speed`` seconds. As an animation (``animate=True``): sent at once, played by the browser
    at ``speed`` (see :meth:`RobotViewer.animate`); returns immediately.

    Args:
        viewer: where to play it.
        t: sample times, (N,) [s], strictly increasing.
        q: joint trajectory, (N, nq) [rad | m].
        x_desired: desired tool path, (N, 3) [m], or None.
        x: executed tool path, (N, 3) [m], or None.
        speed: playback speed, 1 = real time, 0.01 = a hundred times slower; the playback
            lasts at most 600 s.
        animate: send an animation instead of streaming; default: stream to a live viewer,
            animate a recorded one.
        loop: repeat the animation forever (animations only).
        frame: frame the camera on the motion and the paths first.
        frame_rate: the highest rate of frames or keyframes [1/s of playback]; None: every
            sample a keyframe (streaming then shows at most 60 frames a second).

    Returns:
        The number of frames streamed, or of keyframes sent.

    Raises:
        ShapeError, NonFiniteError, InvalidInputError: a malformed argument (named), a motion
            longer than 600 s, a recorded page that would exceed 100 MB (before any work).
    """
    t, q = validate_motion(t, q, viewer.robot.nq)
    x_desired = validate_path("x_desired", x_desired, t.shape[0])
    x = validate_path("x", x, t.shape[0])
    speed = positive_scalar("speed", speed)
    frame_rate = None if frame_rate is None else positive_scalar("frame_rate", frame_rate)
    played = limits.check_speed(float(t[-1] - t[0]), speed)
    if animate is None:
        animate = not viewer.live
    n_keys = limits.keyframe_bound(t.shape[0], played, frame_rate) if animate else 0
    viewer.check_page(keyframes=n_keys, vertices=t.shape[0] * ((x_desired is not None) + (x is not None)))
    viewer.draw_paths(x_desired, x)
    if frame:
        viewer.frame(q)
    if animate:
        return viewer.animate(t, q, loop=loop, frame_rate=frame_rate, speed=speed)
    return stream(viewer.display, t, q, speed=speed, frame_rate=STREAM_RATE if frame_rate is None else frame_rate)


@dataclass(frozen=True, kw_only=True, eq=False)
class Motion:
    """What :func:`show_result` plays: a record of a result, windowed and magnified.

    Attributes:
        t: sample times, (N,) [s].
        q: joint trajectory shown, (N, nq) [rad | m].
        x_desired: desired tool path, (N, 3) [m], or None.
        x: executed tool path shown, (N, 3) [m], or None.
        info: plain data: ``record`` ("fine" or "ticks"), ``output_rate`` [Hz] of a fine record
            (else None), ``window`` [s, s] (the samples' first and last times), ``magnify``.
    """

    t: np.ndarray
    q: np.ndarray
    x_desired: np.ndarray | None
    x: np.ndarray | None
    info: dict = field(default_factory=dict)


def _attribute(result: object, name: str, n: int) -> np.ndarray | None:
    """``result.<name>`` as a finite float array of n rows, or None."""
    value = getattr(result, name, None)
    if value is None:
        return None
    return as_array(name, value, (n, None))


def motion_of(
    result: object,
    *,
    fine: bool | None = None,
    window: tuple[float, float] | None = None,
    magnify: float = 1.0,
    robot: Robot | None = None,
) -> Motion:
    """The motion of a result to play: its record between the ticks or at them, windowed, magnified.

    Args:
        result: an object with ``t`` (N,) [s] and ``q`` (N, nq), optionally ``x_desired`` /
            ``x`` (N, 3) [m], ``q_ref`` (N, nq) and ``fine`` (the same, between the ticks;
            :class:`~scara_pin.sim.results.SimulationResult` has them all).
        fine: True: the record between the ticks (``result.fine``, required); False: the
            ticks; None: ``result.fine`` when it is there, else the ticks.
        window: (start, stop) [s]: only the samples with start ≤ t ≤ stop; default all.
        magnify: m ≥ 1 shows the error about the reference m times larger: the configuration
            q_ref + m (q − q_ref) (needs ``q_ref``), and as the executed path the tool's along it
            (``tool_path(robot, ·)``; without ``robot``, x_desired + m (x − x_desired), the same
            to first order in the error). 1: as it is.
        robot: the robot whose tool path a magnified motion draws (the viewer's).

    Returns:
        The :class:`Motion`.

    Raises:
        InvalidInputError: ``fine=True`` without ``result.fine``; a window holding no sample
            or not (start, stop) with start < stop; ``magnify`` < 1 or not finite, or ≠ 1 for
            a result without ``q_ref``.
    """
    as_robot("robot", robot, optional=True)
    if fine not in (None, True, False):
        raise InvalidInputError("fine", fine, "True, False or None (result.fine when present)")
    record = getattr(result, "fine", None) if fine in (None, True) else None
    if fine is True and record is None:
        expected = "a result recorded between the ticks (simulate with output_rate=10_000)"
        raise InvalidInputError("fine", fine, expected, "result.fine is None")
    source = result if record is None else record
    m = real_scalar("magnify", magnify, "a magnification ≥ 1")
    if not (np.isfinite(m) and m >= 1):
        raise InvalidInputError("magnify", magnify, "a finite magnification ≥ 1")
    t = as_array("t", source.t, (None,))
    arrays = {n: _attribute(source, n, t.shape[0]) for n in ("q", "x_desired", "x", "q_ref")}
    if window is not None:
        pair = as_array("window", window, (2,))
        keep = (t >= pair[0] - 1e-12) & (t <= pair[1] + 1e-12)
        if not pair[0] < pair[1] or not keep.any():
            span = f"the run spans [{t[0]:g}, {t[-1]:g}] s" if t.size else "the run has no samples"
            raise InvalidInputError("window", window, "(start, stop) [s] with start < stop holding samples", span)
        t = t[keep]
        arrays = {n: None if a is None else a[keep] for n, a in arrays.items()}
    q, x_desired, x, q_ref = arrays["q"], arrays["x_desired"], arrays["x"], arrays["q_ref"]
    if m != 1:
        if q_ref is None or q is None:
            raise InvalidInputError("magnify", magnify, "1 for a result without q_ref (the reference to magnify about)")
        q = q_ref + m * (q - q_ref)
        if x is not None and robot is not None:
            x = tool_path(robot, q)
        elif x is not None and x_desired is not None:
            x = x_desired + m * (x - x_desired)
    info = {
        "record": "ticks" if record is None else "fine",
        "output_rate": None if record is None else record.meta.get("output_rate"),
        "window": [float(t[0]), float(t[-1])] if t.size else None,
        "magnify": m,
    }
    return Motion(t=t, q=q, x_desired=x_desired, x=x, info=info)


def show_result(
    result: object,
    viewer: RobotViewer | None = None,
    *,
    robot: Robot | None = None,
    html: str | os.PathLike[str] | None = None,
    animate: bool = True,
    loop: bool = False,
    speed: float = 1.0,
    fine: bool | None = None,
    window: tuple[float, float] | None = None,
    magnify: float = 1.0,
    frame_rate: float | None = 60.0,
) -> RobotViewer:
    """Show a simulation result: the robot's motion with the desired and executed tool paths.

    ``result`` is any object with ``t`` (N,) [s] and ``q`` (N, nq) [rad | m], and optionally
    ``x_desired`` and ``x`` (N, 3) [m] or None, ``q_ref`` and ``fine``
    (``scara_pin.sim.results.SimulationResult`` has them). What is played is :func:`motion_of`
    (``fine``, ``window``, ``magnify``), and the page records it (``window.scaraPin.motion``).

    Keyframes: at most ``frame_rate`` per second of playback, or every sample with
    ``frame_rate=None``. At real speed a 10 kHz record is thinned to the screen's rate (a
    browser shows about 60 frames a second); slowed down to ``speed`` ≤ ``frame_rate`` /
    output_rate (0.006 at 60 frames a second and 10 kHz) every sample is a keyframe. When
    ``fine=True`` asks for the record between the ticks and not every sample is kept, a warning
    says how many were, and how to keep them all; the page records both counts. The page's
    size is bounded (100 MB, estimated before the work): the 30 001 keyframes of a whole 3 s run
    at 10 kHz (``frame_rate=None``) make a page of tens of megabytes, so choose a ``window``.

    Args:
        result: the result.
        viewer: where to show it; default a new one: recorded if ``html`` is given, else
            live on a new server (the returned viewer owns it: close the viewer to stop it).
        robot: the robot of the result, for a new viewer (default :func:`scara_pin.load_scara`).
        html: also write the scene, animation included, to this self-contained HTML file.
        animate: send the motion as an animation (the browser plays it; returns at once);
            False streams it (blocks; live viewers only).
        loop: repeat the animation forever.
        speed: playback speed, 1 = real time, 0.005 = 200 times slower (the playback lasts
            at most 600 s).
        fine: play the record between the ticks (True), the ticks (False), or the former when
            the result has it (None).
        window: (start, stop) [s] of the run to show; default all of it.
        magnify: show the error about the reference this many times larger (≥ 1; needs ``q_ref``).
        frame_rate: the highest keyframe rate [1/s of playback], None for every sample.

    Returns:
        The viewer.
    """
    as_robot("robot", robot, optional=True)
    for attr in ("t", "q"):
        if not hasattr(result, attr):
            raise InvalidInputError(
                "result", result, "an object with attributes t (N,) [s], q (N, nq), x_desired and x (N, 3) [m]"
            )
    motion_of(result, fine=fine, window=window, magnify=magnify)  # checked before a server starts
    if viewer is None:
        robot = load_scara() if robot is None else robot
        viewer = RobotViewer(robot) if html is not None else live_viewer(robot)
    motion = motion_of(result, fine=fine, window=window, magnify=magnify, robot=viewer.robot)
    animate = animate or html is not None
    play(
        viewer,
        motion.t,
        motion.q,
        x_desired=motion.x_desired,
        x=motion.x,
        animate=animate,
        loop=loop,
        speed=speed,
        frame_rate=frame_rate,
    )
    if animate:
        viewer.motion = {**motion.info, **(viewer.motion or {})}
        kept, samples = viewer.motion["keyframes"], viewer.motion["samples"]
        if fine is True and samples > 1 and kept < samples:
            log.warning(
                "kept %d of the %d samples between the ticks as keyframes (at most %g a second of playback at "
                "speed %g); frame_rate=None, or a speed ≤ %.3g, keeps them all",
                kept,
                samples,
                frame_rate,
                speed,
                frame_rate * float(motion.t[-1] - motion.t[0]) / (samples - 1),  # one sample a frame
            )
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
    allow_meshes_outside: bool = False,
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
        allow_meshes_outside: embed meshes from outside the robot's directories too.

    Returns:
        The path written.

    Raises:
        InvalidInputError: a bad argument (named), a motion longer than 600 s, a page past
            100 MB (estimated before the work), a ``path`` that is empty, a directory or unwritable.
        UnsafeMeshError: a mesh outside the robot's directories, without the opt-in.
    """
    viewer = RobotViewer(robot, allow_meshes_outside=allow_meshes_outside)
    play(viewer, t, q, x_desired=x_desired, x=x, animate=True, loop=loop)
    return viewer.save_html(path, title=title)


__all__ = [
    "PATHS_NODE",
    "STREAM_RATE",
    "Motion",
    "RobotViewer",
    "export_html",
    "live_viewer",
    "motion_of",
    "play",
    "show_result",
]
