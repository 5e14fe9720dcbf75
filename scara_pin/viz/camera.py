"""Framing: where the camera goes so that a motion and its tool paths fill the view.

Hand-written, because meshcat has nothing of the kind: it has no framing ("zoom to fit") at
all, and meshcat 0.3.2's viewer always aims its camera, and orbits it, at the origin of its
world, with no command to move that point (later meshcats' ``set_cam_target`` is forwarded to
open pages but not kept in the server's scene tree, so a static page would lose it).
:func:`camera_pose` computes a target and a position; :func:`aim` moves the scene by −target
and puts meshcat's camera at position − target, through meshcat's own scene commands.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .._validation import as_array, as_vector
from ..exceptions import InvalidInputError, ShapeError
from ._meshcat import SCENE_ROOT

if TYPE_CHECKING:
    import meshcat

#: Vertical field of view of the viewer's camera [deg] (meshcat's default, 75°, distorts a close arm).
CAMERA_FOV = 40.0
#: Direction from the target to the camera (front right, above), in the world frame.
CAMERA_DIRECTION = (0.6, -1.0, 0.6)


def camera_pose(
    points: ArrayLike, *, direction: Sequence[float] = CAMERA_DIRECTION, fill: float = 0.85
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


def aim(vis: meshcat.Visualizer, target: ArrayLike, position: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Aim the camera of the meshcat scene ``vis`` at ``target`` from ``position``, each (3,) [m].

    The scene moves instead of the camera's orbit point (see the module docstring):
    ``/meshcat`` (everything drawn under meshcat's root), ``/Grid`` and ``/Axes`` are translated
    by −``target`` and the camera is put at ``position`` − ``target``. Coordinates under
    ``/meshcat`` are unchanged.

    Args:
        vis: a ``meshcat.Visualizer``.
        target: the point looked at, world frame [m].
        position: the camera's position, world frame [m].

    Returns:
        ``(target, position)`` as validated copies.
    """
    target = as_vector("target", target, 3)
    position = as_vector("position", position, 3)
    if not np.linalg.norm(position - target) > 0:
        raise InvalidInputError("position", position, "a camera position away from the target")
    shift = np.eye(4)
    shift[:3, 3] = -target
    for node in (f"/{SCENE_ROOT}", "/Grid", "/Axes"):
        vis[node].set_transform(shift)
    vis["/Cameras/default"].set_transform(np.eye(4))
    offset = position - target
    # The camera's frame is three.js' y-up world: (x, y, z) here is (x, z, -y) there.
    vis["/Cameras/default/rotated/<object>"].set_property(
        "position", [float(offset[0]), float(offset[2]), float(-offset[1])]
    )
    return target.copy(), position.copy()


def scene_points(
    robot_model: pin.Model, visual_model: pin.GeometryModel, q: np.ndarray, extra: Sequence[np.ndarray] = ()
) -> np.ndarray:
    """Points to keep in view: the visual geometries' bounding-box corners over (≤ 40 of) ``q``.

    Args:
        robot_model: the ``pin.Model``.
        visual_model: its visual ``pin.GeometryModel``.
        q: configurations, (N, nq) [rad | m] (checked by the caller).
        extra: further points, each (M, 3) [m] (the tool paths).

    Returns:
        The points, (K, 3) [m], world frame.
    """
    data, gdata = robot_model.createData(), visual_model.createData()
    half = []
    for g in visual_model.geometryObjects:
        try:
            g.geometry.computeLocalAABB()
            box = g.geometry.aabb_local
            half.append((np.asarray(box.min_, dtype=float), np.asarray(box.max_, dtype=float)))
        except (AttributeError, RuntimeError):  # no bounding box: its origin only
            half.append((np.zeros(3), np.zeros(3)))
    points = []
    step = max(1, q.shape[0] // 40)
    for qk in q[::step]:
        pin.forwardKinematics(robot_model, data, qk)
        pin.updateGeometryPlacements(robot_model, data, visual_model, gdata)
        for (lo, hi), g, placement in zip(half, visual_model.geometryObjects, gdata.oMg):
            scale = np.asarray(g.meshScale, dtype=float)
            for c in _box_corners(lo * scale, hi * scale):
                points.append(placement.act(c))
    points.extend(p for path in extra for p in path)
    return np.asarray(points, dtype=float).reshape(-1, 3)


def _box_corners(lo: np.ndarray, hi: np.ndarray) -> list[np.ndarray]:
    return [np.array([x, y, z]) for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]


__all__ = ["CAMERA_DIRECTION", "CAMERA_FOV", "aim", "camera_pose", "scene_points"]
