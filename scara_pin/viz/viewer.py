"""The robot in meshcat: its desired and executed tool paths, animations, self-contained HTML.

A :class:`~scara_pin.viz.scene.RobotViewer` (from :mod:`~scara_pin.viz.scene`, re-exported
here) puts meshcat's and Pinocchio's machinery together: the robot's visual geometry, the tool
paths as meshcat lines and the motion as a meshcat animation (:mod:`~scara_pin.viz.motion`). It
is *live*, sent to a meshcat server whose page shows it (:func:`live_viewer`,
:mod:`~scara_pin.viz.server`), or *recorded* only; every viewer records its scene, so that
:meth:`~scara_pin.viz.scene.RobotViewer.save_html` writes one HTML file that opens with no
server and no network (:mod:`~scara_pin.viz.recording`). Ours, because meshcat lacks them: the
camera framing (:mod:`~scara_pin.viz.camera`), recording without a server, real-time streaming
(:func:`play`). :func:`show_result` plays any result with ``t``, ``q``, ``x_desired`` and ``x``;
:func:`export_html` writes a motion to a file.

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
import os
from pathlib import Path

from numpy.typing import ArrayLike

from .._validation import positive_scalar
from ..exceptions import InvalidInputError
from ..model.robot import Robot
from ..model.scara import load_scara
from . import limits
from .motion import stream, validate_motion, validate_path
from .scene import PATHS_NODE, RobotViewer
from .server import DEFAULT_HOST, start_server

log = logging.getLogger(__name__)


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
        ShapeError, NonFiniteError, InvalidInputError: a malformed argument (named), a motion
            longer than 600 s, a recorded page that would exceed 100 MB (before any work).
    """
    t, q = validate_motion(t, q, viewer.robot.nq)
    x_desired = validate_path("x_desired", x_desired, t.shape[0])
    x = validate_path("x", x, t.shape[0])
    speed = positive_scalar("speed", speed)
    frame_rate = positive_scalar("frame_rate", frame_rate)
    if animate is None:
        animate = not viewer.live
    n_keys = limits.keyframe_bound(t.shape[0], t[-1] - t[0], frame_rate) if animate else 0
    viewer.check_page(keyframes=n_keys, vertices=t.shape[0] * ((x_desired is not None) + (x is not None)))
    viewer.draw_paths(x_desired, x)
    if frame:
        viewer.frame(q)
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


__all__ = ["PATHS_NODE", "RobotViewer", "export_html", "live_viewer", "play", "show_result"]
