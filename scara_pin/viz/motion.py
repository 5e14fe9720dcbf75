"""Motions and tool paths as meshcat objects: checked motions, tool paths, lines, animations.

All of it rests on meshcat's own objects: a path is a ``meshcat.geometry.Line`` over a
``PointsGeometry``, a motion a ``meshcat.animation.Animation`` of ``AnimationClip`` s (one per
visual geometry, position and quaternion tracks) that meshcat's viewer plays with three.js.
What is ours is what meshcat leaves to the caller: the checks on the arrays, the tool path from
Pinocchio's kinematics, choosing the keyframes (at most a given rate, the last sample always),
and :func:`stream`, which shows a sampled motion at wall-clock speed (meshcat plays only its own
animations in real time, in the browser).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .._validation import as_array
from ..exceptions import InvalidInputError, ShapeError
from ..model.robot import Robot, as_robot
from ._meshcat import SCENE_ROOT, import_meshcat
from .limits import check_playback

if TYPE_CHECKING:
    import meshcat

#: Colour of the desired tool path (green), as 0xRRGGBB.
DESIRED_COLOR = 0x00B050
#: Colour of the executed tool path (magenta), as 0xRRGGBB.
EXECUTED_COLOR = 0xE0007A


def validate_motion(t: ArrayLike, q: ArrayLike, nq: int) -> tuple[np.ndarray, np.ndarray]:
    """Validated (t, q): t (N,) [s] strictly increasing, q (N, nq) [rad | m], N ≥ 1, all finite.

    The motion lasts at most :data:`~scara_pin.viz.limits.MAX_PLAYBACK` (600 s).

    Args:
        t: sample times, (N,) [s].
        q: joint trajectory, (N, nq) [rad | m].
        nq: the robot's configuration size.

    Returns:
        ``(t, q)`` as float arrays.

    Raises:
        ShapeError: a wrong shape, no samples, or not one row of ``q`` per time.
        NonFiniteError: NaN or infinite entries.
        InvalidInputError: times not strictly increasing (the message gives the first pair), or
            spanning more than 600 s.
    """
    t = as_array("t", t, (None,))
    if t.shape[0] < 1:
        raise ShapeError("t", t, "at least one sample, shape (N,)", "no samples")
    if np.any(np.diff(t) <= 0):
        k = int(np.argmax(np.diff(t) <= 0))
        raise InvalidInputError(
            "t", t, "strictly increasing times [s]", f"t[{k + 1}] = {t[k + 1]!r} ≤ t[{k}] = {t[k]!r}"
        )
    check_playback("t", float(t[-1] - t[0]))
    q = as_array("q", q, (None, nq))
    if q.shape[0] != t.shape[0]:
        raise ShapeError("q", q, f"one row per sample of t, shape ({t.shape[0]}, {nq})", f"shape {q.shape}")
    return t, q


def validate_path(name: str, x: ArrayLike | None, n: int) -> np.ndarray | None:
    """Validated tool path ``x`` (argument ``name``): None, or (n, 3) [m], all finite.

    Args:
        name: the argument's name, for the error messages.
        x: the tool path, (n, 3) [m], or None.
        n: the number of samples of the motion.

    Returns:
        ``x`` as a float array, or None.

    Raises:
        ShapeError: not (n, 3).
        NonFiniteError: NaN or infinite entries.
    """
    if x is None:
        return None
    x = as_array(name, x, (None, 3))
    if x.shape[0] != n:
        raise ShapeError(name, x, f"one row per sample of t, shape ({n}, 3)", f"shape {x.shape}")
    return x


def keyframes(t: np.ndarray, rate: float) -> np.ndarray:
    """Indices of the first sample at or after each tick of a ``rate`` grid, and the last one.

    Args:
        t: sample times, (N,) [s], strictly increasing.
        rate: the grid's rate [1/s].

    Returns:
        The indices into ``t``, increasing and unique.
    """
    if t.shape[0] < 2 or 1.0 / rate <= np.min(np.diff(t)):  # a tick between every two samples
        return np.arange(t.shape[0])
    grid = t[0] + np.arange(0.0, t[-1] - t[0], 1.0 / rate)
    idx = np.searchsorted(t, grid - 1e-12, side="left")
    return np.unique(np.append(idx, t.shape[0] - 1))


def tool_path(robot: Robot, q: ArrayLike) -> np.ndarray:
    """The tool frame's position along a joint trajectory.

    Args:
        robot: the robot; its ``tool_frame_id`` is used.
        q: joint trajectory, shape (N, nq) [rad | m].

    Returns:
        Positions of the tool frame origin in the world frame, shape (N, 3) [m].
    """
    as_robot("robot", robot)
    q = as_array("q", q, (None, robot.nq))
    model = robot.model
    data = model.createData()
    out = np.empty((q.shape[0], 3))
    for k, qk in enumerate(q):
        pin.forwardKinematics(model, data, qk)
        out[k] = pin.updateFramePlacement(model, data, robot.tool_frame_id).translation
    return out


def path_line(points: ArrayLike, color: int, *, linewidth: float = 2.0, name: str = "points") -> meshcat.geometry.Line:
    """A polyline through ``points`` as a meshcat object (``meshcat.geometry.Line``).

    Args:
        points: the vertices in order, shape (N, 3) [m].
        color: 0xRRGGBB.
        linewidth: width in pixels (browsers draw WebGL lines 1 px wide whatever this says).
        name: the argument name used in error messages.

    Returns:
        A ``meshcat.geometry.Line`` whose geometry holds the N points as float32, (3, N).
    """
    meshcat = import_meshcat()
    points = as_array(name, points, (None, 3))
    if points.shape[0] < 1:
        raise ShapeError(name, points, "at least one point, shape (N, 3)", f"shape {points.shape}")
    geometry = meshcat.geometry.PointsGeometry(position=np.ascontiguousarray(points.T, dtype=np.float32))
    material = meshcat.geometry.LineBasicMaterial(color=int(color), linewidth=float(linewidth))
    return meshcat.geometry.Line(geometry, material)


def animation(
    robot_model: pin.Model,
    visual_model: pin.GeometryModel,
    root: str,
    t: np.ndarray,
    q: np.ndarray,
    *,
    frame_rate: float | None,
    speed: float = 1.0,
) -> tuple[meshcat.animation.Animation, float, int]:
    """The motion (t, q) of a robot drawn at ``/meshcat/<root>/visuals/<geometry>`` as a meshcat animation.

    The animation's clock is the playback's: the sample at t_i plays at (t_i − t_0) / ``speed``
    (``speed`` = 0.01 plays 20 ms of motion in 2 s). The keyframes are the samples of ``q`` at
    most ``frame_rate`` per second of playback (the first and the last always, see
    :func:`keyframes`), or every sample if ``frame_rate`` is None; the browser interpolates
    between them (linear positions, spherical-linear orientations).

    Args:
        robot_model: the ``pin.Model``.
        visual_model: its visual ``pin.GeometryModel``.
        root: the robot's scene node under ``/meshcat``.
        t: sample times, (N,) [s], N ≥ 2, strictly increasing (checked by the caller).
        q: joint trajectory, (N, nq) [rad | m] (checked by the caller).
        frame_rate: the highest keyframe rate [1/s of playback], or None for every sample.
        speed: playback speed, > 0 (1 = real time; checked by the caller).

    Returns:
        ``(animation, duration of the playback [s], number of keyframes)``.
    """
    meshcat = import_meshcat()
    played = (t - t[0]) / speed
    keys = np.arange(t.shape[0]) if frame_rate is None else keyframes(played, frame_rate)
    data, gdata = robot_model.createData(), visual_model.createData()
    ngeom = len(visual_model.geometryObjects)
    positions: list[list] = [[] for _ in range(ngeom)]
    quaternions: list[list] = [[] for _ in range(ngeom)]
    for k in keys:
        pin.forwardKinematics(robot_model, data, q[k])
        pin.updateGeometryPlacements(robot_model, data, visual_model, gdata)
        for i, placement in enumerate(gdata.oMg):
            positions[i].append(placement.translation.tolist())
            quaternions[i].append(pin.Quaternion(placement.rotation).coeffs().tolist())  # x, y, z, w
    times = played[keys].tolist()
    anim = meshcat.animation.Animation()
    track = meshcat.animation.AnimationTrack
    for i, g in enumerate(visual_model.geometryObjects):
        path = meshcat.path.Path((SCENE_ROOT, root, "visuals", g.name))
        # fps = 1: keyframe "frames" are times in seconds (three.js divides them by fps).
        anim.clips[path] = meshcat.animation.AnimationClip(
            tracks={
                "position": track("position", "vector3", list(times), positions[i]),
                "quaternion": track("quaternion", "quaternion", list(times), quaternions[i]),
            },
            fps=1,
        )
    return anim, float(times[-1]), len(keys)


def stream(show: Callable[[np.ndarray], None], t: np.ndarray, q: np.ndarray, *, speed: float, frame_rate: float) -> int:
    """Call ``show(q[i])`` for the sample whose time has come by the wall clock, until the last.

    At most ``frame_rate`` calls a second, each sample at most once, the last one always;
    returns after (``t[-1]`` − ``t[0]``) / ``speed`` seconds.

    Args:
        show: displays one configuration, (nq,) [rad | m].
        t: sample times, (N,) [s], strictly increasing (checked by the caller).
        q: joint trajectory, (N, nq) [rad | m].
        speed: playback speed, 1 = real time.
        frame_rate: the highest rate of calls [1/s].

    Returns:
        The number of calls.
    """
    rel = t - t[0]
    n = t.shape[0]
    shown, last = 0, -1
    start = time.perf_counter()
    while True:
        now = (time.perf_counter() - start) * speed
        i = min(int(np.searchsorted(rel, now, side="right")) - 1, n - 1)
        if i != last:
            show(q[i])
            shown, last = shown + 1, i
        if i == n - 1:
            return shown
        next_sample = start + rel[i + 1] / speed
        next_frame = time.perf_counter() + 1.0 / frame_rate
        time.sleep(max(0.0, max(next_sample, next_frame) - time.perf_counter()))


__all__ = [
    "DESIRED_COLOR",
    "EXECUTED_COLOR",
    "animation",
    "keyframes",
    "path_line",
    "stream",
    "tool_path",
    "validate_motion",
    "validate_path",
]
